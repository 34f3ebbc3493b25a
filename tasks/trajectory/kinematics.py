"""Kinematic features on the uniform grid: speed in m/s, acceleration and signed turn rate."""

import numpy as np

from models.geodesy import KNOT_MPS
from tasks.trajectory.interpolate import Tracks, trip_bounds

FEATURES = ("lat", "lon", "sog_mps", "cog_deg", "accel_mps2", "cog_rate_dps")


def wrap180(degrees: np.ndarray) -> np.ndarray:
    """Angles wrapped into (−180, 180]."""
    return 180.0 - np.mod(180.0 - degrees, 360.0)


def add_features(grid: Tracks) -> dict[str, np.ndarray]:
    """Backward-difference features; each trip's first point, which has none, is dropped."""
    sog_mps = grid.sog_kn * KNOT_MPS
    dt = np.diff(grid.t_s, prepend=np.nan)
    accel = np.diff(sog_mps, prepend=np.nan) / dt
    turn = wrap180(np.diff(grid.cog_deg, prepend=np.nan)) / dt
    first = np.zeros(len(grid), dtype=bool)
    first[trip_bounds(grid.trip_id)[:-1]] = True
    keep = ~first
    return {
        "trip_id": grid.trip_id[keep],
        "t_s": grid.t_s[keep],
        "lat": grid.lat[keep],
        "lon": grid.lon[keep],
        "sog_mps": sog_mps[keep],
        "cog_deg": grid.cog_deg[keep],
        "accel_mps2": accel[keep],
        "cog_rate_dps": turn[keep],
    }
