"""Interpolation onto the 2-minute grid: great-circle accuracy, COG through north, dropped trips."""

import numpy as np
import pytest

from tasks.trajectory.interpolate import Tracks, interpolate_parallel, interpolate_tracks

R = 6_371_000.0
KNOT = 1852 / 3600


def great_circle(t_s, lat0=50.0, lon0=-5.0, bearing=60.0, speed_mps=10 * KNOT):
    """Exact positions and course of a vessel on a great circle at constant speed."""
    phi1, lmb1, theta = np.radians(lat0), np.radians(lon0), np.radians(bearing)
    delta = speed_mps * np.asarray(t_s) / R
    phi2 = np.arcsin(np.sin(phi1) * np.cos(delta) + np.cos(phi1) * np.sin(delta) * np.cos(theta))
    lmb2 = lmb1 + np.arctan2(
        np.sin(theta) * np.sin(delta) * np.cos(phi1), np.cos(delta) - np.sin(phi1) * np.sin(phi2)
    )
    # course at the new point: the reverse bearing turned round
    y = np.sin(lmb1 - lmb2) * np.cos(phi1)
    x = np.cos(phi2) * np.sin(phi1) - np.sin(phi2) * np.cos(phi1) * np.cos(lmb1 - lmb2)
    course = (np.degrees(np.arctan2(y, x)) + 180.0) % 360.0
    return np.degrees(phi2), np.degrees(lmb2), course


def haversine_m(lat1, lon1, lat2, lon2):
    p1, p2 = np.radians(lat1), np.radians(lat2)
    a = (
        np.sin((p2 - p1) / 2) ** 2
        + np.cos(p1) * np.cos(p2) * np.sin(np.radians(lon2 - lon1) / 2) ** 2
    )
    return 2 * R * np.arcsin(np.sqrt(a))


def irregular_track(seed=0, hours=3.0):
    rng = np.random.default_rng(seed)
    t = np.cumsum(np.concatenate([[0.0], rng.uniform(10, 90, size=int(hours * 3600 / 50))]))
    lat, lon, cog = great_circle(t)
    n = len(t)
    return Tracks(np.full(n, 7), 1.6e9 + t, lat, lon, np.full(n, 10.0), cog), t


@pytest.mark.parametrize("method", ["pchip", "kinematic"])
def test_great_circle_reproduced_on_the_grid_within_a_metre(method):
    tracks, t = irregular_track()
    grid, dropped = interpolate_tracks(tracks, 120.0, method)
    elapsed = grid.t_s - tracks.t_s[0]
    assert dropped == 0 and np.allclose(np.diff(elapsed), 120.0)
    assert elapsed[0] == 0 and elapsed[-1] <= t[-1] < elapsed[-1] + 120
    lat, lon, cog = great_circle(elapsed)
    assert haversine_m(grid.lat, grid.lon, lat, lon).max() < 1.0
    assert np.abs(grid.sog_kn - 10.0).max() < 1e-9
    assert np.abs((grid.cog_deg - cog + 180) % 360 - 180).max() < 0.01


def test_turn_through_north_passes_0_not_180():
    t = np.arange(0, 600.0, 60.0)
    cog = np.linspace(350.0, 370.0, len(t)) % 360.0
    n = len(t)
    tracks = Tracks(np.ones(n, int), t, np.full(n, 10.0), np.full(n, 10.0), np.full(n, 8.0), cog)
    grid, _ = interpolate_tracks(tracks, 120.0, "pchip")
    unwrapped = (grid.cog_deg + 180) % 360 - 180  # around 0: values near ±10, never near 180
    assert np.abs(unwrapped).max() <= 10.0 + 1e-9
    assert np.all((grid.cog_deg >= 0) & (grid.cog_deg < 360))


def test_trips_with_fewer_than_two_times_are_dropped_and_counted():
    trip = np.array([1, 2, 2, 3, 3, 3])
    t = np.array([0.0, 0.0, 60.0, 0.0, 200.0, 400.0])
    ones = np.ones(6)
    grid, dropped = interpolate_tracks(Tracks(trip, t, ones, ones, ones, ones * 90), 120.0, "pchip")
    assert dropped == 1
    assert list(np.unique(grid.trip_id)) == [2, 3]
    assert np.count_nonzero(grid.trip_id == 3) == 4  # 0, 120, 240, 360


def test_two_workers_give_the_same_grid_as_one():
    parts = [irregular_track(seed=s, hours=1.0)[0] for s in range(40)]
    tracks = Tracks(
        *(
            np.concatenate(
                [getattr(p, f) + (i * 10 if f == "trip_id" else 0) for i, p in enumerate(parts)]
            )
            for f in Tracks.__dataclass_fields__
        )
    )
    import tasks.trajectory.interpolate as module

    serial, _ = interpolate_tracks(tracks, 120.0, "pchip")
    threshold, module.PARALLEL_MIN_POINTS = module.PARALLEL_MIN_POINTS, 0
    try:
        parallel, _ = interpolate_parallel(tracks, 120.0, "pchip", workers=2)
    finally:
        module.PARALLEL_MIN_POINTS = threshold
    for field in Tracks.__dataclass_fields__:
        assert np.array_equal(getattr(serial, field), getattr(parallel, field))
