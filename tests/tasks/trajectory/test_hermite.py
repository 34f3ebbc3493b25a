"""The whole-array Hermite curves equal scipy's PchipInterpolator and CubicHermiteSpline exactly."""

import numpy as np
import pytest
from scipy.interpolate import CubicHermiteSpline, PchipInterpolator

from tasks.trajectory.interpolate import (
    Tracks,
    _smooth_columns,
    interpolate_tracks,
    kinematic_slopes,
    trip_bounds,
)

STEP_S = 120.0


def scipy_grid(tracks: Tracks, method: str) -> np.ndarray:
    """The grid values (G, 5) of every trip with two or more times, one scipy curve per trip."""
    bounds = trip_bounds(tracks.trip_id)
    smooth, slopes = (
        _smooth_columns(tracks),
        kinematic_slopes(tracks.lat, tracks.sog_kn, tracks.cog_deg),
    )
    parts = []
    for a, b in zip(bounds[:-1], bounds[1:], strict=True):
        t = tracks.t_s[a:b] - tracks.t_s[a]
        if b - a < 2 or t[-1] <= 0:
            continue
        grid = np.arange(int(np.floor(t[-1] / STEP_S + 1e-9)) + 1) * STEP_S
        values = PchipInterpolator(t, smooth[a:b], axis=0)(grid)
        if method == "kinematic":
            values[:, :2] = CubicHermiteSpline(t, smooth[a:b, :2], slopes[a:b], axis=0)(grid)
        parts.append(values)
    return np.concatenate(parts)


def awkward_trips(seed: int = 3) -> Tracks:
    """Trips of 1, 2, 3 and many points: flat runs, reversals, a last time on the grid, gaps."""
    rng = np.random.default_rng(seed)
    trips = [
        np.array([0.0]),
        np.array([0.0, 50.0]),
        np.array([0.0, 120.0, 240.0]),
        np.array([0.0, 30.0, 31.0, 400.0, 960.0]),
        np.cumsum(np.concatenate([[0.0], rng.uniform(1, 600, 300)])),
    ]
    columns = []
    for i, t in enumerate(trips):
        n = len(t)
        lat = 40 + np.cumsum(rng.choice([-1e-3, 0.0, 1e-3], n))  # flat runs and reversals
        lon = -70 + np.cumsum(rng.normal(0, 1e-3, n))
        columns.append((np.full(n, i), 1.6e9 + 7.0 * i + t, lat, lon, rng.uniform(0, 20, n)))
    trip_id, t_s, lat, lon, sog = (np.concatenate(c) for c in zip(*columns, strict=True))
    cog = rng.uniform(0, 360, len(t_s))
    cog[::7] = 0.0
    return Tracks(trip_id, t_s, lat, lon, sog, cog)


@pytest.mark.parametrize("method", ["pchip", "kinematic"])
def test_every_grid_value_equals_scipy_s_to_the_last_bit(method):
    tracks = awkward_trips()
    grid, dropped = interpolate_tracks(tracks, STEP_S, method)
    expected = scipy_grid(tracks, method)
    assert dropped == 1 and len(grid) == len(expected) > 300
    cog = np.degrees(np.arctan2(expected[:, 3], expected[:, 4])) % 360.0
    for got, want in zip(
        (grid.lat, grid.lon, grid.sog_kn, grid.cog_deg), (*expected[:, :3].T, cog), strict=True
    ):
        assert np.array_equal(got, want)
    assert np.count_nonzero(grid.trip_id == 2) == 3  # its last time is on the grid: kept


def test_a_trip_whose_times_do_not_increase_is_named():
    tracks = awkward_trips()
    t_s = tracks.t_s.copy()
    t_s[np.flatnonzero(tracks.trip_id == 4)[5]] = t_s[np.flatnonzero(tracks.trip_id == 4)[4]]
    repeated = Tracks(tracks.trip_id, t_s, tracks.lat, tracks.lon, tracks.sog_kn, tracks.cog_deg)
    with pytest.raises(ValueError, match="trip 4: its times must increase strictly"):
        interpolate_tracks(repeated, STEP_S, "pchip")


@pytest.mark.parametrize("method", ["pchip", "kinematic"])
def test_no_usable_trip_gives_an_empty_grid(method):
    ones = np.ones(3)
    one_time_each = Tracks(np.array([1, 2, 2]), np.array([0.0, 5.0, 5.0]), ones, ones, ones, ones)
    grid, dropped = interpolate_tracks(one_time_each, STEP_S, method)
    assert dropped == 2 and len(grid) == 0 and grid.lat.shape == (0,)
