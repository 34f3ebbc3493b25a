"""The traffic prior month by month: each month's sums, and their running sums, kept between
prepares, so a new month costs its own sums and one addition, not the whole training split."""

import hashlib
import json
import shutil
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import duckdb

from models.geodesy import EARTH_RADIUS_M
from tasks import atomic, warehouse
from tasks.config import PriorConfig
from tasks.dataset.files import SEGMENTS_FILE, TRIP_POINTS_FILE
from tasks.repo import digest_code

PART_CODE = ("sql/intermediate/prior", "tasks.prepare.prior_parts", "models.geodesy")
BUILDS_AT_ONCE = 2  # DuckDB frees the GIL: two single-threaded builds fill two cores


def parts_key(config: PriorConfig, step_s: float, max_steps: int, ref_lat: float) -> str:
    """16 hex digits of what a month's sums depend on besides its points."""
    settings = {
        "prior": config.model_dump(mode="json"),
        "step_s": step_s,
        "max_steps": max_steps,
        "ref_lat": ref_lat,
        "code": digest_code(*PART_CODE),
    }
    return hashlib.sha256(json.dumps(settings, sort_keys=True).encode()).hexdigest()[:16]


def part_params(config: PriorConfig, step_s: float, max_steps: int, ref_lat: float) -> dict:
    """The bound parameters of `int_prior_month_part`, less its points file."""
    return {
        "ref_lat": ref_lat,
        "cell_m": config.cell_m,
        "sectors": config.sectors,
        "step_s": step_s,
        "max_steps": max_steps,
        "min_speed_mps": config.min_speed_mps,
        "earth_radius_m": EARTH_RADIUS_M,
        "folds": config.folds,
    }


def staged_files(staging: Path) -> dict[str, str]:
    """The staged trip points and segments the prior is built from."""
    staging = Path(staging)
    return {
        "trip_points_file": str(staging / TRIP_POINTS_FILE),
        "segments_file": str(staging / SEGMENTS_FILE),
    }


def month_parts(staging: Path, folder: Path, params: dict, options: dict) -> list[Path]:
    """The sums of every month with training or validation segments, in month order; a month
    whose points or splits are new is summed now (two months at a time)."""
    files = staged_files(staging)
    with duckdb.connect(config=options) as con:
        digests = warehouse.fetch(con, "int_prior_month_digests", files)
    wanted = {m: folder / f"part-{m}-{n}-{digest:016x}.parquet" for m, n, digest in digests}
    missing = [(m, path) for m, path in wanted.items() if not path.exists()]

    def build(job: tuple[str, Path]) -> None:
        month, path = job
        points = Path(staging) / f"prior-points-{month}.parquet"
        with duckdb.connect(config=options) as con:
            warehouse.write_parquet(con, "int_prior_month_points", files | {"month": month}, points)
            with atomic.replacing(path) as out:
                part = params | {"points_file": str(points)}
                warehouse.write_parquet(con, "int_prior_month_part", part, out)
        points.unlink()

    folder.mkdir(parents=True, exist_ok=True)
    with ThreadPoolExecutor(max_workers=BUILDS_AT_ONCE) as pool:
        list(pool.map(build, missing))
    return [wanted[m] for m in sorted(wanted)]


KEPT_SUMS = 3  # running sums kept: a month this far back can change (a cut, a late vessel)


def running_sums(folder: Path, parts: list[Path], options: dict) -> Path:
    """The sums of every month (`parts`, in month order), added one month at a time from the
    last running sums kept whose months' parts are unchanged; the last KEPT_SUMS running sums
    are kept, named by the parts up to them, every other file of the folder deleted. Each key
    is once in the sums and at most once in the part: two values added, in whichever order,
    are the same bits, so an addition may use two threads."""
    options = options | {"threads": BUILDS_AT_ONCE}
    if not parts:
        raise ValueError(f"{folder}: no training or validation points to build the prior from")
    names, chain = [], ""
    for part in parts:
        chain = hashlib.sha256((chain + part.name).encode()).hexdigest()[:16]
        names.append(folder / f"sums-{chain}.parquet")
    done = max((i for i, path in enumerate(names) if path.exists()), default=-1)
    for i in range(done + 1, len(parts)):
        with atomic.replacing(names[i]) as out:
            if i == 0:
                shutil.copyfile(parts[0], out)
                continue
            params = {"sums_file": str(names[i - 1]), "part_file": str(parts[i])}
            with duckdb.connect(config=options) as con:
                warehouse.write_parquet(con, "int_prior_running_sums", params, out)
    for stale in set(folder.glob("*.parquet")) - set(parts) - set(names[-KEPT_SUMS:]):
        stale.unlink()
    return names[-1]
