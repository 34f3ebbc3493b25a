"""Prediction regions on real data: a Gaussian model against the point model and the baselines.

    python bench/uncertainty.py gulf      # MarineCadastre 2020-01-01, Gulf of Mexico (SOG/COG)
    python bench/uncertainty.py salish    # the same day, Salish Sea

The region's config with the product's best-known model (LSTM, residual targets, the lanes
context, no physics, 30 minutes, 3 seeds, every training window, up to 40 epochs), trained
three times on one data dir: `[train] output = "point"` (regions from its validation errors),
`"gaussian"` (its own covariance; the mean learns by the distance loss, the covariance by the
likelihood: the product's) and `gaussian-likelihood` (`gaussian_mean = "likelihood"`: mean and
covariance by the likelihood alone). Prints, and writes to `reports/results/<stem>-regions.md`
(text from a "## What it shows" heading on is kept: the reading is written by hand):
coverage of the calibrated 50 % and 90 % regions per step on the test split against the targets
(88–92 %, 45–55 %), their areas, and vessel-paired comparisons (paired seeds; a baseline's one
run stands against every seed): Gaussian − point ADE, Gaussian − best baseline 90 % area.
"""

import argparse
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "bench"))
from accuracy import MARKER, REGIONS, to_toml  # noqa: E402

GRID = {
    "architectures": ["lstm"],
    "sizes": ["basic"],
    "targets": ["residual"],
    "contexts": ["lanes"],
    "orders": [0],
    "lambdas": [0.01],
    "horizons": [15],
    "seeds": [0, 1, 2],
}
TRAIN = {"batch_size": 256, "learning_rate": 0.003, "max_validation_windows": 10000}
TRAIN |= {"epochs": 40, "patience": 6}
WINDOW_SQL = """
with scores as ({scores})
select s.run_id, r.kind, r.architecture, r.seed, s.window_id,
    avg(s.area_90_km2) as area_90_km2, avg(s.nll) as nll
from scores as s
join runs as r using (run_id)
where s.run_id in (select run_id from evaluated_runs)
group by all
"""
CALIBRATION_SQL = """
select r.kind, r.architecture, r.seed, c.*
from fct_calibration as c join runs as r using (run_id)
"""


QUICK = {"epochs": 1, "max_train_windows": 2000, "max_validation_windows": 1000}
VARIANTS = {
    "point": {"output": "point"},
    "gaussian": {"output": "gaussian", "gaussian_mean": "data_loss"},
    "gaussian-likelihood": {"output": "gaussian", "gaussian_mean": "likelihood"},
}
GAUSSIANS = ("gaussian", "gaussian-likelihood")


def bench_config(region: str, variant: str, quick: bool = False) -> str:
    """The region's shipped config with this bench's grid and training (`quick`: a check of
    the bench itself, one epoch on a few windows)."""
    tree = tomllib.loads((REPO / "flows" / "configs" / f"{region}.toml").read_text())
    tree["windows"] = tree.get("windows", {}) | {"horizons": [15]}
    tree["grid"], tree["train"] = GRID, TRAIN | VARIANTS[variant] | (QUICK if quick else {})
    tree.pop("encoding", None)
    return to_toml(tree)


def run_output(region: str, variant: str, data: Path, tmp: Path, quick: bool = False) -> dict:
    """One training of the grid with this output, and what the bench reads of its warehouse."""
    import polars as pl

    from flows.pipeline import pipeline_flow
    from tasks import warehouse
    from tasks.config import load_config

    config = tmp / f"{region}-{variant}.toml"
    config.write_text(bench_config(region, variant, quick))
    started = time.perf_counter()
    files = [str(p) for p in REGIONS[region][1]]
    pipeline_flow(files, load_config(config), data, REPO / "reports" / "build")
    wall = time.perf_counter() - started
    with warehouse.connect(data, read_only=True) as con:
        scores = warehouse.compiled_sql("int_region_scores")
        windows = pl.from_arrow(con.sql(WINDOW_SQL.format(scores=scores)).to_arrow_table())
        errors = pl.from_arrow(warehouse.run_query(con, "int_comparison_errors", {}))
        calibration = pl.from_arrow(con.sql(CALIBRATION_SQL).to_arrow_table())
        best = con.sql("select baseline from fct_best_baselines").fetchall()[0][0]
    ade = errors.select(
        "kind", "architecture", "seed", "mmsi", "window_id", pl.col("ade_m").alias("error_m")
    )
    vessels = errors.select("window_id", "mmsi").unique()
    windows = windows.join(vessels, on="window_id")
    return {"windows": windows, "ade": ade, "calibration": calibration, "best": best, "wall": wall}


def _compare(treatment, control) -> str:  # noqa: ANN001
    from tasks.evaluate.comparisons import compare, pair_runs

    c = compare(pair_runs(treatment, control))
    interval = f"[{c.ci_low_m:+,.3f}, {c.ci_high_m:+,.3f}]"
    return f"{c.mean_diff_m:+,.3f} {interval} ({c.vessels} vessels, {c.seeds} seeds)"


def _every_seed(baseline, seeds) -> object:  # noqa: ANN001
    """A baseline's one run, repeated as each model seed's control."""
    import polars as pl

    return pl.concat([baseline.with_columns(pl.lit(s).alias("seed")) for s in seeds])


def coverage_lines(outcomes: dict) -> list[str]:
    """Per step: observed coverage of the Gaussian model, the point model and the best baseline."""
    import polars as pl

    best = outcomes["gaussian"]["best"]
    series = {
        name: outcomes[name]["calibration"].filter(pl.col("kind") == "model") for name in VARIANTS
    }
    series[f"baseline {best}"] = outcomes["gaussian"]["calibration"].filter(
        pl.col("architecture") == best
    )
    lines = [
        "| step | min | "
        + " | ".join(f"{n} 90 % | {n} 50 % | {n} km² (90 %)" for n in series)
        + " |",
        "|---:|---:|" + "---:|---:|---:|" * len(series),
    ]
    steps = sorted(series["gaussian"]["step"].unique())
    for step in steps:
        cells = []
        for frame in series.values():
            rows = frame.filter(pl.col("step") == step)
            c90, c50 = rows["coverage_90"], rows["coverage_50"]
            cells += [
                f"{100 * c90.mean():.1f} ({100 * c90.min():.1f}–{100 * c90.max():.1f})",
                f"{100 * c50.mean():.1f}",
                f"{rows['area_90_km2'].mean():.3f}",
            ]
        lines.append(f"| {step} | {2 * step} | " + " | ".join(cells) + " |")
    return lines


def target_lines(outcomes: dict, name: str) -> list[str]:
    """The issue's coverage targets for one Gaussian variant, each met or missed."""
    import polars as pl

    gaussian = outcomes[name]["calibration"].filter(pl.col("kind") == "model")
    per_step = gaussian.group_by("step").agg(pl.col("coverage_90", "coverage_50").mean())
    low90, high90 = per_step["coverage_90"].min(), per_step["coverage_90"].max()
    low50, high50 = per_step["coverage_50"].min(), per_step["coverage_50"].max()
    ok90 = low90 >= 0.88 and high90 <= 0.92
    ok50 = low50 >= 0.45 and high50 <= 0.55
    return [
        f"* {name}, 90 % regions, every step within 88–92 % (mean over seeds): "
        f"{100 * low90:.1f}–{100 * high90:.1f} % — {'met' if ok90 else 'missed'}",
        f"* {name}, 50 % regions, every step within 45–55 %: "
        f"{100 * low50:.1f}–{100 * high50:.1f} % — {'met' if ok50 else 'missed'}",
    ]


def comparison_lines(outcomes: dict, name: str) -> list[str]:
    """Vessel-paired: Gaussian − point ADE; Gaussian − best baseline and point 90 % areas, NLL."""
    import polars as pl

    g, p = outcomes[name], outcomes["point"]
    model = pl.col("kind") == "model"
    seeds = sorted(g["ade"].filter(model)["seed"].unique())
    area = {
        name: frame.select("seed", "mmsi", "window_id", pl.col(col).alias("error_m"))
        for name, frame, col in (
            ("gaussian", g["windows"].filter(model), "area_90_km2"),
            ("point", p["windows"].filter(model), "area_90_km2"),
            ("baseline", g["windows"].filter(pl.col("architecture") == g["best"]), "area_90_km2"),
            ("gaussian nll", g["windows"].filter(model), "nll"),
            ("point nll", p["windows"].filter(model), "nll"),
        )
    }
    ade_g, ade_p = g["ade"].filter(model), p["ade"].filter(model)
    ranges = {
        name: frame.group_by("seed").agg(pl.col("error_m").mean())["error_m"]
        for name, frame in (("gaussian", ade_g), ("point", ade_p))
    }
    return [
        f"* {name}: ADE (m), Gaussian − point: {_compare(ade_g, ade_p)}; per-seed means: Gaussian "
        f"{ranges['gaussian'].min():,.0f}–{ranges['gaussian'].max():,.0f}, point "
        f"{ranges['point'].min():,.0f}–{ranges['point'].max():,.0f}",
        f"* {name}: 90 % area (km²), Gaussian − best baseline ({g['best']}): "
        f"{_compare(area['gaussian'], _every_seed(area['baseline'], seeds))}",
        f"* {name}: 90 % area (km²), Gaussian − point model: "
        f"{_compare(area['gaussian'], area['point'])}",
        f"* {name}: NLL (nats), Gaussian − point model's error-shaped Gaussian: "
        f"{_compare(area['gaussian nll'], area['point nll'])}",
    ]


def results_text(stem: str, region: str, outcomes: dict) -> str:
    """The results file's measured part, in markdown."""
    commit = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], cwd=REPO, capture_output=True, text=True
    ).stdout.strip()
    text = "\n".join(
        [
            f"# {stem}: prediction regions (commit {commit})",
            "",
            "Wall (each with its evaluation and report): "
            + ", ".join(f"{v} {outcomes[v]['wall']:,.0f} s" for v in VARIANTS)
            + ".",
            "",
            "## Targets",
            *(line for name in GAUSSIANS for line in target_lines(outcomes, name)),
            "",
            "## Coverage per step (test split; mean over seeds, range in brackets)",
            *coverage_lines(outcomes),
            "",
            "## Paired comparisons (vessels; 95 % bootstrap interval)",
            *(line for name in GAUSSIANS for line in comparison_lines(outcomes, name)),
            "",
            "## Config (Gaussian)",
            "```toml",
            bench_config(region, "gaussian"),
            "```",
        ]
    )
    return text


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("region", choices=["gulf", "salish"])
    parser.add_argument("--data-dir", type=Path, help="keep the data here (default: a temp dir)")
    parser.add_argument("--quick", action="store_true", help="one epoch: check the bench runs")
    args = parser.parse_args()
    from flows.api import shared_api

    with tempfile.TemporaryDirectory(prefix="vessel-pinn-regions-") as tmp:
        data = args.data_dir or Path(tmp) / "data"
        with shared_api():
            outcomes = {
                v: run_output(args.region, v, data, Path(tmp), args.quick) for v in VARIANTS
            }
    stem = REGIONS[args.region][0]
    text = results_text(stem, args.region, outcomes)
    target = REPO / "reports" / "results" / f"{stem}-regions.md"
    kept = target.read_text().split(MARKER, 1) if target.exists() else []
    reading = MARKER + kept[1] if len(kept) == 2 else ""  # the hand-written reading stays
    if not args.quick:
        target.write_text(text + "\n" + reading)
    print(text)


if __name__ == "__main__":
    main()
