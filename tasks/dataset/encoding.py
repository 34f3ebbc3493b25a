"""Target parameterisations (`[grid] targets`): what a model reads and predicts, back to lat/lon.

`absolute` is the paper's: min-max-scaled features in, scaled lat/lon out. `offset` and
`residual` work in metres from the last observed position (azimuthal equidistant on the sphere):
in, past positions in metres, SOG, COG as (sin, cos), acceleration, COG rate (with
`step_inputs`, each step's displacement; with `position_inputs`, each step's lat/lon and, in the
course frame, the absolute course), standardised by training statistics; out, the future
positions (`offset`) or what they add to the constant-velocity extrapolation (`residual`), in
the `north_east` frame or the `course` frame (along and across the last course). Both are
trained in metres divided by one scale of the training split (`loss_scale_m`), the unit the
physics residual is measured in as well.
"""

from dataclasses import dataclass

import numpy as np
import torch

from models.geodesy import from_local_m
from models.physics import PhysicsTargets, expected_displacements, physics_targets
from tasks.dataset.context import context_width, lane_inputs
from tasks.dataset.relative import (
    COG,
    LAT,
    LON,
    all_features,
    cv_offsets_m,
    feature_names,
    from_frame,
    local_m,
    relative_inputs,
    target_m,
    to_frame,
)
from tasks.dataset.scaling import MinMaxScaler
from tasks.dataset.target_stats import TargetStats
from tasks.dataset.traffic_prior import TrafficPrior

TARGETS = ("absolute", "offset", "residual")


@dataclass(frozen=True)
class Encoding:
    """One target at one horizon: inputs, outputs (in loss units) and the way back to lat/lon."""

    target: str
    horizon: int
    input_steps: int
    step_s: float
    scaler: MinMaxScaler
    stats: TargetStats | None = None
    frame: str = "north_east"
    step_inputs: bool = False
    position_inputs: bool = False
    context: str = "none"  # "lanes": the traffic prior and ship-type group as inputs too
    prior: TrafficPrior | None = None  # the data version's, for `lanes`
    fold_priors: tuple[TrafficPrior, ...] = ()  # the prior without each fold of training vessels

    @property
    def features(self) -> int:
        """F of the model's input `x[B, W_in, F]`."""
        if self.target == "absolute":
            return len(self.scaler.features)
        return len(self._columns()) + context_width(self.context, self.horizon)

    def _columns(self) -> list[int]:
        names = feature_names(self.frame, self.step_inputs, self.position_inputs)
        every = all_features(self.frame)
        return [every.index(name) for name in names]

    @property
    def gain(self) -> float:
        """Model output × gain = prediction in loss units (outputs are standardised)."""
        if self.target == "absolute":
            return 1.0
        return self.stats.output_scale_m[f"{self.target}-h{self.horizon}"] / self.stats.loss_scale_m

    def inputs(
        self, raw_in: np.ndarray, groups: np.ndarray | None = None, folds: np.ndarray | None = None
    ) -> np.ndarray:
        """Model inputs (B, W_in, F) float32 of raw input steps (B, W_in, 6); for a context, the
        windows' ship-type groups (B,) and, for training windows, their vessels' folds (B,):
        each reads the prior without its own fold, never its own track."""
        if self.target == "absolute":
            return self.scaler.scale(raw_in)
        columns = self._columns()
        mean = np.asarray(self.stats.mean[self.frame])[columns]
        std = np.asarray(self.stats.std[self.frame])[columns]
        x = ((relative_inputs(raw_in, self.frame)[..., columns] - mean) / std).astype(np.float32)
        if self.context == "none":
            return x
        if self.prior is None or groups is None:
            raise ValueError("the lanes context needs the version's traffic prior and ship types")
        context = self._context(raw_in[:, -1], groups, folds)  # (B, C)
        steps = np.broadcast_to(context[:, None], (len(x), x.shape[1], context.shape[1]))
        return np.concatenate([x, steps], axis=-1)

    def _context(self, origin: np.ndarray, groups: np.ndarray, folds: np.ndarray | None):  # noqa: ANN202
        unit_m = self.stats.output_scale_m[f"{self.target}-h{self.horizon}"]
        args = (self.horizon, self.step_s, self.frame, unit_m)
        if folds is None:
            return lane_inputs(self.prior, origin, groups, *args)
        out = np.empty((len(origin), context_width(self.context, self.horizon)), np.float32)
        for fold in np.unique(folds):
            rows = folds == fold
            prior = self.prior if fold < 0 else self.fold_priors[fold]
            out[rows] = lane_inputs(prior, origin[rows], groups[rows], *args)
        return out

    def outputs(self, raw: np.ndarray) -> np.ndarray:
        """Training targets (B, H, 2) float32, in loss units, of raw windows (B, W_in + H, 6)."""
        if self.target == "absolute":
            return self.scaler.scale(raw[:, self.input_steps :])[..., :2]
        metres = target_m(self.target, raw, self.input_steps, self.step_s)
        turned = to_frame(metres, raw[:, self.input_steps - 1, COG], self.frame)
        return (turned / self.stats.loss_scale_m).astype(np.float32)

    def to_latlon(self, units: np.ndarray, origin: np.ndarray) -> np.ndarray:
        """Predictions in loss units (B, H, 2) back to lat/lon degrees, given the last states."""
        if self.target == "absolute":
            return self.scaler.unscale(units, slice(0, 2))
        turned = units.astype(np.float64) * self.stats.loss_scale_m
        metres = from_frame(turned, origin[:, COG], self.frame)
        if self.target == "residual":
            metres = metres + cv_offsets_m(origin, units.shape[1], self.step_s)
        lat0, lon0 = origin[:, None, LAT], origin[:, None, LON]
        return np.stack(from_local_m(metres[..., 0], metres[..., 1], lat0, lon0), axis=-1)

    def physics_targets(
        self, state: torch.Tensor, order: int, earth: str, kinematics: str
    ) -> PhysicsTargets:
        """Expected displacements (DESIGN.md §5) in the units and frame of the outputs."""
        args = (self.horizon, self.step_s, order, earth, kinematics)
        if self.target == "absolute":
            return physics_targets(state, *args, self.scaler)
        origin = state.to(torch.float64).numpy()
        degrees = expected_displacements(torch.from_numpy(origin), *args).numpy()  # (B, H, 2)
        positions = local_m(origin[:, None, :2] + degrees.cumsum(axis=1), origin)
        if self.target == "residual":
            positions = positions - cv_offsets_m(origin, self.horizon, self.step_s)
        steps = np.diff(positions, axis=1, prepend=np.zeros_like(positions[:, :1]))
        turned = to_frame(steps, origin[:, COG], self.frame)  # (B, H, 2) metres
        return PhysicsTargets(torch.from_numpy(turned / self.stats.loss_scale_m).float())
