"""Ingesting one file with the default settings, and a snapshot of what the archive holds."""

from pathlib import Path

from tasks import warehouse
from tasks.config import IngestConfig
from tasks.ingest.files import IngestResult, ingest_file

CONFIG = IngestConfig()


def ingest(path: Path, data_dir: Path, **kwargs: object) -> IngestResult:
    """`ingest_file` with the default ingest settings and no declared sources."""
    return ingest_file(path, data_dir, CONFIG, {}, **kwargs)


def snapshot(data_dir: Path) -> tuple:
    """The archive's files (bytes), the manifest and the staged row count: all a refusal must keep."""
    files = sorted(
        (p.relative_to(data_dir), p.read_bytes())
        for p in data_dir.glob("archive/**/*")
        if p.is_file()
    )
    con = warehouse.connect(data_dir, read_only=True)
    try:
        manifest = con.execute(
            "select sha256, input_path, rows_written from ingest_manifest order by 1"
        ).fetchall()
        staged = con.execute("select count(*) from stg_positions").fetchall()
    finally:
        con.close()
    return files, manifest, staged
