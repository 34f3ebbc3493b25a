"""Benchmark ingest + prepare at 6, 12, 25 and 50 M rows of the Gulf day tiled into months.

The MarineCadastre Gulf of Mexico day (../shared/data/marinecadastre/AIS_2020_01_01_gulf.zip)
is copied over the days of a month with remapped MMSIs into a MarineCadastre-layout CSV zip of
each size, streamed one copy at a time. Each size is ingested and prepared by the real CLI in a
fresh data dir; every stage prints its wall time, rows/s, the peak RSS of its largest process
and of its whole process tree (sampled), and the disk it leaves. Then the slope: time(50 M) over
time(6 M), against 50/6 for linear. Then the monthly case: an archive of `--months` (6) months
of `--month-rows` (6 M) rows each is prepared, one more month is ingested and prepared
incrementally, and that is compared with a full prepare of all the months in a fresh data dir:
the time ratio, and whether every prepared file is identical. Prints figures; asserts nothing.
"""

import argparse
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
GULF = REPO.parent / "shared" / "data" / "marinecadastre" / "AIS_2020_01_01_gulf.zip"
CLI = Path(sys.executable).with_name("vessel-pinn")
CONFIG = REPO / "flows" / "configs" / "gulf.toml"


def folder_bytes(path: Path) -> int:
    return sum(p.stat().st_size for p in Path(path).rglob("*") if p.is_file())


def tree_peak(proc, stop: threading.Event, peak: list[int]) -> None:
    """Sample the summed RSS of `proc` and its descendants until `stop`."""
    import psutil

    root = psutil.Process(proc.pid)
    while not stop.is_set():
        try:
            members = [root, *root.children(recursive=True)]
            peak[0] = max(peak[0], sum(m.memory_info().rss for m in members))
        except psutil.Error:
            pass
        stop.wait(0.2)


def sampled_run(argv: list[str]) -> tuple[bytes, float, int]:
    """Stdout, seconds and peak tree RSS (bytes) of one command; stops the bench if it fails."""
    started, stop, peak = time.perf_counter(), threading.Event(), [0]
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    sampler = threading.Thread(target=tree_peak, args=(proc, stop, peak), daemon=True)
    sampler.start()
    out, err = proc.communicate()
    stop.set()
    sampler.join()
    if proc.returncode:
        sys.exit(f"{' '.join(argv[1:3])} failed:\n{err.decode()[-3000:]}")
    return out, time.perf_counter() - started, peak[0]


def run_stage(args: list[str]) -> tuple[float, int]:
    """Seconds and peak tree RSS (bytes) of one CLI command; stops the bench if it fails."""
    _, seconds, peak = sampled_run([str(CLI), *args])
    return seconds, peak


def measure(zip_path: Path, rows: int, data: Path) -> float:
    """Ingest and prepare one file; print each stage; the total seconds."""
    common = ["--config", str(CONFIG), "--data-dir", str(data), "--quiet"]
    total = 0.0
    for stage, args, folder in (
        ("ingest", ["ingest", str(zip_path), *common], data / "archive"),
        ("prepare", ["prepare", *common], data / "prepared"),
    ):
        seconds, peak = run_stage(args)
        total += seconds
        disk = folder_bytes(folder) / 1e9
        print(
            f"  {stage:<8} {seconds:7.1f} s  {rows / seconds / 1e6:5.2f} M rows/s  "
            f"peak tree RSS {peak / 1e9:5.2f} GB  disk {disk:5.2f} GB"
        )
    warehouse = (data / "warehouse.duckdb").stat().st_size / 1e9
    rate = rows / total / 1e6
    print(f"  total    {total:7.1f} s  ({rate:.2f} M rows/s); warehouse {warehouse:.2f} GB")
    return total


def same_prepared(one: Path, other: Path) -> list[str]:
    """The files of the two data dirs' newest prepared versions whose contents differ."""
    import numpy as np
    import polars as pl

    def newest(data: Path) -> Path:
        return max((data / "prepared").glob("[0-9a-f]*"), key=lambda p: p.stat().st_mtime)

    a, b = newest(one), newest(other)
    differ = sorted({p.name for p in a.iterdir()} ^ {p.name for p in b.iterdir()})
    for path in sorted(a.iterdir()):
        twin = b / path.name
        if not twin.exists():
            continue
        if path.suffix == ".parquet":
            same = pl.read_parquet(path).equals(pl.read_parquet(twin))
        elif path.suffix == ".npy":
            same = np.array_equal(np.load(path), np.load(twin))
        else:
            same = path.read_bytes() == twin.read_bytes()
        differ += [] if same else [path.name]
    return differ


def ingest_and_prepare(files: list[Path], data: Path) -> tuple[float, float, int]:
    """Ingest `files` into `data`, then prepare: seconds of each, and peak tree RSS."""
    common = ["--config", str(CONFIG), "--data-dir", str(data), "--quiet"]
    ingest_s, _ = run_stage(["ingest", *map(str, files), *common])
    prepare_s, peak = run_stage(["prepare", *common])
    return ingest_s, prepare_s, peak


def monthly_case(day, tmp: Path, months: int, rows: int) -> None:
    """An archive of `months` months, one more month incrementally, against a full prepare."""
    from tests.tiling import write_month

    names = [f"2020-{m:02d}" for m in range(1, months + 2)]
    files = []
    for name in names:
        files.append(tmp / f"gulf-{name}.zip")
        write_month(day, files[-1], name, rows)
    archive, fresh = tmp / "monthly", tmp / "monthly-full"
    _, first_s, _ = ingest_and_prepare(files[:-1], archive)
    print(f"\nmonthly: {months} months × {rows / 1e6:g} M rows prepared in {first_s:.1f} s")
    _, new_s, new_peak = ingest_and_prepare(files[-1:], archive)
    idle_s, _ = run_stage(
        ["prepare", "--config", str(CONFIG), "--data-dir", str(archive), "--quiet"]
    )
    _, full_s, full_peak = ingest_and_prepare(files, fresh)
    differ = same_prepared(archive, fresh)
    same = "yes" if not differ else f"no: {', '.join(differ)}"
    print(
        f"  + month {names[-1]}: incremental prepare {new_s:.1f} s (peak {new_peak / 1e9:.2f} "
        f"GB); full prepare of all {months + 1} months {full_s:.1f} s (peak "
        f"{full_peak / 1e9:.2f} GB)\n  incremental / full = {new_s / full_s:.2f} (target ≤ 0.25); "
        f"prepared files identical: {same}\n  a prepare with nothing new takes {idle_s:.1f} s "
        "(the command's start-up, local Prefect server and exit, paid by both); without it: "
        f"{(new_s - idle_s) / (full_s - idle_s):.2f}"
    )


def main() -> None:
    from tests.tiling import read_noaa, write_month

    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--sizes", default="6,12,25,50", help="millions of rows, comma-separated")
    parser.add_argument("--workdir", type=Path, default=None)
    parser.add_argument("--months", type=int, default=6, help="archive months of the monthly case")
    parser.add_argument("--month-rows", type=float, default=6, help="millions of rows per month")
    args = parser.parse_args()
    if not GULF.exists():
        sys.exit(f"{GULF} is missing: this bench needs the shared MarineCadastre day")
    sizes = [int(float(s) * 1e6) for s in args.sizes.split(",") if s]
    day = read_noaa(GULF)
    print(
        f"Gulf day: {day.height:,} rows, {day['MMSI'].n_unique():,} vessels; config {CONFIG.name}"
    )
    with tempfile.TemporaryDirectory(dir=args.workdir) as tmp:
        totals = {}
        for rows in sizes:
            zip_path = Path(tmp) / f"gulf-{rows // 1_000_000}M.zip"
            started = time.perf_counter()
            write_month(day, zip_path, "2020-03", rows)
            print(
                f"\n{rows / 1e6:g} M rows: tiled in {time.perf_counter() - started:.1f} s "
                f"({zip_path.stat().st_size / 1e9:.2f} GB zip)"
            )
            totals[rows] = measure(zip_path, rows, Path(tmp) / f"data-{rows}")
            zip_path.unlink()
        small, large = min(totals, default=0), max(totals, default=0)
        if small != large:
            print(
                f"\nslope: time({large / 1e6:g} M) / time({small / 1e6:g} M) = "
                f"{totals[large] / totals[small]:.2f} (linear: {large / small:.2f}; target ≤ 9)"
            )
        if args.months:
            monthly_case(day, Path(tmp), args.months, int(args.month_rows * 1e6))


if __name__ == "__main__":
    main()
