"""Benchmark the SQL stages on the NY Harbor week tiled to ≥ 20 M rows, against a floor and peers.

Each variant runs in its own process so its peak memory (max RSS) is its own. Prints rows/s,
peak memory and ratios measured in this run; asserts nothing.
"""

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

GAP_S = 3600
MIN_SOG = 0.5


def tile_archive(workdir: Path, rows: int) -> list[str]:
    """Ingest the NY week, then tile it with shifted MMSIs and weeks into 8 time-ordered files."""
    import duckdb

    from tasks.config import IngestConfig
    from tasks.ingest.files import ingest_file
    from tasks.samples import bundled_sample_path

    ingest_file(bundled_sample_path(), workdir / "seed", IngestConfig(), {})
    seed = str(next((workdir / "seed" / "archive").rglob("*.parquet")))
    con = duckdb.connect()
    base = con.execute("select count(*) from read_parquet($p)", {"p": seed}).fetchall()[0][0]
    copies = -(-rows // base)
    files = []
    for part in range(8):
        target = workdir / f"tiled-{part}.parquet"
        con.execute(
            "copy (select mmsi + k * 1000000 as mmsi, ts + k * interval 7 day as ts,"
            " * exclude (mmsi, ts) from read_parquet($p), range($lo, $hi) as r(k) order by ts)"
            f" to '{target}' (format parquet, compression zstd)",
            {"p": seed, "lo": part * copies // 8, "hi": (part + 1) * copies // 8},
        )
        files.append(str(target))
    return files


def run_floor(files: list[str], out: Path) -> int:
    import duckdb

    con = duckdb.connect()
    con.execute(
        f"copy (select * from read_parquet($f) order by mmsi, ts) to '{out}' (format parquet)",
        {"f": files},
    )
    return con.execute("select count(*) from read_parquet($f)", {"f": files}).fetchall()[0][0]


def run_stages(files: list[str], out: Path) -> int:
    from tasks import warehouse
    from tasks.cleaning import sql_stages
    from tasks.config import CleanConfig

    config = CleanConfig(ship_types="all")
    con = warehouse.connect(out)
    warehouse.build(con, "stg_positions", {"archive_files": files})
    counts = sql_stages.build_clean(con, sql_stages.clean_params(config, {}))
    sql_stages.build_trips(con, config)
    return counts.rows_in


def run_duckdb_plain(files: list[str], out: Path) -> int:
    import duckdb

    con = duckdb.connect()
    con.execute(
        "copy (with d as (select * from read_parquet($f) where sog_kn >= $s"
        " qualify row_number() over (partition by mmsi, ts order by ts) = 1),"
        " g as (select *, epoch(ts - lag(ts) over (partition by mmsi order by ts)) as gap from d)"
        " select *, sum(case when gap is null or gap > $g then 1 else 0 end)"
        " over (partition by mmsi order by ts) as trip from g)"
        f" to '{out}' (format parquet)",
        {"f": files, "s": MIN_SOG, "g": GAP_S},
    )
    return duckdb.sql(f"select count(*) from read_parquet({files})").fetchall()[0][0]


def run_polars(files: list[str], out: Path) -> int:
    import polars as pl

    frame = pl.read_parquet(files, hive_partitioning=False)
    rows = frame.height
    result = (
        frame.filter(pl.col("sog_kn") >= MIN_SOG)
        .sort("mmsi", "ts")
        .unique(["mmsi", "ts"], keep="first", maintain_order=True)
        .with_columns(gap=pl.col("ts").diff().dt.total_seconds().over("mmsi"))
        .with_columns(
            trip=(pl.col("gap").is_null() | (pl.col("gap") > GAP_S)).cum_sum().over("mmsi")
        )
    )
    result.write_parquet(out)
    return rows


def run_pandas(files: list[str], out: Path) -> int:
    import pandas as pd

    frame = pd.concat([pd.read_parquet(f) for f in files], ignore_index=True)
    rows = len(frame)
    frame = frame[frame["sog_kn"] >= MIN_SOG].sort_values(["mmsi", "ts"], kind="stable")
    frame = frame.drop_duplicates(["mmsi", "ts"])
    gap = frame.groupby("mmsi")["ts"].diff().dt.total_seconds()
    frame["trip"] = (gap.isna() | (gap > GAP_S)).groupby(frame["mmsi"]).cumsum()
    frame.to_parquet(out)
    return rows


def run_movingpandas(files: list[str], out: Path, limit: int = 1_000_000) -> int:
    from datetime import timedelta

    import geopandas as gpd
    import movingpandas as mpd
    import pandas as pd

    frame = pd.read_parquet(files[0]).head(limit)
    frame = frame[frame["sog_kn"] >= MIN_SOG].drop_duplicates(["mmsi", "ts"])
    geo = gpd.GeoDataFrame(frame, geometry=gpd.points_from_xy(frame.lon, frame.lat), crs=4326)
    trajectories = mpd.TrajectoryCollection(geo, traj_id_col="mmsi", t="ts")
    split = mpd.ObservationGapSplitter(trajectories).split(gap=timedelta(seconds=GAP_S))
    split.to_point_gdf().drop(columns="geometry").to_parquet(out)
    return limit


def tile_csv(workdir: Path, rows: int) -> Path:
    """The raw MarineCadastre hour repeated to `rows` rows (one CSV, the same header)."""
    from tasks.samples import sample_dir

    lines = (sample_dir() / "NYHarbor_2020_06_30_first_hour.csv").read_text().splitlines(True)
    body = "".join(lines[1:])
    target = workdir / "AIS_tiled.csv"
    with target.open("w") as fh:
        fh.write(lines[0])
        for _ in range(-(-rows // (len(lines) - 1))):
            fh.write(body)
    return target


def run_csv_ingest(files: list[str], out: Path) -> int:
    from tasks.config import IngestConfig
    from tasks.ingest.files import ingest_file

    return ingest_file(Path(files[0]), out, IngestConfig(), {}).rows_written


VARIANTS = {
    "floor": run_floor,
    "stages": run_stages,
    "duckdb_plain": run_duckdb_plain,
    "polars": run_polars,
    "pandas": run_pandas,
    "movingpandas": run_movingpandas,
    "csv_ingest": run_csv_ingest,
}


def child(variant: str, files: list[str], out: Path) -> None:
    if variant in ("stages", "csv_ingest"):
        import tasks.cleaning.sql_stages  # noqa: F401
        import tasks.ingest.files  # noqa: F401  (Prefect's import, ~1.5 s, is not ingest work)
    started = time.perf_counter()
    rows = VARIANTS[variant](files, out)
    seconds = time.perf_counter() - started
    peak_gb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6
    print(json.dumps({"rows": rows, "seconds": seconds, "peak_gb": peak_gb}))


def measure(variant: str, files: list[str], workdir: Path) -> dict | None:
    out = workdir / f"out-{variant}"
    done = subprocess.run(
        [sys.executable, __file__, "--child", variant, "--out", str(out), *files],
        capture_output=True,
        text=True,
    )
    if done.returncode != 0:
        print(f"{variant}: failed\n{done.stderr[-2000:]}", file=sys.stderr)
        return None
    return json.loads(done.stdout.strip().splitlines()[-1])


def report(results: dict[str, dict | None]) -> None:
    print(f"{'variant':<14}{'rows':>14}{'seconds':>10}{'M rows/s':>10}{'peak GB':>9}")
    for name, r in results.items():
        if r is None:
            print(f"{name:<14}{'(failed or not installed)':>43}")
            continue
        rate = r["rows"] / r["seconds"] / 1e6
        print(f"{name:<14}{r['rows']:>14,}{r['seconds']:>10.2f}{rate:>10.2f}{r['peak_gb']:>9.2f}")
    floor, stages = results.get("floor"), results.get("stages")
    if not (floor and stages):
        return
    print(
        f"\nstages / floor                 "
        f"{stages['seconds'] / floor['seconds']:.2f}x  (target ≤ 2.5)"
    )
    for peer in ("duckdb_plain", "polars", "pandas"):
        if results.get(peer):
            print(f"{peer + ' / floor':<30} {results[peer]['seconds'] / floor['seconds']:.2f}x")
    if results.get("pandas"):
        speedup = results["pandas"]["seconds"] / stages["seconds"]
        print(f"pandas / stages (speed-up)     {speedup:.2f}x  (target ≥ 2.5)")
    mp = results.get("movingpandas")
    if mp:
        per_row_mp = mp["seconds"] / mp["rows"]
        per_row_ours = stages["seconds"] / stages["rows"]
        print(f"movingpandas / stages per row  {per_row_mp / per_row_ours:.1f}x  (target ≥ 50)")
    print(f"stages peak memory             {stages['peak_gb']:.2f} GB  (target ≤ 2.5)")
    if results.get("csv_ingest"):
        rate = results["csv_ingest"]["rows"] / results["csv_ingest"]["seconds"] / 1e6
        print(f"CSV ingest                     {rate:.2f} M rows/s  (target ≥ 1)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--rows", type=int, default=20_000_000)
    parser.add_argument("--csv-rows", type=int, default=5_000_000)
    parser.add_argument("--child")
    parser.add_argument("--out", type=Path)
    parser.add_argument("files", nargs="*")
    args = parser.parse_args()
    if args.child:
        child(args.child, args.files, args.out)
        return
    with tempfile.TemporaryDirectory(prefix="vessel-pinn-bench-") as tmp:
        workdir = Path(tmp)
        files = tile_archive(workdir, args.rows)
        results = {name: measure(name, files, workdir) for name in VARIANTS if name != "csv_ingest"}
        results["csv_ingest"] = measure(
            "csv_ingest", [str(tile_csv(workdir, args.csv_rows))], workdir
        )
    report(results)


if __name__ == "__main__":
    main()
