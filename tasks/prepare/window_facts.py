"""What each segment's windows contribute, kept between prepares by the segment's points: each
window's manoeuvre and the segment's sums for the target statistics, so a prepare computes them
only for the segments it has not seen (in steady state, the new month's)."""

import hashlib
import json
from collections.abc import Callable, Iterator
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import polars as pl
import pyarrow as pa

from tasks import atomic
from tasks.config import WindowsConfig
from tasks.dataset.relative import FRAMES, all_features
from tasks.dataset.target_stats import TARGETS, input_sums, target_sums
from tasks.repo import digest_code
from tasks.trajectory.manoeuvres import manoeuvres

FACTS_CODE = (
    "tasks.prepare.window_facts",
    "tasks.trajectory",
    "tasks.dataset.relative",
    "tasks.dataset.target_stats",
    "models.geodesy",
)
CHUNK_WINDOWS = 10_000  # windows of the shortest horizon computed at once, at most
KEPT_FILES = 4  # facts files in a folder before they are compacted into one
INPUT_COLUMNS = tuple(f"{kind}-{frame}" for frame in FRAMES for kind in ("sum", "square"))


def facts_key(config: WindowsConfig, step_s: float) -> str:
    """16 hex digits of what a segment's facts depend on besides its points."""
    settings = {"windows": config.model_dump(mode="json"), "step_s": step_s}
    settings["code"] = digest_code(*FACTS_CODE)
    return hashlib.sha256(json.dumps(settings, sort_keys=True).encode()).hexdigest()[:16]


def window_counts(length: np.ndarray, input_steps: int, horizon: int) -> np.ndarray:
    """Windows per segment of `length` points: `points − W_in − H + 1`, at least 0."""
    return np.maximum(np.asarray(length, dtype=np.int64) - input_steps - horizon + 1, 0)


def segment_digests(
    raw: np.ndarray, offset: np.ndarray, length: np.ndarray, start_us: np.ndarray
) -> np.ndarray:
    """Per segment (uint64): 64 bits of BLAKE2b over its start time (µs) and its raw rows."""
    out = np.empty(len(offset), dtype=np.uint64)
    for i, (first, n, start) in enumerate(zip(offset, length, start_us, strict=True)):
        digest = hashlib.blake2b(np.int64(start).tobytes(), digest_size=8)
        digest.update(np.ascontiguousarray(raw[first : first + n]).tobytes())
        out[i] = np.frombuffer(digest.digest(), dtype=np.uint64)[0]
    return out


def _by_segment(values: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """Sums (S, …) of consecutive runs of `counts` rows of `values` (N, …); 0 for an empty run."""
    out = np.zeros((len(counts), *values.shape[1:]), dtype=np.float64)
    full = counts > 0
    if full.any():
        first = (np.cumsum(counts) - counts)[full]
        out[full] = np.add.reduceat(values, first, axis=0)
    return out


def _starts(offset: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """The first rows of every window: each segment's `counts` consecutive starts."""
    first = np.cumsum(counts) - counts
    return np.repeat(offset, counts) + np.arange(int(counts.sum())) - np.repeat(first, counts)


def _list_column(codes: np.ndarray, counts: np.ndarray) -> pl.Series:
    offsets = np.concatenate([[0], np.cumsum(counts)]).astype(np.int32)
    return pl.from_arrow(pa.ListArray.from_arrays(pa.array(offsets), pa.array(codes)))


def _sums(
    raw: np.ndarray, offset: np.ndarray, length: np.ndarray, config: WindowsConfig, step_s: float
) -> dict[str, pl.Series]:
    """Each segment's target sums per horizon and input sums of the shortest horizon."""
    w_in, columns = config.input_steps, {}
    for h in config.horizons:
        counts = window_counts(length, w_in, h)
        sums = target_sums(raw, _starts(offset, counts), w_in, h, step_s)
        per_segment = _by_segment(np.stack([sums[t] for t in TARGETS], axis=1), counts)
        for i, target in enumerate(TARGETS):
            columns[f"{target}-h{h}"] = pl.Series(per_segment[:, i])
    counts = window_counts(length, w_in, min(config.horizons))
    for name, values in input_sums(raw, _starts(offset, counts), w_in).items():
        columns[name] = pl.Series(_by_segment(values, counts))
    return columns


def _no_sums(segments: int, config: WindowsConfig) -> dict[str, pl.Series]:
    """The sum columns of `segments` rows, all null."""
    columns = {
        f"{t}-h{h}": pl.Series([None] * segments, dtype=pl.Float64)
        for h in config.horizons
        for t in TARGETS
    }
    for frame in FRAMES:
        dtype = pl.Array(pl.Float64, len(all_features(frame)))
        for kind in ("sum", "square"):
            columns[f"{kind}-{frame}"] = pl.Series([None] * segments, dtype=dtype)
    return columns


def _chunk_facts(
    raw: np.ndarray,
    offset: np.ndarray,
    length: np.ndarray,
    config: WindowsConfig,
    step_s: float,
    with_sums: bool,
) -> pl.DataFrame:
    """The facts of some segments (rows of `raw` at `offset`, `length`), one row each."""
    columns = {}
    for h in config.horizons:
        counts = window_counts(length, config.input_steps, h)
        kinds = manoeuvres(raw, _starts(offset, counts), config.input_steps, h)
        columns[f"manoeuvres-h{h}"] = _list_column(kinds, counts)
    sums = _sums(raw, offset, length, config, step_s) if with_sums else None
    return pl.DataFrame(columns | (sums or _no_sums(len(offset), config)))


def _chunks(length: np.ndarray, config: WindowsConfig) -> Iterator[slice]:
    """Runs of segments with at most CHUNK_WINDOWS windows together (at least one segment)."""
    counts = window_counts(length, config.input_steps, min(config.horizons))
    begin, total = 0, 0
    for i, n in enumerate(counts):
        if total and total + n > CHUNK_WINDOWS:
            yield slice(begin, i)
            begin, total = i, 0
        total += n
    if begin < len(counts):
        yield slice(begin, len(counts))


def segment_facts(
    raw: np.ndarray,
    offset: np.ndarray,
    length: np.ndarray,
    config: WindowsConfig,
    step_s: float,
    with_sums: bool = True,
) -> pl.DataFrame:
    """One row per segment, in order: each horizon's window manoeuvres (`manoeuvres-h<H>`, codes
    into MANOEUVRES) and, `with_sums` (else null), target sums (`offset-h<H>`, `residual-h<H>`)
    and the input sums of the shortest horizon's windows (INPUT_COLUMNS), which the target
    statistics are taken from. A segment's row depends on its rows alone."""

    def chunk(part: slice) -> pl.DataFrame:
        return _chunk_facts(raw, offset[part], length[part], config, step_s, with_sums)

    with ThreadPoolExecutor(max_workers=2) as pool:  # numpy frees the GIL: two chunks at once
        parts = list(pool.map(chunk, _chunks(length, config)))
    if not parts:
        return _chunk_facts(raw, offset, length, config, step_s, with_sums)
    return pl.concat(parts)


def _readable(path: Path) -> pl.DataFrame | None:
    """A facts file, or None (and the file deleted: it is only a cache) if it cannot be read."""
    try:
        return pl.read_parquet(path, glob=False)
    except (OSError, pl.exceptions.PolarsError):
        path.unlink(missing_ok=True)
        return None


def _read(folder: Path) -> pl.DataFrame | None:
    """Every segment's facts kept in `folder`, those with sums first."""
    frames = [f for f in map(_readable, sorted(folder.glob("facts-*.parquet"))) if f is not None]
    if not frames:
        return None
    facts = pl.concat(frames).sort(pl.col(INPUT_COLUMNS[0]).is_null(), maintain_order=True)
    return facts.unique("digest", keep="first", maintain_order=True)


def _store(folder: Path, known: pl.DataFrame | None, new: pl.DataFrame) -> None:
    """Add `new` as one file; past KEPT_FILES, rewrite `known` and `new` as one file."""
    folder.mkdir(parents=True, exist_ok=True)
    files = sorted(folder.glob("facts-*.parquet"))
    rows = new if known is None or len(files) < KEPT_FILES else pl.concat([new, known])
    rows = rows.unique("digest", keep="first", maintain_order=True)
    name = f"facts-{hashlib.sha256(rows['digest'].to_numpy().tobytes()).hexdigest()[:16]}.parquet"
    with atomic.replacing(folder / name) as out:
        rows.write_parquet(out)
    if len(files) >= KEPT_FILES:
        for old in files:
            if old.name != name:
                old.unlink()


def known_facts(
    folder: Path | None,
    digests: np.ndarray,
    needs_sums: np.ndarray,
    compute: Callable[[np.ndarray], pl.DataFrame],
) -> pl.DataFrame:
    """The facts of the segments `digests`, one row each in that order, with sums where
    `needs_sums`: read from `folder` (a cache, or none); the others from `compute(mask of
    them)`, then kept there."""
    wanted = pl.DataFrame({"digest": pl.Series(digests, dtype=pl.UInt64)})
    known = _read(folder) if folder is not None and folder.is_dir() else None
    missing = np.ones(len(digests), dtype=bool)
    if known is not None:
        known = known.join(wanted.unique(), on="digest", how="semi")
        found = wanted.join(known, on="digest", how="left", maintain_order="left")
        present = found["digest"].is_in(known["digest"].implode()).to_numpy()
        summed = found[INPUT_COLUMNS[0]].is_not_null().to_numpy()
        missing = ~present | (needs_sums & ~summed)
        if not missing.any():
            return found
    new = compute(missing).with_columns(wanted.filter(pl.Series(missing))["digest"])
    if folder is not None:
        _store(folder, known, new)
    rows = new if known is None else pl.concat([new, known], how="vertical_relaxed")
    rows = rows.unique("digest", keep="first", maintain_order=True)
    return wanted.join(rows, on="digest", how="left", maintain_order="left")
