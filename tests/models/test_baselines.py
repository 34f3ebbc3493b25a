"""Dead-reckoning baselines reproduce the motions they assume."""

import math

import numpy as np
import pytest
import torch
from scipy.integrate import solve_ivp

from models.baselines import constant_velocity, ctra
from models.physics import EARTH_RADIUS_M as R


def integrate(lat, lon, v, psi, a, rate, times):
    def f(t, y):
        speed, course = max(v + a * t, 0.0), math.radians(psi + rate * t)
        return [speed * math.cos(course) / R, speed * math.sin(course) / (R * math.cos(y[0]))]

    sol = solve_ivp(
        f,
        (0, times[-1]),
        [math.radians(lat), math.radians(lon)],
        t_eval=times,
        method="DOP853",
        rtol=1e-13,
        atol=1e-16,
    )
    return np.degrees(sol.y.T)  # (H, 2)


def error_m(got, want, lat):
    d = got - want
    return np.hypot(
        np.radians(d[:, 0]) * R, np.radians(d[:, 1]) * R * np.cos(np.radians(lat))
    ).max()


@pytest.mark.parametrize("course", [0.0, 37.0, 90.0, 180.0, 300.0])
def test_constant_velocity_reproduces_a_straight_constant_speed_track(course):
    s = torch.tensor([[60.0, 5.0, 7.0, course, 0.3, 2.0]], dtype=torch.float64)  # a, ψ̇ ignored
    got = constant_velocity(s, 15, 120.0)[0].numpy()
    want = integrate(60.0, 5.0, 7.0, course, 0.0, 0.0, np.arange(1, 16) * 120.0)
    assert error_m(got, want, 60.0) < 1e-3


def test_ctra_reproduces_a_constant_turn_with_acceleration():
    s = torch.tensor([[40.6, -74.0, 4.0, 350.0, 0.002, 0.2]], dtype=torch.float64)
    got = ctra(s, 15, 120.0)[0].numpy()
    want = integrate(40.6, -74.0, 4.0, 350.0, 0.002, 0.2, np.arange(1, 16) * 120.0)
    assert error_m(got, want, 40.6) < 0.01


def test_baselines_share_the_model_output_shape():
    s = torch.tensor([[40.6, -74.0, 4.0, 10.0, 0.0, 0.0]] * 3, dtype=torch.float64)
    assert (
        tuple(constant_velocity(s, 5, 120.0).shape) == (3, 5, 2) == tuple(ctra(s, 5, 120.0).shape)
    )
