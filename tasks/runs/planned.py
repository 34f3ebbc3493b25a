"""A planned run: its spec, the id that names its folder and rows, and the code that made it."""

import hashlib
import json
from dataclasses import dataclass

from tasks.config import TrainConfig
from tasks.repo import digest_code
from tasks.runs.spec import RunSpec

# the code a run's result depends on: a change there means new runs (rescoring and seed
# ensembles make runs too, though evaluation holds them)
TRAINING_CODE = ("models", "tasks.train", "tasks.runs", "tasks.dataset")
TRAINING_CODE += ("tasks.evaluate.rescoring", "tasks.evaluate.seed_ensembles")


@dataclass(frozen=True)
class PlannedRun:
    """A run spec, the id that names its folder and rows, and what else made it."""

    run_id: str
    spec: RunSpec
    kind: str = "model"  # model | ensemble | baseline
    train_settings: str = "{}"  # JSON of the [train] settings that change a result
    code_version: str = ""
    trained_from: str | None = None  # a shorter horizon's run: the run whose model scores it
    members: tuple[str, ...] = ()  # an ensemble: the runs whose models it averages


def code_version() -> str:
    """Hash of the model and training code: a change there means new runs."""
    return digest_code(*TRAINING_CODE)[:12]


def train_settings(train: TrainConfig) -> str:
    """The [train] settings that change a result, as canonical JSON."""
    return json.dumps(train.result_settings(), sort_keys=True)


def run_id(spec: RunSpec, data_version: str, code: str, settings: str = "{}") -> str:
    """Stable id of a spec trained on a data version by a code version with these settings."""
    text = f"{spec.digest()}|{data_version}|{code}|{settings}"
    target = spec.target if spec.context == "none" else f"{spec.target}-{spec.context}"
    output = "-gaussian" if json.loads(settings).get("output") == "gaussian" else ""
    output += f"-mean{len(spec.seeds)}" if spec.seeds else ""
    return (
        f"{spec.architecture}-{spec.size}-{target}-o{spec.physics_order}-h{spec.horizon}{output}-"
        + hashlib.sha256(text.encode()).hexdigest()[:10]
    )
