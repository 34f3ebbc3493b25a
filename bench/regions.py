"""The region protocol: one config on every MarineCadastre region, per region and pooled.

Each regional cut of the real day in `../shared/data/marinecadastre/` runs through `vessel-pinn
run` in its own data dir (one Prefect server for all), as a new user would. Per region it
prints the test vessels, validation's choice and its test ADE, the best baseline, constant
velocity, the skill (vessel-weighted, as pooled: each test vessel's mean window ADE counts once)
with its 95 % interval over test vessels, how far validation's choice is from the best model on
test and how far the point rule's (the lowest validation ADE) would be, and the calibrated 90 %
regions' coverage (at the horizon, and the
lowest and highest over steps). Pooled over regions: the vessel-weighted skill (each test
vessel's mean window ADE counts once) with an interval that resamples regions, then vessels
within them; the regions where validation chose within 2 % of test's best; the coverage.

    python bench/regions.py [--config flows/configs/default.toml] [--only gulf salish_sea]
                            [--out bench/out/regions] [--results NAME] [--no-run]

With `--results NAME` the table goes to `reports/results/NAME.md` too.
"""

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "bench"))
from cut_sweep import outcome_of  # noqa: E402

CLI = Path(sys.executable).with_name("vessel-pinn")
DAY = REPO.parent / "shared" / "data" / "marinecadastre"
RESAMPLES = 2000
HEADER = (
    f"{'region':<12} {'test':>4}  {'validation chose':<52} {'test ADE':>8} {'best base':>14} "
    f"{'CV':>6} {'skill [95 % vessels]':>22} {'vs test best':>13} {'point rule':>11} "
    f"{'cov90 (steps)':>18}"
)


def regions(only: list[str] | None) -> dict[str, Path]:
    """Each region's zip by name (`AIS_2020_01_01_<name>.zip`)."""
    found = {p.stem.removeprefix("AIS_2020_01_01_"): p for p in sorted(DAY.glob("AIS_*.zip"))}
    return {name: path for name, path in found.items() if not only or name in only}


def _chosen_params(row: dict) -> dict:
    """The bound parameters that pick the verdict's runs and the best baseline's."""
    return {
        "a": row["architecture"],
        "s": row["size"],
        "t": row["target"],
        "c": row.get("context") or "none",
        "h": row["horizon"],
        "o": row["physics_order"],
        "k": row["kind"],
        "b": row["best_baseline"],
    }


def vessel_errors(con, row: dict) -> tuple[np.ndarray, np.ndarray]:
    """Each test vessel's mean window ADE (Case 1): the verdict model (seeds averaged) and the
    best baseline, on the vessels both have."""
    import polars as pl

    from tasks import warehouse

    errors = pl.from_arrow(warehouse.run_query(con, "int_comparison_errors", {}))
    p = _chosen_params(row)
    same = (pl.col("horizon") == p["h"]) & (pl.col("lam") == row["lam"])
    model = errors.filter(
        same
        & (pl.col("kind") == p["k"])
        & (pl.col("architecture") == p["a"])
        & (pl.col("size") == p["s"])
        & (pl.col("target") == p["t"])
        & (pl.col("context") == p["c"])
        & (pl.col("physics_order") == p["o"])
    )
    base = errors.filter((pl.col("horizon") == p["h"]) & (pl.col("architecture") == p["b"]))
    base = base.filter(pl.col("kind") == "baseline")
    model = base if row["kind"] == "baseline" else model  # the verdict is the baseline itself
    per = [f.group_by("mmsi").agg(pl.col("ade_m").mean()) for f in (model, base)]
    joined = per[0].join(per[1], on="mmsi", suffix="_base").sort("mmsi")
    return joined["ade_m"].to_numpy(), joined["ade_m_base"].to_numpy()


def region_figures(data_dir: Path) -> dict:
    """The verdict, test's best model, CV, coverage and the per-vessel errors of one region."""
    from tasks import warehouse
    from tasks.dataset.facts import current_facts, step_of
    from tasks.dataset.version import current_version
    from tasks.report.headline import headline_card

    with warehouse.connect(data_dir, read_only=True) as con:
        card = headline_card(con, step_of(current_facts(data_dir, current_version(con))))
        if card is None:
            return {}
        row = card["row"]
        results = warehouse.run_query(con, "report_results_at_horizon", {"h": row["horizon"]})
        results = results.to_pylist()
        models = [r["ade_m"] for r in results if r["kind"] != "baseline"]
        point = min((r for r in results if r["kind"] != "baseline"), key=lambda r: r["val_ade_m"])
        cv = [r["ade_m"] for r in results if r["kind"] == "baseline" and r["architecture"] == "cv"]
        cover = warehouse.run_query(con, "report_verdict_regions", _chosen_params(row))
        cover = {r["kind"]: r for r in cover.to_pylist()}.get(row["kind"], {})
        model, base = vessel_errors(con, row)
    return {"card": card, "test_best": min(models), "cv": cv[0] if cv else None} | {
        "contexts": context_runs(data_dir, row["horizon"]),
        "point_ade": point["ade_m"],
        "coverage": cover,
        "model_v": model,
        "base_v": base,
    }


def context_runs(data_dir: Path, horizon: int) -> dict[str, tuple[list[int], list[float]]]:
    """Per context, the trained runs' best epochs and test ADEs (Case 1) at `horizon`, by seed."""
    import polars as pl

    from tasks import warehouse

    with warehouse.connect(data_dir, read_only=True) as con:
        runs = pl.from_arrow(warehouse.run_query(con, "int_evaluated_runs", {}))
        metrics = pl.from_arrow(con.table("fct_metrics").to_arrow_table())
    trained = runs.filter(
        (pl.col("kind") == "model") & (pl.col("horizon") == horizon)
        & pl.col("trained_horizon").is_null()
    )  # fmt: skip
    scored = trained.join(metrics.filter(pl.col("case") == "case1"), on="run_id").sort("seed")
    return {
        context: (part["best_epoch"].to_list(), part["ade_m"].to_list())
        for (context,), part in scored.group_by("context", maintain_order=True)
    }


def context_text(rows: list[dict]) -> list[str]:
    """Per region and context: the seeds' best epochs and the spread of their test ADEs."""
    lines = [
        "trained models at the horizon, by context: best epoch of each seed; test ADE range (m)"
    ]
    for row in (r for r in rows if "contexts" in r):
        parts = [
            f"{context}: epochs {','.join(map(str, epochs))}; {min(ade):,.0f}–{max(ade):,.0f}"
            for context, (epochs, ade) in sorted(row["contexts"].items())
        ]
        lines.append(f"{row['region']:<12} " + "   ".join(parts))
    return lines


def run_region(name: str, zip_path: Path, config: Path, folder: Path, env: dict) -> dict:
    """Run one region through the CLI and gather its figures."""
    data_dir = folder / name
    command = [str(CLI), "run", str(zip_path), "--config", str(config), "--data-dir", str(data_dir)]
    command += ["--build-dir", str(folder / f"{name}-reports"), "--quiet"]
    started = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True, env=env)
    output = done.stdout + done.stderr
    (folder / f"{name}.log").write_text(" ".join(command) + "\n\n" + output)
    row = {"region": name, "s": time.perf_counter() - started}
    row["outcome"] = outcome_of(done.returncode, output)
    if row["outcome"].startswith("report"):
        row |= region_figures(data_dir)
    else:
        row["error"] = (
            [line for line in output.splitlines() if line.startswith("error: ")] or ["?"]
        )[-1]
    return row


def row_text(row: dict) -> str:
    """One region's line of the table."""
    if "card" not in row:
        return f"{row['region']:<12} {row['outcome']}: {row.get('error', '')[:120]}"
    card, r = row["card"], row["card"]["row"]
    skill, low, high = vessel_skill([(row["model_v"], row["base_v"])])
    gap = 100 * (r["ade_m"] / row["test_best"] - 1)
    point_gap = 100 * (row["point_ade"] / row["test_best"] - 1)
    cover = row["coverage"]
    cov = "—"
    if cover.get("coverage_90") is not None:
        steps = f"{100 * cover['low_90']:.0f}–{100 * cover['high_90']:.0f}"
        cov = f"{100 * cover['coverage_90']:.1f} ({steps})"
    cv = f"{row['cv']:,.0f}" if row["cv"] is not None else "—"
    return (
        f"{row['region']:<12} {len(row['model_v']):>4}  {card['model'][:52]:<52} "
        f"{r['ade_m']:>8,.0f} {card['baseline'][:8]:>8} {r['best_baseline_ade_m']:>5,.0f} "
        f"{cv:>6} {skill:>+7.1f} % [{low:+.1f}, {high:+.1f}] {gap:>+11.1f} % "
        f"{point_gap:>+9.1f} % {cov:>18}"
    )


def vessel_skill(pairs: list[tuple], seed: int = 0) -> tuple[float, float, float]:
    """Vessel-weighted skill (%) of (model, baseline) vessel errors per region, and its 95 %
    interval resampling regions, then the vessels within each region drawn."""
    pairs = [(m, b) for m, b in pairs if len(m)]
    if not pairs:
        return (float("nan"),) * 3
    skill = 100 * (1 - sum(m.sum() for m, _ in pairs) / sum(b.sum() for _, b in pairs))
    rng = np.random.default_rng(seed)
    draws = []
    for _ in range(RESAMPLES):
        model = base = 0.0
        for i in rng.integers(0, len(pairs), len(pairs)):
            m, b = pairs[i]
            pick = rng.integers(0, len(m), len(m))
            model, base = model + m[pick].sum(), base + b[pick].sum()
        draws.append(100 * (1 - model / base))
    low, high = np.percentile(draws, [2.5, 97.5])
    return skill, float(low), float(high)


def pooled_text(rows: list[dict]) -> list[str]:
    """The pooled lines: skill with its interval, validation's choices, coverage."""
    done = [r for r in rows if "card" in r]
    if not done:
        return ["pooled: no region ended in a report"]
    skill, low, high = vessel_skill([(r["model_v"], r["base_v"]) for r in done])
    vessels = sum(len(r["model_v"]) for r in done)
    near = sum(r["card"]["row"]["ade_m"] <= 1.02 * r["test_best"] for r in done)
    point_near = sum(r["point_ade"] <= 1.02 * r["test_best"] for r in done)
    worse = [r["region"] for r in done if vessel_skill([(r["model_v"], r["base_v"])])[2] < 0]
    covered = [r["coverage"]["coverage_90"] for r in done if r["coverage"].get("coverage_90")]
    weights = [len(r["model_v"]) for r in done if r["coverage"].get("coverage_90")]
    lines = [
        f"pooled over {len(done)} regions, {vessels} test vessels: skill {skill:+.1f} % "
        f"[{low:+.1f}, {high:+.1f}] (vessel-weighted; regions, then vessels resampled)",
        f"validation's choice within 2 % of test's best model in {near} of {len(done)} regions "
        f"(the point rule, lowest validation ADE: {point_near} of {len(done)})",
        "regions where the chosen model is worse than the best baseline beyond its interval: "
        + (", ".join(worse) or "none"),
    ]
    if covered:
        pooled = 100 * float(np.average(covered, weights=weights))
        lines.append(f"90 % regions' coverage at the horizon, vessel-weighted: {pooled:.1f} %")
    return lines


def main() -> None:
    from flows.api import LocalServer

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", type=Path, default=REPO / "flows" / "configs" / "default.toml")
    parser.add_argument("--only", nargs="*", help="region names (default: every region)")
    parser.add_argument("--out", type=Path, help="keep the data dirs and logs here")
    parser.add_argument("--results", help="also write reports/results/NAME.md")
    parser.add_argument(
        "--no-run", action="store_true", help="only read the data dirs an earlier --out left"
    )
    args = parser.parse_args()
    folder = args.out or Path(tempfile.mkdtemp(prefix="regions-"))
    folder.mkdir(parents=True, exist_ok=True)
    server = LocalServer()
    server.wait_ready(60)
    env = os.environ | {"PREFECT_API_URL": server.api_url}
    lines = [f"config {args.config}, data dirs and logs under {folder}", HEADER]
    print("\n".join(lines), flush=True)
    rows = []
    try:
        for name, path in regions(args.only).items():
            if args.no_run:
                rows.append({"region": name, "outcome": "report"} | region_figures(folder / name))
            else:
                rows.append(run_region(name, path, args.config, folder, env))
            lines.append(row_text(rows[-1]))
            print(lines[-1], flush=True)
    finally:
        server.stop()
    pooled = pooled_text(rows) + context_text(rows)
    lines += pooled
    print("\n".join(pooled))
    if args.results:
        target = REPO / "reports" / "results" / f"{args.results}.md"
        target.write_text(f"# Regions: {args.config.name}\n\n```\n" + "\n".join(lines) + "\n```\n")


if __name__ == "__main__":
    main()
