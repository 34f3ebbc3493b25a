"""Jump detection against a fix-by-fix reference, and the gaps and trips it recomputes."""

import numpy as np
import pytest

from tasks.cleaning.jumps import Track, jump_mask, refit

MAX_KN, GAP_S = 50.0, 3600.0


def reference(track: Track) -> np.ndarray:
    """The rule read literally: compare each fix with the previous kept fix of its vessel."""
    jump = np.zeros(len(track.t), dtype=bool)
    anchor = 0
    for k in range(1, len(track.t)):
        if track.vessel[k] != track.vessel[k - 1]:
            anchor = k
            continue
        late = track.t[k] - track.t[anchor] > GAP_S
        if late or track.speed_kn(anchor, np.array([k]))[0] <= MAX_KN:
            anchor = k
        else:
            jump[k] = True
    return jump


def east_track(minutes: list[float], east_deg: list[float], vessel: int = 1) -> Track:
    """One vessel on the equator: fixes at these minutes and longitudes."""
    n = len(minutes)
    return Track(
        np.full(n, vessel), np.array(minutes) * 60.0, np.zeros(n), np.array(east_deg, dtype=float)
    )


def joined(a: Track, b: Track) -> Track:
    """Two vessels' tracks as one, the first vessel's fixes first."""
    return Track(
        *(np.concatenate([getattr(a, f), getattr(b, f)]) for f in ("vessel", "t", "lat", "lon"))
    )


def test_a_single_teleport_is_removed_and_the_track_goes_on():
    # 0.01° of longitude on the equator is 1.11 km: 1.11 km/min = 36 kn, 1° in a minute = 3,600 kn
    track = east_track([0, 1, 2, 3, 4], [0.0, 0.01, 1.0, 0.03, 0.04])
    assert jump_mask(track, MAX_KN, GAP_S).tolist() == [False, False, True, False, False]


def test_fixes_are_judged_from_the_last_kept_fix_not_the_last_fix():
    # two fixes at the teleport site agree with each other (0 kn) but not with the kept track
    track = east_track([0, 1, 2, 3, 4], [0.0, 0.01, 1.0, 1.0, 0.04])
    assert jump_mask(track, MAX_KN, GAP_S).tolist() == [False, False, True, True, False]


def test_a_fix_after_a_trip_gap_is_kept_however_far():
    track = east_track([0, 1, 2, 63], [0.0, 0.01, 1.0, 5.0])
    assert jump_mask(track, MAX_KN, GAP_S).tolist() == [False, False, True, False]


def test_just_under_the_limit_is_kept_and_just_over_is_not():
    knots_per_deg = np.pi / 180 * 6_371_000 / 60 * 3600 / 1852  # one degree in one minute
    under = east_track([0, 1], [0.0, MAX_KN / knots_per_deg * 0.9999])
    over = east_track([0, 1], [0.0, MAX_KN / knots_per_deg * 1.0001])
    assert jump_mask(under, MAX_KN, GAP_S).tolist() == [False, False]
    assert jump_mask(over, MAX_KN, GAP_S).tolist() == [False, True]


def test_the_first_fix_of_the_next_vessel_is_never_compared_with_this_one():
    a, b = east_track([0, 1], [0.0, 0.01], vessel=1), east_track([0, 1], [9.0, 9.01], vessel=2)
    track = joined(a, b)
    assert not jump_mask(track, MAX_KN, GAP_S).any()


def test_random_tracks_match_the_fix_by_fix_reference():
    rng = np.random.default_rng(7)
    n = 20_000
    vessel = np.sort(rng.integers(0, 40, n))
    t = np.cumsum(rng.exponential(60.0, n)) + 1.0
    lon = np.cumsum(rng.normal(0.0, 0.004, n)) + np.where(rng.random(n) < 0.02, 0.5, 0.0)
    track = Track(vessel, t, np.zeros(n), lon)
    got = jump_mask(track, MAX_KN, GAP_S)
    assert got.sum() > 100
    assert np.array_equal(got, reference(track))


def test_refit_recomputes_gaps_trips_and_speeds_per_vessel():
    a = east_track([0, 1, 90, 91], [0.0, 0.01, 0.02, 0.03], vessel=1)
    b = east_track([0, 2], [0.0, 0.01], vessel=2)
    track = joined(a, b)
    fits = refit(track, GAP_S)
    assert fits["gap_s"].to_pylist() == [None, 60.0, None, 60.0, None, 120.0]
    assert fits["trip_seq"].to_pylist() == [1, 1, 2, 2, 1, 1]
    speeds = fits["implied_kn"].to_pylist()
    assert speeds[0] is None and speeds[4] is None
    assert speeds[1] == pytest.approx(36.024, abs=1e-3)  # 1.112 km in a minute
    assert speeds[3] == pytest.approx(speeds[1]) and speeds[5] == pytest.approx(speeds[1] / 2)
