"""Benchmark the grid fan-out: 8 short runs serially, through the flow on 2 workers, and on two
plain multiprocessing processes (the machine's ceiling). Prints wall times and ratios."""

import multiprocessing
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

ARCHITECTURES = ("lstm", "gru", "cnn", "tcn")


def specs():
    from tasks.runs.spec import RunSpec

    return [
        RunSpec(a, "basic", order, 0.1 if order else 0.0, 10, 0)
        for a in ARCHITECTURES
        for order in (0, 1)
    ]


def config():
    from tasks.config import TrainConfig

    return TrainConfig(epochs=4, patience=5, max_train_windows=20_000, max_validation_windows=2000)


def _one(args):
    from tasks.train.train import train_one

    spec, windows, out = args
    return train_one(spec, windows, config(), out).seconds


def _flow_seconds(runs: list, windows: object, data_dir: Path) -> float:
    """Seconds the grid flow takes to train `runs` on 2 worker processes."""
    from flows.api import shared_api
    from flows.train_grid import grid_flow, task_runner
    from tasks.config import ExecutorConfig
    from tasks.runs.planned import PlannedRun

    planned = [PlannedRun(f"bench-{i}", spec) for i, spec in enumerate(runs)]
    with shared_api():
        runner = task_runner(ExecutorConfig(kind="process", workers=2))
        started = time.perf_counter()
        failed = grid_flow.with_options(task_runner=runner)(
            planned, windows, config(), data_dir, "bench"
        )
        seconds = time.perf_counter() - started
    assert not failed, failed
    return seconds


def main() -> None:
    from tasks.train.train import init_worker, train_one
    from tests.prepared import prepare_ny_week

    with tempfile.TemporaryDirectory(prefix="vessel-pinn-bench-") as tmp:
        work = Path(tmp)
        windows = prepare_ny_week(work / "data")
        runs = specs()
        started = time.perf_counter()
        for i, spec in enumerate(runs):
            train_one(spec, windows, config(), work / "serial" / str(i))
        serial = time.perf_counter() - started

        jobs = [(spec, windows, work / "pool" / str(i)) for i, spec in enumerate(runs)]
        ctx = multiprocessing.get_context("spawn")
        started = time.perf_counter()
        with ctx.Pool(2, initializer=init_worker, initargs=(1,)) as pool:
            pool.map(_one, jobs, chunksize=1)
        ceiling = time.perf_counter() - started

        flow_s = _flow_seconds(runs, windows, work / "data")
    print(
        "8 runs (LSTM, GRU, CNN, TCN basic × no physics / order 1; 4 epochs of ≤ 20,000 windows):"
    )
    print(f"  (a) serial, one process              {serial:7.1f} s")
    print(f"  (b) Prefect flow, 2 worker processes {flow_s:7.1f} s   a/b {serial / flow_s:.2f}x")
    print(f"  (c) 2 plain multiprocessing workers  {ceiling:7.1f} s   a/c {serial / ceiling:.2f}x")
    print(
        f"  efficiency (c)/(b): {ceiling / flow_s:.2f}  (target ≥ 0.9: orchestration costs ≤ 10 %)"
    )


if __name__ == "__main__":
    main()
