"""Where things live: the repository root, and the file names inside a prepared data version."""

import hashlib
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


def digest_files(entries: tuple[str, ...], suffix: str = "") -> str:
    """Hash of the repository files under `entries` (folders: every file ending in `suffix`),
    path and content: what names a version of the code that shapes data, runs or reports."""
    digest = hashlib.sha256()
    for entry in entries:
        path = REPO_ROOT / entry
        files = (
            sorted(p for p in path.rglob(f"*{suffix}") if p.is_file()) if path.is_dir() else [path]
        )
        for file in files:
            digest.update(file.relative_to(REPO_ROOT).as_posix().encode() + file.read_bytes())
    return digest.hexdigest()
