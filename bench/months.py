"""Benchmark the monthly deployment over 1…12 months: does month k cost what month 2 costs?

The MarineCadastre Gulf of Mexico day is tiled into one MarineCadastre-layout dump per month (as
`bench/scale.py` tiles: the day's copies over the month's days, MMSIs remapped per copy, so the
same vessels come back every month). Month after month, in one data dir, each dump goes through
the monthly run in one process under one local Prefect API (as `vessel-pinn run`): ingest,
prepare, train (the grid, time split), evaluate, report, each timed. The config is
`flows/configs/monthly.toml` with its grid cut to one small model (BENCH_OVERRIDES), so training
measures the run's cost, not the grid's size. Per month it prints each stage's seconds (the
prepare's: the median of three runs of the same incremental prepare, two of them on copies of
the data dir made just before; `whole` is the month's own run, the copies' not counted), the
peak RSS of the month's process tree, the data dir's size before and after `vessel-pinn gc
--yes` (run after every month, as a deployment that keeps its disk in check would), and the
ratio of month k's prepare and whole run to month 2's. The prepare's ratio is to month 2's
prepare measured again alongside month k's (`m2 now`: the median of three runs on copies of
month 2's data dir as it was before its prepare, each right after one of month k's), since a
shared machine's speed drifts by a fifth over minutes; the whole run's is to month 2's as it
ran. Then a full prepare of the same months
in a fresh data dir, at 2 months and at the last, against the incremental prepare of that
month. Prints; asserts nothing.
"""

import argparse
import json
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
from bench.scale import folder_bytes, sampled_run  # noqa: E402  (after the repository is on the path)

GULF = REPO.parent / "shared" / "data" / "marinecadastre" / "AIS_2020_01_01_gulf.zip"
MONTHLY = REPO / "flows" / "configs" / "monthly.toml"
BENCH_OVERRIDES = {
    "grid": {
        "architectures": ["lstm"],
        "orders": [0],
        "lambdas": [0.1],
        "seeds": [0],
        "contexts": ["none"],
    },
    "train": {"epochs": 2, "patience": 2, "epoch_windows": 20000, "max_validation_windows": 2000},
    "executor": {"kind": "process", "workers": 2},
}


def _toml_value(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    return repr(value)


def bench_config(out: Path) -> Path:
    """`monthly.toml` with BENCH_OVERRIDES, written as TOML to `out`."""
    config = tomllib.loads(MONTHLY.read_text())
    for section, values in BENCH_OVERRIDES.items():
        config.setdefault(section, {}).update(values)
    lines = []
    for section, values in config.items():
        lines += [f"[{section}]", *(f"{k} = {_toml_value(v)}" for k, v in values.items()), ""]
    out.write_text("\n".join(lines))
    return out


PREPARE_RUNS = 3  # a month's prepare: the median of the run and of runs on copies made before


def _timed(prepare, folder: Path) -> tuple[dict, float]:
    began = time.perf_counter()
    outcome = prepare(folder)
    return outcome, time.perf_counter() - began


def _on_a_copy(prepare, source: Path, copy: Path) -> float:
    shutil.copytree(source, copy, symlinks=True)
    try:
        return _timed(prepare, copy)[1]
    finally:
        shutil.rmtree(copy, ignore_errors=True)


def repeated_prepare(prepare, data: Path, reference: Path | None) -> tuple[dict, dict]:
    """`prepare(data)`'s outcome and seconds: `prepare` the median of it and of PREPARE_RUNS − 1
    runs of the same prepare on copies of `data` made just before it (a month's prepare runs
    only once on its own data dir); `reference`, with a `reference` dir (month 2's data dir as
    it was before its prepare), the median of as many runs of month 2's prepare, each on a fresh
    copy right after one of this month's, so that the ratio of the two is measured at the same
    time (a shared machine's speed drifts by a fifth over minutes); `repeats` what the copies
    and the extra runs took."""
    started = time.perf_counter()
    copies = [data.with_name(f"{data.name}-copy{i}") for i in range(PREPARE_RUNS - 1)]
    for copy in copies:
        shutil.copytree(data, copy, symlinks=True)
    own, month_2 = [], []
    try:
        outcome, first = _timed(prepare, data)  # month 1 of a time split raises here
        for folder in [None, *copies]:
            own.append(first if folder is None else _timed(prepare, folder)[1])
            if reference is not None:
                month_2.append(_on_a_copy(prepare, reference, data.with_name("reference")))
    finally:
        for copy in copies:
            shutil.rmtree(copy, ignore_errors=True)
    seconds = {"prepare": statistics.median(own), "repeats": time.perf_counter() - started - first}
    return outcome, seconds | ({"reference": statistics.median(month_2)} if month_2 else {})


def one_month(
    dump: str, config_path: str, data_dir: str, build_dir: str, snapshot: str, reference: str
) -> dict:
    """Run one month through ingest, prepare, train, evaluate and report; seconds of each (the
    prepare's: `repeated_prepare`, against `reference` unless it is "-"). A `snapshot` path
    (unless "-") gets a copy of the data dir as it is before the prepare."""
    from flows.edge import setup_output

    setup_output(verbose=False, quiet=True)
    from flows.api import shared_api
    from tasks.config import load_config

    config, data, seconds = load_config(config_path), Path(data_dir), {}
    month_2 = None if reference == "-" else Path(reference)

    def prepare() -> tuple[dict, dict]:
        if snapshot != "-":
            shutil.copytree(data, snapshot, symlinks=True)
        return repeated_prepare(lambda d: prepare_flow(config, d), data, month_2)

    started = time.perf_counter()
    with shared_api(("flows.pipeline", "great_expectations")):
        from flows.ingest import ingest_flow
        from flows.prepare import prepare_flow
        from flows.report import report_flow
        from flows.train_grid import train_flow

        seconds["start-up"] = time.perf_counter() - started
        stages = (
            ("ingest", lambda: ingest_flow([dump], config, data)),
            ("prepare", prepare),
            ("train", lambda: train_flow(config, data)),
            ("report", lambda: report_flow(config, data, Path(build_dir))),
        )
        return {"seconds": seconds, "stopped": _run_stages(stages, seconds)}


def _run_stages(stages: tuple, seconds: dict) -> str | None:
    """Run `(name, call)` stages in order, each timed into `seconds`; the line a failed one
    stopped at (month 1 of a time split), else None."""
    for stage, call in stages:
        began = time.perf_counter()
        try:
            outcome = call()
        except Exception as exc:
            return f"{stage}: {exc}".splitlines()[0]
        seconds[stage] = time.perf_counter() - began
        if stage == "prepare":
            outcome, timings = outcome
            seconds |= timings
        if stage == "train":  # the evaluation is the train flow's last task
            seconds["evaluate"] = outcome["evaluate_s"]
            seconds["train"] -= outcome["evaluate_s"]
    return None


def measured(args: list[str]) -> tuple[dict, float, int]:
    """Run this file with `args` in a child: its JSON answer, wall seconds, peak tree RSS."""
    out, seconds, peak = sampled_run([sys.executable, __file__, *args])
    return json.loads(out.decode().strip().splitlines()[-1]), seconds, peak


def full_prepare(dumps: list[Path], config: Path, data: Path) -> float:
    """Seconds of one prepare of every dump at once, in a fresh data dir (ingested first)."""
    answer, _, _ = measured(["--full", str(config), str(data), *map(str, dumps)])
    return answer["prepare"]


def prepare_all(config_path: str, data_dir: str, dumps: list[str]) -> dict:
    """Ingest `dumps`, then time one prepare of them all (the child of `full_prepare`)."""
    from flows.edge import setup_output

    setup_output(verbose=False, quiet=True)
    from flows.api import shared_api
    from tasks.config import load_config

    config = load_config(config_path)
    with shared_api(("flows.prepare", "great_expectations")):
        from flows.ingest import ingest_flow
        from flows.prepare import prepare_flow

        ingest_flow(dumps, config, Path(data_dir))
        started = time.perf_counter()
        prepare_flow(config, Path(data_dir))
        return {"prepare": time.perf_counter() - started}


STAGES = ("ingest", "prepare", "train", "evaluate", "report")


def swept_bytes(data: Path) -> tuple[int, int]:
    """The data dir's size, then its size after `vessel-pinn gc --yes` (the documented sweep)."""
    before = folder_bytes(data)
    cli = Path(sys.executable).with_name("vessel-pinn")
    subprocess.run(
        [str(cli), "gc", "--yes", "--data-dir", str(data)], check=True, capture_output=True
    )
    return before, folder_bytes(data)


def print_month(
    k: int, answer: dict, wall: float, peak: int, disk: tuple[int, int], base: dict | None
) -> None:
    seconds = answer["seconds"]
    cells = " ".join(f"{seconds.get(s, float('nan')):8.1f}" for s in STAGES)
    own = seconds.get("prepare", float("nan")) if k == 2 else float("nan")
    month_2 = seconds.get("reference", own)  # month 2's prepare, measured alongside
    ratios = "     –      –"
    if base and not answer["stopped"]:
        ratios = f"{seconds['prepare'] / month_2:6.2f} {wall / base['wall']:6.2f}"
    sizes = f"{disk[0] / 1e6:8.1f} {disk[1] / 1e6:8.1f}"
    row = f"{k:5d} {cells} {wall:8.1f} {peak / 1e9:7.2f} {sizes} {month_2:7.1f} {ratios}"
    print(row, flush=True)
    if answer["stopped"]:
        print(f"      stopped at {answer['stopped']}", flush=True)


def run_months(day, tmp: Path, months: int, rows: int) -> None:
    """Every month in one data dir, then full prepares at 2 months and at the last month."""
    from tests.tiling import write_month

    config, data = bench_config(tmp / "monthly-bench.toml"), tmp / "data"
    print(f"config: monthly.toml with {json.dumps(BENCH_OVERRIDES)}")
    head = " ".join(f"{s:>8}" for s in STAGES)
    print(f"\nmonth {head}    whole peak GB  data MB after gc  m2 now prep/2 run/2")
    dumps, base, incremental = [], None, {}
    for k in range(1, months + 1):
        dumps.append(tmp / f"gulf-2020-{k:02d}.zip")
        write_month(day, dumps[-1], f"{2020 + (k - 1) // 12}-{(k - 1) % 12 + 1:02d}", rows)
        args = ["--one", str(dumps[-1]), str(config), str(data), str(tmp / "build")]
        snapshot = str(tmp / "month-2-before-prepare")  # made by month 2, read by later months
        extra = [snapshot, "-"] if k == 2 else ["-", snapshot if k > 2 else "-"]
        answer, wall, peak = measured([*args, *extra])
        wall -= answer["seconds"].get("repeats", 0.0)  # the month's run, less the repeats
        if k == 2:
            base = {"prepare": answer["seconds"]["prepare"], "wall": wall}
        incremental[k] = answer["seconds"].get("prepare")
        print_month(k, answer, wall, peak, swept_bytes(data), base)
    for k in sorted(k for k in {2, months} if 2 <= k <= months):
        full = full_prepare(dumps[:k], config, tmp / f"full-{k}")
        print(
            f"\nat {k} months: incremental prepare of month {k} {incremental[k]:.1f} s, full "
            f"prepare of all {k} months {full:.1f} s: incremental / full = "
            f"{incremental[k] / full:.2f}"
        )


def main() -> None:
    from tests.tiling import read_noaa

    if sys.argv[1:2] == ["--one"]:
        print(json.dumps(one_month(*sys.argv[2:8])))
        return
    if sys.argv[1:2] == ["--full"]:
        print(json.dumps(prepare_all(sys.argv[2], sys.argv[3], sys.argv[4:])))
        return
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--months", type=int, default=12)
    parser.add_argument("--month-rows", type=float, default=2, help="millions of rows a month")
    parser.add_argument("--workdir", type=Path, default=None)
    args = parser.parse_args()
    if not GULF.exists():
        sys.exit(f"{GULF} is missing: this bench needs the shared MarineCadastre day")
    day = read_noaa(GULF)
    vessels = day["MMSI"].n_unique()
    print(f"Gulf day: {day.height:,} rows, {vessels:,} vessels; {args.months} months")
    with tempfile.TemporaryDirectory(dir=args.workdir) as tmp:
        run_months(day, Path(tmp), args.months, int(args.month_rows * 1e6))


if __name__ == "__main__":
    main()
