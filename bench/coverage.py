"""The 90 % regions on regions nobody tuned them on: pooled, per vessel, ship group or speed.

For each data dir a `bench/regions.py --out FOLDER` run left, the verdict (its model, or the best
baseline where no model beat it on validation) forecasts its validation windows and its test
windows again; the regions are then calibrated on validation four
ways and their coverage of the test positions is printed per region (at the horizon, and the
lowest and highest over steps) and pooled over regions (each region weighted by its test
vessels, as bench/regions.py pools): `pooled` (the product's split-conformal radius per step),
`vessels` (each validation vessel's windows weighted to count once), `ship group` and `speed`
(a radius per step within each ship-type group, or each band of last speed: Mondrian conformal,
falling back to the pooled radius where a stratum has fewer than 50 validation windows).

    python bench/coverage.py FOLDER [--only gulf salish_sea]
"""

import argparse
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

LEVEL = 0.9
MIN_STRATUM = 50
SPEED_BANDS_MPS = (2.5, 6.0)  # about 5 and 12 kn: slow, cruising, fast
METHODS = ("pooled", "vessels", "ship group", "speed")


def verdict_row(data_dir: Path) -> dict | None:
    """The verdict's result row (a model, or the best baseline where no model beat it)."""
    from tasks import warehouse
    from tasks.dataset.facts import current_facts, step_of
    from tasks.dataset.version import current_version
    from tasks.report.headline import headline_card

    with warehouse.connect(data_dir, read_only=True) as con:
        card = headline_card(con, step_of(current_facts(data_dir, current_version(con))))
        runs = warehouse.run_query(con, "int_evaluated_runs", {}).to_pylist()
    if card is None:
        return None
    keys = ("kind", "architecture", "size", "target", "context", "physics_order", "horizon", "lam")
    ids = sorted(
        (r["seed"], r["run_id"]) for r in runs if all(r[k] == card["row"][k] for k in keys)
    )
    return card["row"] | {"run_id": ids[0][1] if ids else None}


def _spec(stored: dict):  # noqa: ANN202
    from tasks.runs.spec import RunSpec

    tuples = {k: tuple(v) for k, v in stored.items() if isinstance(v, list)}
    return RunSpec(**(stored | tuples))


def split_batches(data_dir: Path, row: dict) -> dict[str, tuple[list, object]]:
    """Per split, the verdict's forecasts and their dataset: a model's of its validation sample,
    a baseline's of every validation window (as each is calibrated), and every test window."""
    from tasks.config import TrainConfig
    from tasks.dataset.baseline_rules import baseline_rules
    from tasks.dataset.window_dataset import WindowDataset
    from tasks.evaluate.scoring import baseline_forecasts
    from tasks.runs.folder import RunFolder
    from tasks.runs.forecasts import load_model, split_forecasts
    from tasks.runs.run_data import encoding_for, load_split
    from tasks.train.plan import current_windows

    windows = current_windows(data_dir, [row["horizon"]])[1]
    if row["kind"] == "baseline":
        rule = baseline_rules(Path(windows.folder))[row["architecture"]]
        out = {}
        for split in ("validation", "test"):
            data = WindowDataset(Path(windows.folder), split, row["horizon"], windows.input_steps)
            out[split] = (list(baseline_forecasts(data, rule, windows.step_s)), data)
        return out
    folder = RunFolder.of(data_dir, row["run_id"])
    spec = replace(_spec(folder.record()["spec"]), physics_order=0)
    encoding = encoding_for(windows, spec)
    model = load_model(spec, encoding, folder)
    limit = TrainConfig(max_validation_windows=10000).validation_limit()
    out = {}
    for split, rows_limit in (("validation", limit), ("test", None)):
        data = load_split(windows, split, spec, rows_limit, encoding)
        out[split] = (list(split_forecasts(model, data, encoding, "cpu", spec.horizon)), data.data)
    return out


def distances(data_dir: Path) -> dict[str, dict[str, np.ndarray]] | None:
    """Validation and test: d² of each window and step under the verdict's shape (N, H), and
    each window's vessel, ship group and speed band (N,)."""
    from tasks.dataset.relative import SOG
    from tasks.runs.regions import (
        course_errors_m,
        empirical_shape,
        mahalanobis2,
        shaped,
        speed_scale_m,
    )
    from tasks.train.plan import current_windows

    row = verdict_row(data_dir)
    if row is None:
        return None
    step_s = current_windows(data_dir, [row["horizon"]])[1].step_s
    out, shape = {}, None
    for split, (batches, data) in split_batches(data_dir, row).items():
        errors = np.concatenate([course_errors_m(b.pred, b.true, b.state) for b in batches])
        state = np.concatenate([b.state for b in batches])
        rows = np.concatenate([b.rows for b in batches])
        scale = speed_scale_m(state, step_s)
        shape = shape or empirical_shape(errors, scale)  # fitted on validation, as the run is
        out[split] = {
            "d2": mahalanobis2(errors, *shaped(shape, scale)),
            "vessel": data.vessels(rows),
            "ship group": data.ship_groups(rows),
            "speed": np.digitize(state[:, SOG], SPEED_BANDS_MPS),
        }
    return out


def weighted_radius2(d2: np.ndarray, weights: np.ndarray, level: float) -> float:
    """The smallest d² whose weighted share of the validation windows (plus one) reaches level."""
    order = np.argsort(d2)
    cumulative = np.cumsum(weights[order]) / (weights.sum() + weights.mean())
    at = np.searchsorted(cumulative, level)
    return float(d2[order][at]) if at < len(order) else float("inf")


def radii2(val: dict, method: str) -> dict:
    """Per step the calibrated r² of the method: one (pooled, vessels) or one per stratum."""
    d2, steps = val["d2"], val["d2"].shape[1]
    ones = np.ones(len(d2))
    pooled = [weighted_radius2(d2[:, h], ones, LEVEL) for h in range(steps)]
    if method == "pooled":
        return {None: pooled}
    if method == "vessels":
        _, inverse, counts = np.unique(val["vessel"], return_inverse=True, return_counts=True)
        weights = 1.0 / counts[inverse]
        return {None: [weighted_radius2(d2[:, h], weights, LEVEL) for h in range(steps)]}
    by = {}
    for stratum in np.unique(val[method]):
        rows = val[method] == stratum
        if rows.sum() >= MIN_STRATUM:
            by[stratum] = [weighted_radius2(d2[rows, h], ones[rows], LEVEL) for h in range(steps)]
    return by | {None: pooled}


def coverage(test: dict, val: dict, method: str) -> np.ndarray:
    """Per step the share of test positions inside the method's regions (H,)."""
    radii = radii2(val, method)
    keys = test[method] if method in ("ship group", "speed") else np.full(len(test["d2"]), None)
    r2 = np.array([radii.get(k, radii[None]) for k in keys])  # (N, H)
    return (test["d2"] <= r2).mean(axis=0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path, help="a bench/regions.py --out folder")
    parser.add_argument("--only", nargs="*", help="region names (default: every data dir)")
    args = parser.parse_args()
    names = sorted(p.name for p in args.folder.iterdir() if (p / "warehouse.duckdb").exists())
    header = f"{'region':<12} {'test':>5} " + " ".join(f"{m:>20}" for m in METHODS)
    print(f"90 % regions' test coverage at the horizon (lowest–highest over steps)\n{header}")
    pooled = {m: [] for m in METHODS}
    for name in (n for n in names if not args.only or n in args.only):
        found = distances(args.folder / name)
        if found is None:
            print(f"{name:<12} no report")
            continue
        vessels = len(np.unique(found["test"]["vessel"]))
        cells = []
        for method in METHODS:
            steps = coverage(found["test"], found["validation"], method)
            pooled[method].append((vessels, steps))
            cells.append(f"{100 * steps[-1]:.1f} ({100 * steps.min():.0f}–{100 * steps.max():.0f})")
        print(f"{name:<12} {vessels:>5} " + " ".join(f"{c:>20}" for c in cells), flush=True)
    cells = []
    for method in METHODS:
        weights = np.array([w for w, _ in pooled[method]], dtype=float)
        steps = np.average(np.stack([s for _, s in pooled[method]]), axis=0, weights=weights)
        cells.append(f"{100 * steps[-1]:.1f} ({100 * steps.min():.0f}–{100 * steps.max():.0f})")
    print(f"{'pooled':<12} {int(weights.sum()):>5} " + " ".join(f"{c:>20}" for c in cells))
    drift = [
        np.median([abs(100 * steps[-1] - 100 * LEVEL) for _, steps in pooled[m]]) for m in METHODS
    ]
    print(f"{'drift':<12} {'':>5} " + " ".join(f"{d:>20.1f}" for d in drift))
    print("drift: the median over regions of |coverage − 90 %| at the horizon, in points")


if __name__ == "__main__":
    main()
