"""Acceleration and signed turn rate on hand-made series; each trip's first point dropped."""

import numpy as np
import pytest

from tasks.trajectory.interpolate import Tracks
from tasks.trajectory.kinematics import add_features, wrap180


def test_wrap180_is_half_open_at_minus_180():
    assert list(wrap180(np.array([-180.0, 180.0, 190.0, -190.0, 20.0, 360.0]))) == [
        180.0,
        180.0,
        -170.0,
        170.0,
        20.0,
        0.0,
    ]


def test_features_on_a_hand_made_series():
    knots = np.array([10.0, 12.0, 12.0, 5.0, 5.0])
    cog = np.array([350.0, 356.0, 2.0, 0.0, 10.0])
    trip = np.array([1, 1, 1, 2, 2])
    t = np.array([0.0, 120.0, 240.0, 0.0, 120.0])
    features = add_features(Tracks(trip, t, np.zeros(5), np.zeros(5), knots, cog))
    assert list(features["trip_id"]) == [1, 1, 2]  # first point of each trip dropped
    assert features["sog_mps"] == pytest.approx(
        [12 * 1852 / 3600, 12 * 1852 / 3600, 5 * 1852 / 3600]
    )
    assert features["accel_mps2"] == pytest.approx([2 * 1852 / 3600 / 120, 0.0, 0.0])
    # 356 → 2 is a 6° turn to starboard: positive, not −354
    assert features["cog_rate_dps"] == pytest.approx([6 / 120, 6 / 120, 10 / 120])
