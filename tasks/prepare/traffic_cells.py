"""The traffic prior: `int_traffic_cells` over the staged training split, written to Parquet."""

from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import duckdb

from models.geodesy import EARTH_RADIUS_M
from tasks import atomic, progress, warehouse
from tasks.config import PriorConfig, WarehouseConfig
from tasks.dataset.files import SEGMENTS_FILE, TRAFFIC_CELLS_FILE, TRIP_POINTS_FILE, fold_cells_file
from tasks.lazy_task import task

BUILDS_AT_ONCE = 2  # DuckDB frees the GIL: two single-threaded builds fill two cores


def prior_params(
    staging: Path, config: PriorConfig, step_s: float, max_steps: int, left_out: int = -1
) -> dict:
    """The bound parameters of `int_traffic_cells` for a staged version (`left_out`: the fold
    of training vessels to leave out, -1 for none)."""
    return {
        "trip_points_file": str(staging / TRIP_POINTS_FILE),
        "segments_file": str(staging / SEGMENTS_FILE),
        "cell_m": config.cell_m,
        "sectors": config.sectors,
        "step_s": step_s,
        "max_steps": max_steps,
        "min_speed_mps": config.min_speed_mps,
        "earth_radius_m": EARTH_RADIUS_M,
        "folds": config.folds,
        "left_out_fold": left_out,
    }


def build_traffic_prior(
    staging: Path,
    config: PriorConfig,
    step_s: float,
    max_steps: int,
    resources: WarehouseConfig | None = None,
) -> int:
    """Write `traffic_cells.parquet` into a staged version from its training split, and one
    prior per fold of training vessels left out; the whole prior's rows.

    One thread: the cells' means are then summed in one order, so a version's prior is the
    same, bit for bit, however often it is built.
    """
    resources = resources or WarehouseConfig()
    options = {"memory_limit": resources.memory_limit, "threads": 1}
    files = {-1: TRAFFIC_CELLS_FILE} | {k: fold_cells_file(k) for k in range(config.folds)}

    def build(left_out: int) -> None:  # one connection per build: two run side by side
        params = prior_params(Path(staging), config, step_s, max_steps, left_out)
        with (
            duckdb.connect(config=options) as con,
            atomic.replacing(staging / files[left_out]) as out,
        ):
            warehouse.write_parquet(con, "int_traffic_cells", params, out)

    staging = Path(staging)
    with ThreadPoolExecutor(max_workers=BUILDS_AT_ONCE) as pool:
        list(pool.map(build, files))
    with duckdb.connect() as con:
        whole = str(staging / TRAFFIC_CELLS_FILE)
        return warehouse.fetch(con, "int_prior_cells_written", {"f": whole})[0][0]


@task(task_run_name="traffic-prior")
def traffic_prior_task(
    staging: str, config: PriorConfig, step_s: float, max_steps: int, resources: WarehouseConfig
) -> int:
    """Prefect task over `build_traffic_prior`."""
    progress.report("prepare: the traffic prior")
    return build_traffic_prior(Path(staging), config, step_s, max_steps, resources)
