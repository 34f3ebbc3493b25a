"""Benchmark ingest against DuckDB's own read → sort → Parquet floor on the same file.

On the Gulf day (`../shared/data/marinecadastre/AIS_2020_01_01_gulf.zip`, 1.96 M rows): the
floor is DuckDB reading the CSV, sorting by MMSI and time and writing one Parquet file (the
zip's floor adds Python's unzip to a temporary CSV). Against it, `ingest_file` in-process (the
work: hashing, line accounting, parsing, types, the archive) and `vessel-pinn ingest` as a user
runs it (adding start-up and the flow), each into a fresh data dir, interleaved, median of
`--repeats`. Target: ingest ≤ 1.5× the floor at `warehouse.memory_limit` (2 GB). Prints figures.
`--tiled 50` measures the same on the Gulf day tiled to 50 M rows over a month (a zip written
as `bench/scale.py` writes it, MMSIs remapped per copy; one run: the floor, and `ingest_file` of
the zip and of its CSV, with the peak memory of each).
"""

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
import zipfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
GULF = REPO.parent / "shared" / "data" / "marinecadastre" / "AIS_2020_01_01_gulf.zip"
FLOOR_SQL = """
copy (select * from read_csv($csv) order by MMSI, BaseDateTime)
to '{out}' (format parquet)
"""


def unzip(zip_path: Path, folder: Path) -> Path:
    """The zip's one CSV, extracted into `folder`."""
    with zipfile.ZipFile(zip_path) as archive:
        name = next(n for n in archive.namelist() if n.endswith(".csv"))
        return Path(archive.extract(name, folder))


def floor_seconds(csv: Path, out: Path) -> float:
    """DuckDB's read_csv → order by → Parquet, 2 GB memory limit."""
    import duckdb

    started = time.perf_counter()
    con = duckdb.connect(config={"memory_limit": "2GB"})
    con.execute(FLOOR_SQL.format(out=out), {"csv": str(csv)})  # out: a temp path of ours
    con.close()
    return time.perf_counter() - started


def ingest_seconds(path: Path, data: Path) -> float:
    """`ingest_file` of one file into a fresh data dir, in this process."""
    from tasks.config import IngestConfig
    from tasks.ingest.files import ingest_file

    started = time.perf_counter()
    ingest_file(path, data, IngestConfig(), {})
    return time.perf_counter() - started


def command_seconds(path: Path, data: Path) -> float:
    """`vessel-pinn ingest FILE` as a subprocess: start-up, flow and all."""
    started = time.perf_counter()
    command = [sys.executable, "-m", "flows.cli", "ingest", str(path), "--data-dir", str(data)]
    subprocess.run(command, cwd=REPO, check=True, capture_output=True)
    return time.perf_counter() - started


def peak_mb() -> float:
    """This process's peak resident memory so far (Linux `VmHWM`), in MB."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def _timed_child(what: str, path: Path, out: Path) -> tuple[float, float]:
    """Seconds and peak MB of `floor` or `ingest` of `path` in a fresh child process."""
    code = (
        "import sys; sys.path.insert(0, sys.argv[1]); sys.path.insert(0, sys.argv[1] + '/bench');"
        "import ingest_floor as b; from pathlib import Path;"
        "f = b.floor_seconds if sys.argv[2] == 'floor' else b.ingest_seconds;"
        "print(f(Path(sys.argv[3]), Path(sys.argv[4])), b.peak_mb())"
    )
    command = [sys.executable, "-c", code, str(REPO), what, str(path), str(out)]
    done = subprocess.run(command, check=True, capture_output=True, text=True)
    seconds, peak = done.stdout.split()[-2:]
    return float(seconds), float(peak)


def tiled(millions: int) -> None:
    """The floor and ingest of the Gulf day tiled to `millions` M rows, one run each."""
    sys.path.insert(0, str(REPO))
    from tests.tiling import read_noaa, write_month

    with tempfile.TemporaryDirectory(prefix="vessel-pinn-bench-") as tmp:
        work = Path(tmp)
        rows = write_month(read_noaa(GULF), work / "tiled.zip", "2020-03", millions * 1_000_000)
        started = time.perf_counter()
        csv = unzip(work / "tiled.zip", work / "csv")
        unzipped = time.perf_counter() - started
        floor, floor_mb = _timed_child("floor", csv, work / "floor.parquet")
        runs = {
            "ingest_file, CSV": (_timed_child("ingest", csv, work / "a"), floor),
            "ingest_file, zip": (
                _timed_child("ingest", work / "tiled.zip", work / "b"),
                floor + unzipped,
            ),
        }
    print(f"the Gulf day tiled to {rows:,} rows, one run (target: ingest ≤ 1.5× floor, ≤ 2 GB)")
    print(
        f"  {'floor, CSV':<17} {floor:7.1f} s  peak {floor_mb:6.0f} MB  "
        f"(unzip first: +{unzipped:.1f} s)"
    )
    for name, ((seconds, mb), base) in runs.items():
        verdict = "met" if seconds / base <= 1.5 else "missed"
        print(
            f"  {name:<17} {seconds:7.1f} s  peak {mb:6.0f} MB  "
            f"{seconds / base:5.2f}x floor  {verdict}"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--tiled", type=int, metavar="MILLIONS", help="the tiled case instead")
    args = parser.parse_args()
    if not GULF.exists():
        raise SystemExit(f"{GULF} is not here: this benchmark needs the shared data")
    if args.tiled:
        tiled(args.tiled)
        return
    timed: dict[str, list[float]] = {}
    with tempfile.TemporaryDirectory(prefix="vessel-pinn-bench-") as tmp:
        work = Path(tmp)
        for k in range(args.repeats):  # interleaved
            started = time.perf_counter()
            csv = unzip(GULF, work / f"csv-{k}")
            unzipped = time.perf_counter() - started
            floor = floor_seconds(csv, work / f"floor-{k}.parquet")
            runs = {
                "floor, CSV": floor,
                "floor, zip (unzip + CSV)": unzipped + floor,
                "ingest_file, CSV": ingest_seconds(csv, work / f"a-{k}"),
                "ingest_file, zip": ingest_seconds(GULF, work / f"b-{k}"),
                "vessel-pinn ingest, CSV": command_seconds(csv, work / f"c-{k}"),
                "vessel-pinn ingest, zip": command_seconds(GULF, work / f"d-{k}"),
            }
            for name, seconds in runs.items():
                timed.setdefault(name, []).append(seconds)
    _print({name: statistics.median(values) for name, values in timed.items()}, args.repeats)


def _print(median: dict[str, float], repeats: int) -> None:
    print(f"the Gulf day, median of {repeats} interleaved runs (target: ingest ≤ 1.5× floor)")
    for name, seconds in median.items():
        floor = median["floor, zip (unzip + CSV)" if "zip" in name else "floor, CSV"]
        ratio = seconds / floor
        verdict = "" if name.startswith("floor") else ("  met" if ratio <= 1.5 else "  missed")
        print(f"  {name:<28} {seconds:6.2f} s  {ratio:5.2f}x floor{verdict}")


if __name__ == "__main__":
    sys.path.insert(0, str(REPO))
    main()
