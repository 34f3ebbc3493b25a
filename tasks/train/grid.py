"""The training grid: frozen run specs with stable ids, and why a run is to be trained."""

import itertools
import json
from dataclasses import asdict, replace
from typing import Any

from tasks.config import Config, EncodingConfig, PhysicsConfig
from tasks.runs.planned import PlannedRun, code_version, run_id, train_settings
from tasks.runs.spec import RunSpec


def _spec(point: tuple, lam: float, physics: PhysicsConfig, encoding: EncodingConfig) -> RunSpec:
    arch, size, target, context, order, horizon, seed = point
    relative = target != "absolute"  # the [encoding] settings apply to relative targets only
    return RunSpec(
        arch,
        size,
        order,
        lam,
        horizon,
        seed,
        physics.earth,
        physics.kinematics,
        target,
        encoding.frame if relative else "north_east",
        encoding.step_inputs and relative,
        encoding.position_inputs and relative,
        context=context if relative else "none",
        residual_over="lanes" if target == "residual" and context != "none" else "cv",
    )


def expand_grid(config: Config, data_version: str) -> list[PlannedRun]:
    """Every run of the grid; λ is swept for orders 1 and 2 only (order 0 has λ = 0)."""
    grid, code, settings, runs = config.grid, code_version(), train_settings(config.train), []
    shared = grid.shared_horizons and len(grid.horizons) > 1
    longest, losses = (max(grid.horizons), tuple(sorted(grid.horizons))) if shared else (None, None)
    contexts = grid.contexts
    for point in itertools.product(
        grid.architectures,
        grid.sizes,
        grid.targets,
        contexts,
        grid.orders,
        grid.horizons,
        grid.seeds,
    ):
        if point[2] == "absolute" and point[3] != contexts[0]:
            continue  # absolute targets read no context: one run, not one per context
        for lam in grid.lambdas if point[4] > 0 else [0.0]:
            spec, trained_from = _spec(point, lam, config.physics, config.encoding), None
            spec = replace(spec, loss_horizons=losses)
            if longest is not None and spec.horizon < longest:
                trained = replace(spec, horizon=longest)
                trained_from = run_id(trained, data_version, code, settings)
                spec = replace(spec, trained_horizon=longest)
            ident = run_id(spec, data_version, code, settings)
            runs.append(PlannedRun(ident, spec, "model", settings, code, trained_from))
    return runs + (seed_ensembles(runs, data_version) if grid.seed_ensembles else [])


def seed_ensembles(runs: list[PlannedRun], data_version: str) -> list[PlannedRun]:
    """One ensemble per grid point with two or more seeds: the mean of their models, planned
    after them (its spec is the first seed's, with `seeds` set)."""
    groups: dict[RunSpec, list[PlannedRun]] = {}
    for run in (r for r in runs if r.kind == "model"):
        groups.setdefault(replace(run.spec, seed=0), []).append(run)
    ensembles = []
    for members in (m for m in groups.values() if len(m) > 1):
        first, ids = members[0], tuple(m.run_id for m in members)
        spec = replace(first.spec, seeds=tuple(m.spec.seed for m in members))
        settings, code = first.train_settings, first.code_version
        ident = run_id(spec, data_version, code, settings)
        ensembles.append(PlannedRun(ident, spec, "ensemble", settings, code, None, ids))
    return ensembles


def why_train(run: PlannedRun, data_version: str, earlier: dict[str, Any] | None) -> str:
    """Why a run is to be trained, against the latest completed run of the same spec."""
    if earlier is None:
        return "new spec"
    reasons = []
    if earlier.get("data_version") != data_version:
        reasons.append(f"data version {earlier.get('data_version')} → {data_version}")
    if earlier.get("code_version") != run.code_version:
        reasons.append("training code changed")
    spec = asdict(run.spec)
    reasons += [
        f"{name} {earlier[name]} → {spec[name]}"
        for name in (
            "earth",
            "kinematics",
            "frame",
            "step_inputs",
            "position_inputs",
            "context",
            "residual_over",
        )
        if name in earlier and earlier[name] != spec[name]
    ]
    before = json.loads(earlier.get("train_settings") or "{}")
    now = json.loads(run.train_settings)
    reasons += [
        f"train.{key} {before.get(key, '?')} → {now[key]}"
        for key in sorted(now)
        if before.get(key, "?") != now[key]
    ]
    return "; ".join(reasons) or "not trained yet"


ROW = "{:<54} {:<12} {:<8} {:<15} {:>5} {:>8} {:>3} {:>4}  {}"


def describe_plan(
    runs: list[PlannedRun], done: set[str], reasons: dict[str, str] | None = None
) -> str:
    """A table of the planned runs: finished, or to train and why."""
    reasons = reasons or {}
    header = ("run_id", "arch", "size", "target", "order", "lambda", "h", "seed", "status")
    lines = [ROW.format(*header)]
    for run in runs:
        s = run.spec
        status = "done" if run.run_id in done else f"to train: {reasons.get(run.run_id, 'new')}"
        fields = (
            s.architecture,
            s.size,
            s.target if s.context == "none" else f"{s.target}+{s.context}",
            s.physics_order,
            f"{s.lam:g}",
            s.horizon,
            "mean" if s.seeds else s.seed,
        )
        lines.append(ROW.format(run.run_id, *fields, status))
    todo = sum(r.run_id not in done for r in runs)
    lines.append(f"{len(runs)} runs, {len(runs) - todo} done, {todo} to train")
    return "\n".join(lines)
