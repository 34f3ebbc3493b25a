"""The one place a data dir's folders are named: `DataDir(root)`, what every stage writes into."""

from dataclasses import dataclass
from pathlib import Path

WAREHOUSE = "warehouse.duckdb"
ARCHIVE = "archive"
PREPARED = "prepared"
STAGING_PREFIX = ".staging-"
CACHE = "cache"
RUNS = "runs"
QUALITY = "quality"
TMP = "tmp"
LOGS = "logs"
INBOX = "inbox"


@dataclass(frozen=True)
class DataDir:
    """A data dir: the archive, the warehouse, prepared versions, caches, runs and logs."""

    root: Path

    def __post_init__(self) -> None:
        object.__setattr__(self, "root", Path(self.root))

    @property
    def warehouse(self) -> Path:
        """`warehouse.duckdb`: every table and view."""
        return self.root / WAREHOUSE

    @property
    def archive(self) -> Path:
        """`archive/`: canonical Parquet, one folder per month."""
        return self.root / ARCHIVE

    def month(self, month: str) -> Path:
        """`archive/month=YYYY-MM/`: the files holding one month's rows."""
        return self.archive / f"month={month}"

    @property
    def prepared_root(self) -> Path:
        """`prepared/`: every published data version, and the staging folders of a prepare."""
        return self.root / PREPARED

    def prepared(self, version: str) -> Path:
        """`prepared/<version>/`: one published data version's files."""
        return self.prepared_root / version

    def staging(self, version: str, pid: int) -> Path:
        """`prepared/.staging-<version>-<pid>/`: a version being built, published by rename."""
        return self.prepared_root / f"{STAGING_PREFIX}{version}-{pid}"

    def stale_staging(self) -> list[Path]:
        """Staging folders left by a prepare that was killed."""
        root = self.prepared_root
        return sorted(root.glob(f"{STAGING_PREFIX}*")) if root.is_dir() else []

    def trip_cache(self, key: str) -> Path:
        """`cache/trip_points/<settings digest>/`: trip points kept between prepares."""
        return self.root / CACHE / "trip_points" / key

    def prior_parts(self, key: str) -> Path:
        """`cache/prior_parts/<settings digest>/`: the traffic prior's sums, one file a month."""
        return self.root / CACHE / "prior_parts" / key

    def window_facts(self, key: str) -> Path:
        """`cache/window_facts/<settings digest>/`: each segment's window facts, by its points."""
        return self.root / CACHE / "window_facts" / key

    @property
    def runs(self) -> Path:
        """`runs/`: one folder per trained run."""
        return self.root / RUNS

    def run(self, run_id: str) -> Path:
        """`runs/<run_id>/`: a run's model, history, predictions and result."""
        return self.runs / run_id

    @property
    def quality(self) -> Path:
        """`quality/`: the last result of each data-quality gate."""
        return self.root / QUALITY

    @property
    def tmp(self) -> Path:
        """`tmp/`: scratch space (DuckDB's spills, an ingest's parsed rows)."""
        return self.root / TMP

    @property
    def logs(self) -> Path:
        """`logs/`: tracebacks of unexpected failures."""
        return self.root / LOGS

    @property
    def inbox(self) -> Path:
        """`inbox/`: dumps a scheduled run ingests."""
        return self.root / INBOX

    def relative(self, path: Path) -> str:
        """`path` relative to the data dir, as the manifest and views name files."""
        return Path(path).resolve().relative_to(self.root.resolve()).as_posix()
