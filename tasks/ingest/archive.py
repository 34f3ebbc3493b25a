"""The canonical Parquet archive and its manifest: atomic commits, idempotent by content."""

import hashlib
import json
import os
import re
import shutil
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path

import duckdb
import pyarrow as pa

from tasks import schema, warehouse
from tasks.paths import DataDir


@dataclass(frozen=True)
class ManifestEntry:
    """One ingested input file: what it was, what it produced."""

    input_path: str
    sha256: str
    source: str
    rows_read: int
    rows_written: int
    unparseable: dict[str, int]
    months: list[str]
    files: list[str]
    ingested_at: datetime
    seconds: float
    unmapped_ship_types: dict[str, int] = field(default_factory=dict)  # text → rows, not in the map
    lossy_rows: int = 0  # rows whose free text had bytes that are not UTF-8 (replaced)
    file_bytes: list[int] | None = None  # each of `files`' size and sha256, as written
    file_sha256: list[str] | None = None  # (None: ingested before they were recorded)


SCRATCH_PREFIX = "ingest-"  # `<data-dir>/tmp/ingest-*`: one ingest's scratch folder
SORT_SETTINGS = {"memory_limit": "1GB", "threads": 2, "preserve_insertion_order": True}


def archive_dir(data_dir: Path) -> Path:
    """Where canonical Parquet lives: `<data-dir>/archive/month=YYYY-MM/`."""
    return DataDir(data_dir).archive


def sha256_of(path: Path, chunk: int = 1 << 22) -> str:
    """Content hash of a file, read in chunks."""
    digest = hashlib.sha256()
    with path.open("rb") as fh:
        while block := fh.read(chunk):
            digest.update(block)
    return digest.hexdigest()


ARCHIVE_NAME = re.compile(r"^[0-9a-f]{20}\.parquet(\.tmp)?$")  # only what `write_months` writes


def relative_name(path: Path, data_dir: Path) -> str:
    """An archive file's name relative to its data dir, as the manifest and view store it."""
    return DataDir(data_dir).relative(path)


def ensure_manifest(con: duckdb.DuckDBPyConnection) -> None:
    """Create the manifest table on first use, or bring an older one up to date."""
    schema.ensure(con, "ingest_manifest")


def find_by_sha(con: duckdb.DuckDBPyConnection, sha: str) -> str | None:
    """The input path under which these bytes were ingested, if they were."""
    rows = warehouse.fetch(con, "ingest_input_of_sha", {"sha": sha})
    return rows[0][0] if rows else None


def find_by_path(con: duckdb.DuckDBPyConnection, input_path: str) -> ManifestEntry | None:
    """The manifest entry last ingested under this input path, if any."""
    found = warehouse.run_query(con, "ingest_latest_of_path", {"p": input_path})
    if not found.num_rows:
        return None
    record = found.to_pylist()[0]
    record["unparseable"] = json.loads(record["unparseable"])
    record["unmapped_ship_types"] = json.loads(record.get("unmapped_ship_types") or "{}")
    return ManifestEntry(**record)


def write_months(
    parsed: Path, data_dir: Path, sha: str, scratch: Path
) -> list[tuple[str, Path, Path]]:
    """Write one zstd Parquet per month as `*.parquet.tmp`; returns (month, tmp, final).

    DuckDB sorts each month out of core (spilling to `scratch`), so memory stays bounded.
    """
    written = []
    con = duckdb.connect(config=SORT_SETTINGS | {"temp_directory": str(scratch)})
    try:
        months = warehouse.fetch(con, "ingest_parsed_months", {"parsed": str(parsed)})
        for (month,) in months:
            folder = DataDir(data_dir).month(month)
            folder.mkdir(parents=True, exist_ok=True)
            final = folder / f"{sha[:20]}.parquet"
            written.append((month, final.with_name(final.name + ".tmp"), final))
            query = {"parsed": str(parsed), "month": month}
            rows = warehouse.relation(con, "ingest_parsed_month_rows", query)
            rows.write_parquet(str(written[-1][1]), compression="zstd")
    except BaseException:  # a full disk, an interrupt: no half-written month stays
        for _, tmp, _ in written:
            tmp.unlink(missing_ok=True)
        raise
    finally:
        con.close()
    return written


def committed_files(con: duckdb.DuckDBPyConnection) -> list[str]:
    """Every archive file that a manifest entry owns, in a stable order."""
    rows = warehouse.fetch(con, "ingest_committed_files")
    return [r[0] for r in rows]


def refresh_staging_view(con: duckdb.DuckDBPyConnection) -> None:
    """Point `stg_positions` at exactly the committed archive files."""
    files = committed_files(con)
    if files:
        warehouse.build(con, "stg_positions", {"archive_files": files})
    else:
        warehouse.drop(con, "stg_positions", "view")


def commit(
    con: duckdb.DuckDBPyConnection,
    entry: ManifestEntry,
    staged: list[tuple[str, Path, Path]],
    replaced: ManifestEntry | None,
) -> None:
    """Move staged files in, then record them and swap the view in one transaction."""
    for _, tmp, final in staged:
        os.replace(tmp, final)
    try:
        with warehouse.transaction(con):
            if replaced is not None:
                warehouse.execute(con, "ingest_manifest_delete", {"s": replaced.sha256})
            _insert(con, entry)
            refresh_staging_view(con)
    except BaseException:  # rolled back: the moved-in files are nobody's, so they go
        for _, _, final in staged:
            final.unlink(missing_ok=True)
        raise


def _insert(con: duckdb.DuckDBPyConnection, entry: ManifestEntry) -> None:
    record = entry.__dict__ | {
        "unparseable": json.dumps(entry.unparseable),
        "unmapped_ship_types": json.dumps(entry.unmapped_ship_types),
    }
    con.register("new_entry", pa.Table.from_pylist([record]))
    warehouse.execute(con, "ingest_manifest_insert_new")
    con.unregister("new_entry")


def remove_orphans(con: duckdb.DuckDBPyConnection, data_dir: Path) -> list[Path]:
    """Delete archive files no manifest entry owns (left by a crash or a replaced input).

    Only names that `write_months` writes are candidates: a file someone else put there is kept.
    """
    owned = set(committed_files(con))
    orphans = [
        path
        for path in archive_dir(data_dir).glob("month=*/*")
        if path.is_file()
        and ARCHIVE_NAME.match(path.name)
        and relative_name(path, data_dir) not in owned
    ]
    for path in orphans:
        path.unlink()
    scratch = DataDir(data_dir).tmp
    for folder in scratch.glob(f"{SCRATCH_PREFIX}*") if scratch.is_dir() else []:
        shutil.rmtree(folder, ignore_errors=True)  # an ingest killed mid-way; we hold the lock
    return orphans
