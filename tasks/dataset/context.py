"""Context inputs (`[grid] contexts`): what the traffic prior and the ship type tell a model.

With `lanes`, every input step of a window also carries, the same at each step: the `lanes`
baseline's residual over constant velocity at each future step in the model's output units and
frame (2H), the mean velocity of the cells read, along and across the vessel's course as a
fraction of its speed (2), the log of the points read (1), and the vessel's ship-type group
one-hot (6). The targets are unchanged, but a residual model adds the first 2H columns to its
output (`models.registry.offset_by_inputs`): with a zero head it is the `lanes` baseline, and
it learns what the prior gets wrong rather than learning to copy it.
"""

import numpy as np

from tasks.dataset.relative import COG, SOG, to_frame
from tasks.dataset.traffic_prior import TrafficPrior, lane_context, lane_residual_m
from tasks.ship_types import SHIP_GROUPS

CONTEXTS = ("none", "lanes")
TRAFFIC_SCALE = 10.0  # log1p(points) of a busy lane is ~8: divided, about 1


def context_width(context: str, horizon: int) -> int:
    """The input features a context adds."""
    return 0 if context == "none" else 2 * horizon + 3 + len(SHIP_GROUPS)


def lane_inputs(
    prior: TrafficPrior,
    origin: np.ndarray,
    groups: np.ndarray,
    horizon: int,
    step_s: float,
    frame: str,
    unit_m: float,
) -> np.ndarray:
    """The `lanes` context (B, 2H + 9) of last states (B, 6) and ship-type groups (B,)."""
    origin = np.asarray(origin, dtype=np.float64)
    lanes = lane_context(prior, origin, horizon)
    residual = to_frame(lane_residual_m(prior, lanes, origin, step_s), origin[:, COG], frame)
    speed = np.maximum(origin[:, SOG], prior.config.min_speed_mps)
    flow = to_frame(lanes.velocity[:, None], origin[:, COG], "course")[:, 0] / speed[:, None]
    traffic = np.log1p(lanes.points)[:, None] / TRAFFIC_SCALE
    one_hot = np.eye(len(SHIP_GROUPS))[np.asarray(groups, dtype=np.int64)]
    columns = [residual.reshape(len(origin), -1) / unit_m, flow, traffic, one_hot]
    return np.concatenate(columns, axis=1).astype(np.float32)
