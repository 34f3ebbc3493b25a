"""Results on real data: a grid on one region, against the four baselines, to a results file.

    python bench/accuracy.py gulf       # MarineCadastre 2020-01-01, Gulf of Mexico (SOG/COG)
    python bench/accuracy.py salish     # the same day, Salish Sea
    python bench/accuracy.py nyharbor   # the bundled NY Harbor week (positions only)

Each region's config (flows/configs/<region>.toml) in three parts, on one data dir, each
× no physics / first / second order (λ 0.01 or 0.1, chosen on validation) × 3 seeds:
* `grid`: LSTM and TCN (basic) × absolute / offset / residual targets, on a budget (at most
  50,000 training windows, 20 epochs);
* `transformer`: the Transformer (basic) × offset / residual targets on a smaller budget (at
  most 10,000 training windows, 12 epochs): it trains ~10× slower per window than the LSTM;
* `full`: the product's defaults (LSTM, residual targets) on every training window for up
  to 40 epochs;
* `lanes`: the same LSTM with `[grid] contexts = ["none", "lanes"]` (the traffic prior and the
  ship-type group as inputs, or not) × no physics / first order (λ 0.01), every training window.
Writes the HTML report of each part and `reports/results/<region>-<date>.md`: Case 1 and
Case 2 ADE/FDE (mean over seeds, and the range of the per-seed means), skill against the best
baseline (chosen on validation), the three baselines, vessels per split, wall time, config and
commit. Text from a "## What it shows" heading on is kept from the existing file: the reading
is written by hand.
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
from results_markdown import markdown  # noqa: E402

SHARED = REPO.parent / "shared" / "data"

REGIONS = {
    "gulf": ("gulf-2020-01-01", [SHARED / "marinecadastre" / "AIS_2020_01_01_gulf.zip"]),
    "salish": ("salish-2020-01-01", [SHARED / "marinecadastre" / "AIS_2020_01_01_salish_sea.zip"]),
    "nyharbor": ("nyharbor-2020-12", []),  # the bundled sample
}
FAST = {"batch_size": 256, "learning_rate": 0.003, "max_validation_windows": 10000}
TARGETS = ["absolute", "offset", "residual"]
PARTS = {
    "grid": (
        {"architectures": ["lstm", "tcn"], "targets": TARGETS},
        FAST | {"epochs": 20, "patience": 4, "max_train_windows": 50000},
    ),
    "transformer": (
        {"architectures": ["transformer"], "targets": ["offset", "residual"]},
        FAST | {"epochs": 12, "patience": 4, "max_train_windows": 10000},
    ),
    "full": (
        {"architectures": ["lstm"], "targets": ["residual"]},
        FAST | {"epochs": 40, "patience": 6},
    ),
    "lanes": (
        {
            "architectures": ["lstm"],
            "targets": ["residual"],
            "contexts": ["none", "lanes"],
            "orders": [0, 1],
            "lambdas": [0.01],
        },
        FAST | {"epochs": 40, "patience": 6},
    ),
}
TITLES = {
    "grid": "LSTM and TCN, every target, on a budget (≤ 50,000 training windows, 20 epochs)",
    "transformer": "the Transformer, relative targets, on ≤ 10,000 training windows, 12 epochs",
    "full": "the product's defaults (LSTM, residual targets) on every training window",
    "lanes": "LSTM residual with and without the lanes context, on every training window",
}
GRID = {
    "sizes": ["basic"],
    "orders": [0, 1, 2],
    "lambdas": [0.01, 0.1],
    "horizons": [15],
    "seeds": [0, 1, 2],
}
MARKER = "## What it shows"

RESULTS_SQL = """
with
seeds as (
    select r.kind, r.architecture, r.target, r.context, r.physics_order, r.lam, m."case", r.seed,
        m.ade_m
    from runs as r
    join fct_selected_runs as s
        using (kind, architecture, size, target, context, physics_order, horizon, lam)
    join fct_metrics as m using (run_id)
    semi join evaluated_runs using (run_id)
),
spread as (
    select kind, architecture, target, context, physics_order, lam, "case",
        min(ade_m) as ade_lo, max(ade_m) as ade_hi,
    from seeds group by all
)
select f.kind, f.architecture, f.target, f.context, f.physics_order, f.lam, f."case", f.windows,
    f.seeds, f.ade_m, f.fde_m, f.skill_pct, f.best_baseline, spread.ade_lo, spread.ade_hi,
from fct_results as f
join spread using (kind, architecture, target, context, physics_order, lam, "case")
order by f."case", f.kind desc, f.ade_m
"""
STRATA_COMPARISONS_SQL = """
select * from fct_strata_comparisons order by dimension, stratum, context, physics_order
"""
SPLITS_SQL = "select split, vessels, segments, windows from fct_split_summary"
TRAINED_SQL = "select coalesce(sum(seconds), 0) from runs semi join evaluated_runs using (run_id)"
COMPARISONS_SQL = """
select * from fct_comparisons where metric = 'ade'
order by "case", comparison desc, architecture, target, context, control desc, treatment
"""
STRATA_SQL = """
with
chosen as (
    select r.run_id from runs as r
    join fct_selected_runs
        using (kind, architecture, size, target, context, physics_order, horizon, lam)
    where r.kind in ('model', 'ensemble') and r.run_id in (select run_id from evaluated_runs)
),
labelled as (
    select r.architecture, r.context, r.physics_order, s.*
    from fct_strata as s left join runs as r using (run_id)
    where s.kind not in ('model', 'ensemble') or s.run_id in (select run_id from chosen)
)
select dimension, stratum, kind, architecture, context, physics_order,
    any_value(run_id) as run_id, avg(ade_m) as ade_m, avg(fde_m) as fde_m,
    any_value(windows) as windows, any_value(vessels) as vessels, count(*) as seeds
from labelled
group by dimension, stratum, kind, architecture, context, physics_order
order by dimension, stratum, ade_m
"""


def to_toml(tree: dict, prefix: str = "") -> str:
    """A config tree of tables, scalars and lists as TOML text."""
    scalars = {k: v for k, v in tree.items() if not isinstance(v, dict)}
    lines = [f"[{prefix}]"] if prefix and scalars else []
    for key, value in scalars.items():
        lines.append(f"{key} = {_value(value)}")
    for key, value in tree.items():
        if isinstance(value, dict):
            lines.append(to_toml(value, f"{prefix}.{key}" if prefix else key))
    return "\n".join(lines) + "\n"


def _value(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, list):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    return repr(value)


def bench_config(region: str, part: str, smaller: bool) -> str:
    """The region's shipped config with one part's grid and training budget."""
    name = "demo" if region == "nyharbor" else region
    tree = tomllib.loads((REPO / "flows" / "configs" / f"{name}.toml").read_text())
    tree["windows"] = tree.get("windows", {}) | {"horizons": [15]}
    grid, train = PARTS[part]
    tree["grid"] = GRID | grid | ({"seeds": [0, 1]} if smaller else {})
    tree["train"] = train
    tree.pop("encoding", None)  # the product's defaults
    return to_toml(tree)


def run_part(region: str, part: str, args: argparse.Namespace, data: Path, tmp: Path) -> dict:
    """One part's pipeline run on the shared data dir, and what the results file needs of it."""
    from flows.pipeline import pipeline_flow
    from tasks import warehouse
    from tasks.config import load_config

    config = tmp / f"{region}-{part}.toml"
    config.write_text(bench_config(region, part, args.smaller))
    started = time.perf_counter()
    files = [str(p) for p in REGIONS[region][1]]
    outcome = pipeline_flow(files, load_config(config), data, REPO / "reports" / "build")
    wall = time.perf_counter() - started
    con = warehouse.connect(data, read_only=True)
    try:
        rows = con.sql(RESULTS_SQL).to_arrow_table().to_pylist()
        comparisons = con.sql(COMPARISONS_SQL).to_arrow_table().to_pylist()
        strata = con.sql(STRATA_SQL).to_arrow_table().to_pylist()
        strata_comparisons = con.sql(STRATA_COMPARISONS_SQL).to_arrow_table().to_pylist()
        trained_s = con.execute(TRAINED_SQL).fetchall()[0][0]
        splits = con.sql(SPLITS_SQL).to_arrow_table().to_pylist()
    finally:
        con.close()
    return {
        "rows": rows,
        "comparisons": comparisons,
        "strata": strata,
        "strata_comparisons": strata_comparisons,
        "splits": splits,
        "wall_s": wall,
        "trained_s": trained_s,
        "runs": outcome["runs"],
        "report": outcome["report"],
        "config": config.read_text(),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("region", choices=sorted(REGIONS))
    parser.add_argument("--parts", nargs="+", choices=sorted(PARTS), default=list(PARTS))
    parser.add_argument("--smaller", action="store_true", help="two seeds instead of three")
    parser.add_argument("--data-dir", type=Path, help="keep the data here (default: a temp dir)")
    args = parser.parse_args()
    from flows.api import shared_api

    stem = REGIONS[args.region][0]
    with tempfile.TemporaryDirectory(prefix="vessel-pinn-accuracy-") as tmp:
        data = args.data_dir or Path(tmp) / "data"
        with shared_api():
            outcomes = {p: run_part(args.region, p, args, data, Path(tmp)) for p in args.parts}
    commit = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], cwd=REPO, capture_output=True, text=True
    ).stdout.strip()
    name = stem if args.parts == list(PARTS) else "-".join([stem, *args.parts])
    target = REPO / "reports" / "results" / f"{name}.md"  # one part: its own file
    kept = target.read_text().split(MARKER, 1) if target.exists() else []
    reading = MARKER + kept[1] if len(kept) == 2 else ""
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(markdown(stem, outcomes, commit, TITLES) + reading)
    print(target.read_text())


if __name__ == "__main__":
    main()
