"""What a training run is (a point of the grid), what it reads, and what it reports."""

import hashlib
import json
from dataclasses import asdict, dataclass


@dataclass(frozen=True)
class RunSpec:
    """One point of the grid."""

    architecture: str
    size: str
    physics_order: int  # 0: no physics loss, 1: Euler + Taylor midpoint, 2: Heun
    lam: float
    horizon: int
    seed: int
    earth: str = "small_angle"
    kinematics: str = "hold"
    target: str = "absolute"  # absolute | offset | residual (tasks.dataset.encoding)
    frame: str = "north_east"  # offset/residual: north_east | course ([encoding])
    step_inputs: bool = False  # offset/residual: each step's displacement as inputs too
    position_inputs: bool = False  # offset/residual: lat/lon of each step as inputs too
    trained_horizon: int | None = None  # set: scored at `horizon` by the model of this horizon
    loss_horizons: tuple[int, ...] | None = None  # set: a shared model's loss is their mean
    context: str = "none"  # relative targets: "lanes" reads the traffic prior and ship type too
    seeds: tuple[int, ...] | None = None  # set: the mean of these seeds' models (an ensemble)
    # residual targets: what a zero output forecasts, constant velocity ("cv") or, with a
    # context, the `lanes` forecast its context inputs carry ("lanes")
    residual_over: str = "cv"

    @property
    def model_horizon(self) -> int:
        """The steps the model predicts: its own horizon, or the longer one it was trained at."""
        return self.trained_horizon or self.horizon

    def digest(self) -> str:
        """A stable hash of the spec's fields (those added unset leave it as before)."""
        unset = {"trained_horizon": None, "loss_horizons": None, "context": "none", "seeds": None}
        unset["residual_over"] = "cv"
        fields = {k: v for k, v in asdict(self).items() if k not in unset or v != unset[k]}
        return hashlib.sha256(json.dumps(fields, sort_keys=True).encode()).hexdigest()[:12]


@dataclass(frozen=True)
class PreparedWindows:
    """A reference to a published data version: its folder, window length, grid step and the
    horizons it has windows for."""

    folder: str
    input_steps: int
    step_s: float
    horizons: tuple[int, ...] = ()


@dataclass(frozen=True)
class TrainResult:
    """What a finished run reports; its files are in `folder`."""

    epochs: int
    best_epoch: int
    seconds: float
    val_loss: float
    val_ade_m: float
    parameters: int
    folder: str
