"""`vessel-pinn verify`: the data dir checked against its own records, changing nothing."""

import json
from dataclasses import dataclass
from pathlib import Path

import duckdb
import pyarrow as pa
import pyarrow.parquet as pq

from tasks import warehouse
from tasks.dataset.files import PREPARED_FILE, raw_file, scaled_file
from tasks.ingest.archive import sha256_of
from tasks.paths import DataDir

SPLITS = ("train", "validation", "test")
REINGEST = "ingest that dump again with --replace, or restore the file from a copy"


@dataclass(frozen=True)
class Verified:
    """Every problem found (one line each) and a one-line account of what was checked."""

    problems: list[str]
    summary: str


def verify_data_dir(data_dir: Path) -> Verified:
    """Check the warehouse, every archive file against the manifest, every view and every
    prepared version's files; read only."""
    data = DataDir(Path(data_dir).resolve())
    try:
        con = warehouse.connect(data.root, read_only=True)
    except warehouse.StageError as exc:
        return Verified([str(exc)], "verified nothing: the warehouse does not open")
    try:
        problems, files = _archive_problems(con, data), _manifest_files(con)
        views = _view_names(con)
        problems += [p for name in views if (p := _view_problem(con, name))]
        versions = _versions(con)
        problems += [p for v in versions for p in _version_problems(v, data.prepared(v))]
    except duckdb.Error as exc:  # the warehouse opened, then could not be read through
        problems = [f"{data.warehouse}: damaged or truncated ({exc}): restore it from a copy"]
        return Verified(problems, "verified the warehouse only: it cannot be read")
    finally:
        con.close()
    counts = f"{len(files)} archive files, {len(views)} views, {len(versions)} prepared versions"
    found = f"{len(problems)} problem(s)" if problems else "no problems"
    return Verified(problems, f"verified {counts}: {found}")


def _manifest_files(con: duckdb.DuckDBPyConnection) -> list[dict]:
    """Each archive file the manifest owns, with its input, size and sha256 when recorded."""
    if not warehouse.has_relation(con, "ingest_manifest"):
        return []
    manifest = con.table("ingest_manifest").to_arrow_table().to_pylist()
    rows = []
    for entry in manifest:
        sizes, shas = entry.get("file_bytes"), entry.get("file_sha256")
        for i, name in enumerate(entry["files"]):
            size, sha = (sizes[i], shas[i]) if sizes and shas else (None, None)
            rows.append({"file": name, "input": entry["input_path"], "bytes": size, "sha": sha})
    return rows


def _archive_problems(con: duckdb.DuckDBPyConnection, data: DataDir) -> list[str]:
    return [p for row in _manifest_files(con) if (p := _file_problem(row, data))]


def _file_problem(row: dict, data: DataDir) -> str | None:
    """What is wrong with one archive file against its manifest record, if anything."""
    path, where = data.root / row["file"], f"(from {row['input']}): {REINGEST}"
    if not path.is_file():
        return f"{path}: missing {where}"
    size = path.stat().st_size
    if row["bytes"] is not None and size != row["bytes"]:
        return f"{path}: {size:,} bytes, the manifest recorded {row['bytes']:,}: truncated {where}"
    if row["sha"] is not None and sha256_of(path) != row["sha"]:
        return f"{path}: its sha256 differs from the manifest's: altered {where}"
    try:
        pq.read_metadata(path)  # an older manifest: the footer, at least, must read
    except (pa.ArrowException, OSError) as exc:
        return f"{path}: not a readable Parquet file ({exc}) {where}"
    return None


def _view_names(con: duckdb.DuckDBPyConnection) -> list[str]:
    return [name for (name,) in warehouse.fetch(con, "inspect_views")]


def _view_problem(con: duckdb.DuckDBPyConnection, name: str) -> str | None:
    """Whether a view still binds: every file it reads exists and has its columns."""
    try:
        con.table(name).limit(0).fetchall()
    except duckdb.Error as exc:
        first = " ".join(str(exc).split())[:300]
        return f"view {name}: does not resolve ({first}): run the stage that builds it again"
    return None


def _versions(con: duckdb.DuckDBPyConnection) -> list[str]:
    if not warehouse.has_relation(con, "data_versions"):
        return []
    return [version for (version,) in warehouse.fetch(con, "inspect_data_versions")]


def _version_problems(version: str, folder: Path) -> list[str]:
    """The files of one prepared version that are missing (prepared.json lists them)."""
    again = "run `vessel-pinn prepare` (delete the folder first if it is damaged)"
    if not (folder / PREPARED_FILE).is_file():
        return [f"{folder}: prepared version {version} has no {PREPARED_FILE}: {again}"]
    try:
        listed = json.loads((folder / PREPARED_FILE).read_text()).get("files", {})
    except (OSError, ValueError) as exc:
        return [f"{folder / PREPARED_FILE}: not readable ({exc}): {again}"]
    names = [*listed.values(), *(f(s) for s in SPLITS for f in (raw_file, scaled_file))]
    missing = [n for n in names if not (folder / n).is_file()]
    return [f"{folder / n}: missing from prepared version {version}: {again}" for n in missing]
