"""Benchmark one model per longest horizon against one model per horizon, on a real day.

    python bench/shared_horizons.py [gulf|salish]   # the MarineCadastre day's cut (SOG/COG)

Prepares the region's day with its config (flows/configs/<region>.toml) and windows for
horizons 5, 10 and 15, then trains LSTM basic residual models (no physics; a budget of
`--windows` training windows and `--epochs` epochs; `--seeds` paired seeds) twice on the same
data dir: with `[grid] shared_horizons = true` (one model at 15 steps, scored at 5, 10 and 15)
and with one model per horizon (the shared model's loss is the mean of each horizon's, so
its 15-step runs are other runs than the per-horizon ones). Prints the
training seconds of each grid, and per horizon both ADEs and the paired difference shared −
per-horizon over test vessels (window-weighted mean, 95 % bootstrap interval over vessels,
signed-rank p).
"""

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
DAYS = REPO.parent / "shared" / "data" / "marinecadastre"
REGIONS = {"gulf": "AIS_2020_01_01_gulf.zip", "salish": "AIS_2020_01_01_salish_sea.zip"}


def cli(*args: str) -> float:
    """Seconds of one `vessel-pinn` command (it must succeed)."""
    started = time.perf_counter()
    subprocess.run([sys.executable, "-m", "flows.cli", *args], cwd=REPO, check=True)
    return time.perf_counter() - started


def selected_errors(data: Path) -> object:
    """Per test window ADE of the grid's selected model runs, keyed for pairing."""
    import polars as pl

    from tasks import warehouse

    with warehouse.connect(data, read_only=True) as con:
        frame = pl.from_arrow(warehouse.run_query(con, "int_comparison_errors", {}))
    return frame.filter(pl.col("kind") == "model").rename({"ade_m": "error_m"})


def configs(folder: Path, args: argparse.Namespace) -> dict[str, Path]:
    """The shared and the per-horizon configs, as TOML files in `folder`."""
    from tests.configs import edited_config

    grid = {"architectures": ["lstm"], "sizes": ["basic"], "targets": ["residual"]}
    grid |= {"orders": [0], "horizons": [5, 10, 15], "seeds": list(range(args.seeds))}
    train = {"epochs": args.epochs, "patience": 4, "max_train_windows": args.windows}
    base = {"windows": {"horizons": [5, 10, 15]}, "train": train}
    region, files = REPO / "flows" / "configs" / f"{args.region}.toml", {}
    for name, shared in (("shared", True), ("per-horizon", False)):
        files[name] = folder / f"{name}.toml"
        edited_config(region, files[name], base | {"grid": grid | {"shared_horizons": shared}})
    return files


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("region", nargs="?", default="gulf", choices=sorted(REGIONS))
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--epochs", type=int, default=15)
    parser.add_argument("--windows", type=int, default=30000)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="vessel-pinn-bench-") as tmp:
        data, files = Path(tmp) / "data", configs(Path(tmp), args)
        cli(
            "ingest",
            str(DAYS / REGIONS[args.region]),
            "--data-dir",
            str(data),
            "--config",
            str(files["shared"]),
        )
        cli("prepare", "--data-dir", str(data), "--config", str(files["shared"]))
        seconds, errors = {}, {}
        for name, path in files.items():
            seconds[name] = cli("train", "--data-dir", str(data), "--config", str(path))
            errors[name] = selected_errors(data)
    _print(args, seconds, errors)


def _print(args: argparse.Namespace, seconds: dict, errors: dict) -> None:
    import polars as pl

    from tasks.evaluate.comparisons import compare, pair_runs

    shared_s, alone_s = seconds["shared"], seconds["per-horizon"]
    print(
        f"{args.region}: LSTM basic residual, no physics, {args.seeds} seeds, "
        f"≤ {args.windows:,} windows,"
    )
    print(
        f"≤ {args.epochs} epochs; train wall: shared {shared_s:.0f} s, per-horizon {alone_s:.0f} s"
    )
    print(f"  {'h':>3} {'shared ADE':>10} {'per-h ADE':>10} {'shared − per-h [95 % CI]':>28} p")
    for h in (5, 10, 15):
        shared, alone = (errors[n].filter(pl.col("horizon") == h) for n in errors)
        c = compare(pair_runs(shared, alone))
        print(
            f"  {h:>3} {shared['error_m'].mean():10,.0f} {alone['error_m'].mean():10,.0f} "
            f"{c.mean_diff_m:+9,.1f} m [{c.ci_low_m:+,.1f}, {c.ci_high_m:+,.1f}] "
            f"{c.p_value:.3f}  ({c.vessels} vessels)"
        )


if __name__ == "__main__":
    main()
