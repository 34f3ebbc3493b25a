"""Ingest: one raw AIS file in, canonical month-partitioned Parquet and a manifest row out."""

import errno
import shutil
import tempfile
import time
from collections.abc import Callable, Generator, Mapping
from dataclasses import dataclass, replace
from datetime import UTC, datetime
from pathlib import Path

import duckdb
import polars as pl
import pyarrow.parquet as pq

from tasks import progress, warehouse
from tasks.config import IngestConfig, SourceMapping
from tasks.ingest import archive
from tasks.ingest.csv_chunks import RawBatch
from tasks.ingest.fixes import derive_kinematics
from tasks.ingest.inputs import IngestError, opened, refuse_reissue
from tasks.ingest.interrupt import check_interrupt
from tasks.ingest.parsing import ParsedPositions, ParseSummary, parse_positions, unmapped_warning
from tasks.ingest.prefetch import ahead, ordered_map
from tasks.ingest.readers import ReadError, raw_batch_jobs, read_csv_header, row_index_warning
from tasks.ingest.sources import SourceError, SourceSpec, header_key, resolve_spec
from tasks.lazy_task import task
from tasks.paths import DataDir

PARSED = "parsed.parquet"  # an input's canonical rows, unsorted, before the month split
DERIVED = "derived.parquet"
SCRATCH = {"compression": "none", "use_dictionary": ["source", "source_file"]}
SCRATCH["write_statistics"] = False  # written once, read once, deleted: fast beats small
PARSE_THREADS = 2  # the machine's 2 cores: numpy and polars release the GIL while they parse
NO_SPACE = (errno.ENOSPC, errno.EFBIG, errno.EDQUOT)
NO_SPACE_TEXT = ("No space left on device", "File too large", "Disk quota exceeded")


@dataclass(frozen=True)
class IngestResult:
    """What happened to one input file."""

    input_path: str
    status: str  # ingested | replaced | skipped
    source: str
    rows_read: int
    rows_written: int
    months: tuple[str, ...]
    detail: str = ""
    warning: str = ""


def declared_source(path: Path, user: Mapping[str, SourceMapping]) -> str | None:
    """The one declared CSV mapping whose columns all appear in the file's header, if any."""
    matches = []
    for name, mapping in user.items():
        if mapping.format != "csv":
            continue
        header = {header_key(h) for h in read_csv_header(path, mapping.delimiter)}
        if {header_key(column) for column in mapping.columns.values()} <= header:
            matches.append(name)
    if len(matches) > 1:
        raise SourceError(
            f"{path}: its header fits the declared sources {' and '.join(matches)}; "
            "pass --source to choose"
        )
    return matches[0] if matches else None


def _spec_for(path: Path, source: str | None, user: Mapping[str, SourceMapping]) -> SourceSpec:
    named = source or None
    suffix = path.suffix.lower()
    if named is None and suffix not in (".traj", ".parquet"):
        named = declared_source(path, user)
        if named is None:
            return resolve_spec(path, read_csv_header(path), None, user)
    if suffix == ".parquet" and named in user and user[named].format == "csv":  # its archive
        spec = resolve_spec(path, None, None, user)
        return replace(spec, name=named, mmsi_is_real=user[named].mmsi_is_real)
    spec = resolve_spec(path, None, named, user)
    if spec.format == "csv":
        return resolve_spec(path, read_csv_header(path, spec.delimiter), named, user)
    return spec


def _where(spec: SourceSpec, row: int) -> str:
    if spec.format == "csv":
        return f"line {row + 2}"
    return f"{'point' if spec.format == 'traj' else 'row'} {row + 1}"


LINE_REASONS = {  # lines that are no row at all, as a refusal describes them
    "empty_line": "lines are empty",
    "ragged": "lines have another number of fields than the header",
    "unbalanced_quote": "lines have a quoted field that does not close on its line",
}


def check_parsed(path: Path, spec: SourceSpec, parsed: ParseSummary, limit: float) -> None:
    """Refuse a file with no usable rows or more unparseable rows than `limit` allows."""
    bad = sum(parsed.unparseable.values())
    if parsed.rows_written and bad <= limit * max(parsed.rows_read, 1):
        return
    reason = max(parsed.unparseable, key=parsed.unparseable.get, default=None)
    if reason is None:
        raise IngestError(f"{path}: no rows to ingest")
    row, value = parsed.first_bad[reason]
    head = f"{path}: {bad:,} of {parsed.rows_read:,} rows cannot be parsed"
    if reason in LINE_REASONS:
        raise IngestError(
            f"{head}; {parsed.unparseable[reason]:,} {LINE_REASONS[reason]}, the first at "
            f"{_where(spec, row)}: not a dump of AIS rows"
        )
    column = spec.columns[reason.removeprefix("bad_")][0]
    raise IngestError(
        f"{head}; column {column!r} first fails at {_where(spec, row)} (value {value!r}); "
        f"expected {spec.timestamp_format or 'ISO 8601' if reason == 'bad_ts' else 'a number'}"
    )


def _parsed_batches(
    path: Path, spec: SourceSpec
) -> Generator[tuple[RawBatch, ParsedPositions], None, None]:
    """Raw and typed rows of each batch, in order: chunks read ahead in one thread, parsed and
    typed in PARSE_THREADS."""

    def parsed(job: Callable[[], RawBatch]) -> tuple[RawBatch, ParsedPositions]:
        batch = job()
        return batch, parse_positions(batch.frame, spec, path.name)

    return ordered_map(parsed, ahead(raw_batch_jobs(path, spec)), PARSE_THREADS)


def _parse(path: Path, spec: SourceSpec, config: IngestConfig, workdir: Path) -> ParseSummary:
    """Parse batch by batch into `workdir/parsed.parquet`; refuse what is mostly unparseable."""
    summary, writer, batches = ParseSummary(), None, _parsed_batches(path, spec)
    try:
        for batch, parsed in batches:
            check_interrupt(path)
            summary = summary.add(parsed, batch)
            if parsed.frame.height:
                table = parsed.frame.to_arrow()
                writer = writer or pq.ParquetWriter(workdir / PARSED, table.schema, **SCRATCH)
                writer.write_table(table)
    except (ReadError, SourceError) as exc:
        raise IngestError(str(exc)) from exc
    finally:
        batches.close()  # a failure here stops the parsing threads and the read-ahead now
        if writer is not None:
            writer.close()
    check_parsed(path, spec, summary, config.max_unparseable_fraction)
    if spec.positions_only:  # derived kinematics need each vessel's whole track
        frame = derive_kinematics(
            pl.read_parquet(workdir / PARSED, glob=False), config.derive_max_gap_s
        )
        frame.write_parquet(workdir / DERIVED)  # not over PARSED: the frame may map that file
        (workdir / DERIVED).replace(workdir / PARSED)
    return summary


def ingest_file(
    path: Path,
    data_dir: Path,
    config: IngestConfig,
    sources: Mapping[str, SourceMapping],
    source: str | None = None,
    replace: bool = False,
) -> IngestResult:
    """Ingest one file idempotently by content; all of it lands, or nothing does."""
    started = time.perf_counter()
    path, data_dir = opened(path, data_dir), Path(data_dir).resolve()
    progress.report(f"  {path.name}: hashing {path.stat().st_size / 1e6:,.1f} MB")
    sha = archive.sha256_of(path)
    with warehouse.connect(data_dir) as con:
        archive.ensure_manifest(con)
        archive.remove_orphans(con, data_dir)
        known_as = archive.find_by_sha(con, sha)
        if known_as is not None:
            return IngestResult(str(path), "skipped", "", 0, 0, (), f"same content as {known_as}")
        previous = archive.find_by_path(con, str(path))
        refuse_reissue(path, previous, replace)
        try:
            spec = _spec_for(path, source, sources)
        except (ReadError, SourceError) as exc:
            raise IngestError(str(exc)) from exc
        progress.report(f"  {path.name}: reading as {spec.name}")
        entry = _store(con, path, sha, spec, config, data_dir, started, previous)
        archive.remove_orphans(con, data_dir)
    progress.report(f"  {path.name}: {entry.rows_written:,} rows → {', '.join(entry.months)}")
    warning = _warnings(path, spec, entry)
    if warning:
        progress.report(f"  warning: {warning}")
    status = "replaced" if previous is not None else "ingested"
    months = tuple(entry.months)
    return IngestResult(
        str(path), status, spec.name, entry.rows_read, entry.rows_written, months, warning=warning
    )


def _warnings(path: Path, spec: SourceSpec, entry: archive.ManifestEntry) -> str:
    """An ignored row-index column and unmapped ship-type texts, in one warning."""
    found = (
        row_index_warning(path, spec),
        unmapped_warning(path, spec.name, entry.unmapped_ship_types),
    )
    return "; ".join(w for w in found if w)


def _no_space(exc: BaseException) -> bool:
    """Whether `exc` says the disk (or a file-size limit) is full, whoever raised it."""
    return getattr(exc, "errno", None) in NO_SPACE or any(t in str(exc) for t in NO_SPACE_TEXT)


def _store(
    con: duckdb.DuckDBPyConnection,
    path: Path,
    sha: str,
    spec: SourceSpec,
    config: IngestConfig,
    data_dir: Path,
    started: float,
    previous: archive.ManifestEntry | None,
) -> archive.ManifestEntry:
    """Stage and commit one input; a full disk is an IngestError and leaves nothing behind."""
    staged: list[tuple[str, Path, Path]] = []
    try:
        entry, staged = _stage(path, sha, spec, config, data_dir, started)
        archive.commit(con, entry, staged, previous)
    except Exception as exc:
        if _no_space(exc):
            raise IngestError(
                f"{data_dir}: no space left while ingesting {path.name} ({exc}); nothing of it "
                "was stored: free some space and ingest it again"
            ) from exc
        raise
    finally:
        for _, tmp, _ in staged:
            tmp.unlink(missing_ok=True)
    return entry


def _stage(
    path: Path, sha: str, spec: SourceSpec, config: IngestConfig, data_dir: Path, started: float
) -> tuple[archive.ManifestEntry, list[tuple[str, Path, Path]]]:
    scratch = DataDir(data_dir).tmp
    scratch.mkdir(parents=True, exist_ok=True)
    workdir = Path(tempfile.mkdtemp(prefix=archive.SCRATCH_PREFIX, dir=scratch))
    staged: list[tuple[str, Path, Path]] = []
    try:
        parsed = _parse(path, spec, config, workdir)
        staged = archive.write_months(workdir / PARSED, data_dir, sha, workdir)
    except BaseException:
        for _, tmp, _ in staged:
            tmp.unlink(missing_ok=True)
        raise
    finally:
        shutil.rmtree(workdir, ignore_errors=True)
    entry = archive.ManifestEntry(
        input_path=str(path),
        sha256=sha,
        source=spec.name,
        rows_read=parsed.rows_read,
        rows_written=parsed.rows_written,
        unparseable=parsed.unparseable,
        months=[month for month, _, _ in staged],
        files=[archive.relative_name(final, data_dir) for _, _, final in staged],
        ingested_at=datetime.now(UTC).replace(tzinfo=None),
        seconds=time.perf_counter() - started,
        unmapped_ship_types=parsed.unmapped_ship_types,
        lossy_rows=parsed.lossy_rows,
        file_bytes=[tmp.stat().st_size for _, tmp, _ in staged],
        file_sha256=[archive.sha256_of(tmp) for _, tmp, _ in staged],
    )
    return entry, staged


@task(task_run_name="ingest-{path.name}")
def ingest_file_task(
    path: Path,
    data_dir: Path,
    config: IngestConfig,
    sources: Mapping[str, SourceMapping],
    source: str | None = None,
    replace: bool = False,
) -> IngestResult:
    """Prefect task over `ingest_file`."""
    return ingest_file(path, data_dir, config, sources, source, replace)
