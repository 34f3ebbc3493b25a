"""The traffic prior: `int_traffic_cells` over the staged training split, written to Parquet."""

import shutil
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import duckdb

from tasks import atomic, progress, warehouse
from tasks.config import PriorConfig, WarehouseConfig
from tasks.dataset.files import TRAFFIC_CELLS_FILE, fold_cells_file
from tasks.lazy_task import task
from tasks.paths import DataDir
from tasks.prepare.prior_parts import (
    BUILDS_AT_ONCE,
    month_parts,
    part_params,
    parts_key,
    running_sums,
    staged_files,
)

PARTS_IN_STAGING = "prior_parts"  # without a data dir: parts built in the staging folder, then gone


def reference_latitude(staging: Path, options: dict) -> float:
    """The whole-degree latitude the grid is true at (`int_prior_reference`)."""
    with duckdb.connect(config=options) as con:
        return float(warehouse.fetch(con, "int_prior_reference", staged_files(staging))[0][0])


def build_traffic_prior(
    staging: Path,
    config: PriorConfig,
    step_s: float,
    max_steps: int,
    resources: WarehouseConfig | None = None,
    data_dir: Path | None = None,
) -> int:
    """Write `traffic_cells.parquet` into a staged version from its training split, and one
    prior per fold of training vessels left out; the whole prior's rows.

    Each month's sums, and the running sums up to it, are kept in `DataDir.prior_parts`: a
    month is summed once for its points. One DuckDB thread per build: sums are taken in one
    order, so a version's prior is the same, bit for bit, from however many prepares.
    """
    resources, staging = resources or WarehouseConfig(), Path(staging)
    options = {"memory_limit": resources.memory_limit, "threads": 1}
    ref_lat = reference_latitude(staging, options)
    key = parts_key(config, step_s, max_steps, ref_lat)
    root = DataDir(data_dir).prior_parts(key) if data_dir else staging / PARTS_IN_STAGING
    params = part_params(config, step_s, max_steps, ref_lat)
    sums = running_sums(root, month_parts(staging, root, params, options), options)
    files = {-1: TRAFFIC_CELLS_FILE} | {k: fold_cells_file(k) for k in range(config.folds)}

    def build(left_out: int) -> None:  # one connection per build: two run side by side
        params = {"sums_file": str(sums), "ref_lat": ref_lat, "left_out_fold": left_out}
        with (
            duckdb.connect(config=options) as con,
            atomic.replacing(staging / files[left_out]) as out,
        ):
            warehouse.write_parquet(con, "int_traffic_cells", params, out)

    with ThreadPoolExecutor(max_workers=BUILDS_AT_ONCE) as pool:
        list(pool.map(build, files))
    if data_dir is None:
        shutil.rmtree(root)
    with duckdb.connect() as con:
        whole = str(staging / TRAFFIC_CELLS_FILE)
        return warehouse.fetch(con, "int_prior_cells_written", {"f": whole})[0][0]


@task(task_run_name="traffic-prior")
def traffic_prior_task(
    data_dir: Path,
    staging: str,
    config: PriorConfig,
    step_s: float,
    max_steps: int,
    resources: WarehouseConfig,
) -> int:
    """Prefect task over `build_traffic_prior`, the parts kept in `data_dir`'s cache."""
    progress.report("prepare: the traffic prior")
    return build_traffic_prior(Path(staging), config, step_s, max_steps, resources, data_dir)
