"""What a window's observed future does: straight, turning, speeding up, slowing or stopping."""

import numpy as np

from tasks.trajectory.kinematics import FEATURES, wrap180

MANOEUVRES = ("straight", "turning", "speeding_up", "slowing", "stopping")
TURN_DEG = 10.0  # straight: |Δcourse| under this at every future step
SPEED_CHANGE = 0.2  # straight: the speed at the horizon within ±20 % of the last fix's
STOPPED_MPS = 0.5  # stopping: slower than this (about 1 kn) at the horizon
SOG, COG = FEATURES.index("sog_mps"), FEATURES.index("cog_deg")


def manoeuvres(raw: np.ndarray, starts: np.ndarray, input_steps: int, horizon: int) -> np.ndarray:
    """Each window's manoeuvre (indices into MANOEUVRES, int8) from its last fix and future.

    `raw` is a split's (n, 6) features, `starts` the windows' first rows. Stopping comes first,
    then turning, then a change of speed; what is left is straight.
    """
    if len(starts) == 0:
        return np.zeros(0, dtype=np.int8)
    rows = starts.astype(np.int64)[:, None] + input_steps - 1 + np.arange(horizon + 1)
    sog, cog = raw[rows, SOG], raw[rows, COG]  # (N, H + 1): the last fix, then the future
    turn = np.abs(wrap180(cog[:, 1:] - cog[:, :1])).max(axis=1)
    change = (sog[:, -1] - sog[:, 0]) / np.maximum(sog[:, 0], STOPPED_MPS)
    kind = np.select(
        [
            sog[:, -1] < STOPPED_MPS,
            turn >= TURN_DEG,
            change >= SPEED_CHANGE,
            change <= -SPEED_CHANGE,
        ],
        [4, 1, 2, 3],
        default=0,
    )
    return kind.astype(np.int8)
