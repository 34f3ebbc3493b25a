"""The files inside a prepared data version: what prepare writes and every later stage reads."""

TRIP_POINTS_FILE = "trip_points.parquet"
SEGMENTS_FILE = "segments.parquet"
UNSPLIT_SEGMENTS_FILE = "segments_unsplit.parquet"  # staging only: the split task's input
WINDOWS_FILE = "windows.parquet"
TRAFFIC_CELLS_FILE = "traffic_cells.parquet"  # the traffic prior: int_traffic_cells
SCALER_FILE = "scaler.json"
TARGET_STATS_FILE = "target_stats.json"
PREPARED_FILE = "prepared.json"


def scaled_file(split: str) -> str:
    """The min-max scaled window features of one split: `[N, input_steps, F]` float32."""
    return f"{split}_scaled.npy"


def fold_cells_file(fold: int) -> str:
    """The traffic prior without the training vessels of one fold (`mmsi % folds`): what that
    fold's training windows read as context."""
    return f"traffic_cells_fold{fold}.parquet"


def raw_file(split: str) -> str:
    """The raw (unscaled) window features of one split, same shape as `scaled_file`."""
    return f"{split}_raw.npy"
