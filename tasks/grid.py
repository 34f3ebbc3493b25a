"""The training grid: frozen run specs with stable ids, and what of it is already done."""

import hashlib
import itertools
from dataclasses import dataclass

from tasks.config import GridConfig, PhysicsConfig
from tasks.train import RunSpec
from tasks.versions import digest_files

TRAINING_CODE = ("models", "tasks/train.py", "tasks/datasets.py", "tasks/scaling.py")


@dataclass(frozen=True)
class PlannedRun:
    """A run spec and the id that names its folder and its rows."""

    run_id: str
    spec: RunSpec


def code_version() -> str:
    """Hash of the model and training code: a change there means new runs."""
    return digest_files(TRAINING_CODE, ".py")[:12]


def run_id(spec: RunSpec, data_version: str, code: str) -> str:
    """Stable id of a spec trained on a data version by a code version."""
    text = f"{spec.digest()}|{data_version}|{code}"
    return (
        f"{spec.architecture}-{spec.size}-o{spec.order}-h{spec.horizon}-"
        + hashlib.sha256(text.encode()).hexdigest()[:10]
    )


def expand_grid(grid: GridConfig, physics: PhysicsConfig, data_version: str) -> list[PlannedRun]:
    """Every run of the grid; λ is swept for orders 1 and 2 only (order 0 has λ = 0)."""
    code, runs = code_version(), []
    for arch, size, order, horizon, seed in itertools.product(
        grid.architectures, grid.sizes, grid.orders, grid.horizons, grid.seeds
    ):
        for lam in grid.lambdas if order > 0 else [0.0]:
            spec = RunSpec(arch, size, order, lam, horizon, seed, physics.earth, physics.kinematics)
            runs.append(PlannedRun(run_id(spec, data_version, code), spec))
    return runs


ROW = "{:<44} {:<12} {:<8} {:>5} {:>8} {:>3} {:>4}  {}"


def describe_plan(runs: list[PlannedRun], done: set[str]) -> str:
    """A table of the planned runs, marking those already finished."""
    lines = [ROW.format("run_id", "arch", "size", "order", "lambda", "h", "seed", "status")]
    for run in runs:
        s, status = run.spec, "done" if run.run_id in done else "to train"
        fields = (s.architecture, s.size, s.order, f"{s.lam:g}", s.horizon, s.seed, status)
        lines.append(ROW.format(run.run_id, *fields))
    todo = sum(r.run_id not in done for r in runs)
    lines.append(f"{len(runs)} runs, {len(runs) - todo} done, {todo} to train")
    return "\n".join(lines)
