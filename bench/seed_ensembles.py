"""What averaging a selected model's seeds would give, measured on a trained data dir.

    python bench/seed_ensembles.py DATA_DIR

For every selected model (the λ chosen on validation, as the report's tables) with two or more
seeds, the ensemble forecast is the mean of its seeds' predicted positions at each step; it is
scored on the same Case 1 test windows, ADE over every window and step (haversine, as
`int_prediction_errors`). Printed against the mean single seed (seed k against the ensemble,
paired) and against the best baseline (chosen on validation) and constant velocity, each with a
95 % bootstrap interval over test vessels (`tasks.evaluate.comparisons`). The product does not
offer ensembles: this says what one would be worth.
"""

import argparse
import sys
from pathlib import Path

import numpy as np
import polars as pl

REPO = Path(__file__).resolve().parents[1]
SELECTED_SQL = """
select r.run_id, r.kind, r.architecture, r.size, r.target, r.context, r.physics_order, r.lam,
    r.seed
from runs as r
join fct_selected_runs
    using (kind, architecture, size, target, context, physics_order, horizon, lam)
semi join evaluated_runs using (run_id)
"""
ERRORS_SQL = """
select p.window_id, s.mmsi, p.step, p.lat, p.lon, p.lat_true, p.lon_true
from stg_predictions as p
join fct_windows as w using (window_id)
join fct_segments as s using (segment_id)
where p.run_id = $run_id
order by p.window_id, p.step
"""


def window_errors(frame: pl.DataFrame, lat: np.ndarray, lon: np.ndarray, seed: int) -> pl.DataFrame:
    """`seed, mmsi, window_id, error_m` (the window's mean error over its steps)."""
    from models.geodesy import haversine_m

    error = haversine_m(lat, lon, frame["lat_true"].to_numpy(), frame["lon_true"].to_numpy())
    per_step = frame.select("window_id", "mmsi").with_columns(error_m=error)
    per_window = per_step.group_by("window_id", "mmsi", maintain_order=True).agg(
        pl.col("error_m").mean()
    )
    return per_window.with_columns(seed=pl.lit(seed, pl.Int64))


def comparison_line(name: str, treatment: pl.DataFrame, control: pl.DataFrame) -> str:
    """Treatment − control, paired over windows (and seeds), interval over vessels."""
    from tasks.evaluate.comparisons import compare, pair_runs

    c = compare(pair_runs(treatment, control))
    return (
        f"    {name:<28} {c.mean_diff_m:+7.1f} m [{c.ci_low_m:+.1f}, {c.ci_high_m:+.1f}], "
        f"{c.vessels_improved_pct:.0f} % of {c.vessels} vessels improved, p {c.p_value:.2g}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("data_dir", type=Path)
    args = parser.parse_args()
    from tasks import warehouse

    con = warehouse.connect(args.data_dir, read_only=True)
    try:
        selected = pl.from_arrow(con.sql(SELECTED_SQL).to_arrow_table())
        frames = {
            row["run_id"]: pl.from_arrow(
                con.sql(ERRORS_SQL, params={"run_id": row["run_id"]}).to_arrow_table()
            )
            for row in selected.iter_rows(named=True)
        }
        best = con.sql("select baseline from fct_best_baselines").fetchall()[0][0]
    finally:
        con.close()
    baselines = selected.filter(pl.col("kind") == "baseline")
    baseline = {
        r["architecture"]: window_errors(
            f := frames[r["run_id"]], f["lat"].to_numpy(), f["lon"].to_numpy(), 0
        )
        for r in baselines.iter_rows(named=True)
    }
    models = selected.filter(pl.col("kind") == "model")
    keys = ["architecture", "size", "target", "context", "physics_order", "lam"]
    for key, group in models.group_by(keys, maintain_order=True):
        if group.height < 2:
            continue
        _report(dict(zip(keys, key, strict=True)), group, frames, baseline, best)


def _ade(errors: pl.DataFrame) -> float:
    return float(errors["error_m"].mean())


def _report(key: dict, group: pl.DataFrame, frames: dict, baseline: dict, best: str) -> None:
    runs = group.sort("seed")
    seeds = [int(s) for s in runs["seed"]]
    parts = [frames[r] for r in runs["run_id"]]
    lat = np.mean([p["lat"].to_numpy() for p in parts], axis=0)  # [W × H]
    lon = np.mean([p["lon"].to_numpy() for p in parts], axis=0)
    singles = [
        window_errors(p, p["lat"].to_numpy(), p["lon"].to_numpy(), s)
        for p, s in zip(parts, seeds, strict=True)
    ]
    ensemble = window_errors(parts[0], lat, lon, 0)
    cv, single = _ade(baseline["cv"]), float(np.mean([_ade(s) for s in singles]))
    name = " ".join(str(key[k]) for k in ("architecture", "size", "target"))
    print(f"{name}, context {key['context']}, order {key['physics_order']} λ {key['lam']}:")
    print(
        f"    single seeds ADE {', '.join(f'{_ade(s):.1f}' for s in singles)} m "
        f"(mean {single:.1f} m, {single / cv:.4f}× CV)"
    )
    print(
        f"    ensemble of {len(seeds)} ADE {_ade(ensemble):.1f} m = {_ade(ensemble) / cv:.4f}× CV; "
        f"best baseline {best} {_ade(baseline[best]):.1f} m, cv {cv:.1f} m"
    )
    each_seed = pl.concat([ensemble.with_columns(seed=pl.lit(s, pl.Int64)) for s in seeds])
    print(comparison_line("ensemble − single seed", each_seed, pl.concat(singles)))
    print(comparison_line(f"ensemble − {best}", ensemble, baseline[best]))
    print(comparison_line("ensemble − cv", ensemble, baseline["cv"]))


if __name__ == "__main__":
    sys.path.insert(0, str(REPO))
    main()
