"""Where things live: the repository root, and the file names inside a prepared data version."""

import hashlib
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[1]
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


def code_files(name: str) -> list[Path]:
    """The files a code name stands for: a dotted package (every `.py` under it) or module of
    the repository (`tasks.prepare.clean`, `models.geodesy`), or a folder of SQL or templates
    (`sql/marts`: every file under it)."""
    if "/" in name:
        return sorted(p for p in (REPO_ROOT / name).rglob("*") if p.is_file())
    path = REPO_ROOT / name.replace(".", "/")
    return sorted(path.rglob("*.py")) if path.is_dir() else [path.with_suffix(".py")]


def digest_code(*names: str) -> str:
    """Hash, paths and contents, of the code under packages and folders (`code_files`): what
    names a version of the code that shapes data, runs or reports. No list of files is kept:
    a file added to or moved within a package is in its digest."""
    digest = hashlib.sha256()
    for name in names:
        files = code_files(name)
        if not files:
            raise FileNotFoundError(f"no code under {name!r}")
        for file in files:
            digest.update(file.relative_to(REPO_ROOT).as_posix().encode() + file.read_bytes())
    return digest.hexdigest()
