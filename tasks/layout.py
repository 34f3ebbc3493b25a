"""Where things live: the repository root, and the file names inside a prepared data version."""

from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[1]
TRIP_POINTS_FILE = "trip_points.parquet"
SEGMENTS_FILE = "segments.parquet"
UNSPLIT_SEGMENTS_FILE = "segments_unsplit.parquet"  # staging only: the split task's input
WINDOWS_FILE = "windows.parquet"
SCALER_FILE = "scaler.json"
TARGET_STATS_FILE = "target_stats.json"
PREPARED_FILE = "prepared.json"


def scaled_file(split: str) -> str:
    """The min-max scaled window features of one split: `[N, input_steps, F]` float32."""
    return f"{split}_scaled.npy"


def raw_file(split: str) -> str:
    """The raw (unscaled) window features of one split, same shape as `scaled_file`."""
    return f"{split}_raw.npy"
