"""Physics losses against known answers, an independent geodesic, fine integration and the
independent vectors in ../shared/data/physics_vectors.json."""

import json
import math

import numpy as np
import pytest
import torch
from scipy.integrate import solve_ivp

from models.physics import (
    EARTH_RADIUS_M,
    expected_displacements,
    physics_loss,
    physics_targets,
    scaled_residual,
)
from tests.conftest import require_shared

R = EARTH_RADIUS_M
KNOT = 1852 / 3600


class Scaler:
    def __init__(self, lat_range=0.5, lon_range=0.8):
        self.minimum, self.range = (40.0, -74.5), (lat_range, lon_range)


def state(lat=50.0, lon=0.0, v=8.0, cog=30.0, a=0.0, rate=0.0):
    return torch.tensor([[lat, lon, v, cog, a, rate]], dtype=torch.float64)


def metres(dlat, dlon, lat):
    return np.hypot(np.radians(dlat) * R, np.radians(dlon) * R * np.cos(np.radians(lat)))


def test_matches_the_independent_vectors():
    cases = json.loads(require_shared("physics_vectors.json").read_text())["cases"]
    assert len(cases) == 96
    for case in cases:
        s = case["state"]
        got = expected_displacements(
            state(
                s["lat_deg"],
                s["lon_deg"],
                s["sog_mps"],
                s["cog_deg"],
                s["accel_mps2"],
                s["cog_rate_dps"],
            ),
            case["horizon"],
            case["dt_s"],
            case["order"],
            case["earth"] or "small_angle",
            case["kinematics"],
        )[0].numpy()
        assert np.abs(got - np.array(case["expected_dlat_dlon_deg"])).max() < 1e-12, case


def track_from(displacements, start):
    """Positions reached by applying per-step displacements (B, H, 2) from the start (B, 2)."""
    return start.unsqueeze(1) + displacements.cumsum(dim=1)


@pytest.mark.parametrize(
    "order,earth", [(1, "small_angle"), (1, "great_circle"), (2, "small_angle")]
)
@pytest.mark.parametrize("kinematics", ["hold", "propagate"])
def test_a_track_that_follows_the_kinematics_has_zero_residual(order, earth, kinematics):
    scaler = Scaler()
    s = state(40.6, -74.0, 6.0, 75.0, *((0.01, 0.05) if kinematics == "propagate" else (0.0, 0.0)))
    if kinematics == "hold":
        # an independent construction: constant speed and course, steps of v·Δt along ψ
        d, psi, lat0 = 6.0 * 120.0, math.radians(75.0), math.radians(40.6)
        if order == 1 and earth == "small_angle":
            step = torch.tensor(
                [d * math.cos(psi) / R, d * math.sin(psi) / (R * math.cos(lat0))],
                dtype=torch.float64,
            )
        else:
            step = expected_displacements(s, 1, 120.0, order, earth, "hold")[0, 0]
        steps = (
            torch.rad2deg(step).expand(1, 10, 2)
            if order == 1 and earth == "small_angle"
            else step.expand(1, 10, 2)
        )
    else:
        steps = expected_displacements(s, 10, 120.0, order, earth, "propagate")
    positions = track_from(steps, s[:, :2])
    pred = ((positions - torch.tensor(scaler.minimum)) / torch.tensor(scaler.range)).float()
    targets = physics_targets(s, 10, 120.0, order, earth, kinematics, scaler)
    loss = physics_loss(pred, targets)  # what the training loop calls
    residual = scaled_residual(pred, targets).double() * torch.tensor(scaler.range)  # degrees
    residual_m = metres(residual[..., 0].numpy(), residual[..., 1].numpy(), 40.6)
    assert residual_m.max() < 0.01  # metres: float32 scaled positions, nothing else
    assert loss.item() < 1e-12


def nvector_destination(lat, lon, bearing, distance):
    """Destination by n-vector rotation (Gade 2010), independent of the spherical formulas."""
    phi, lmb, theta = map(math.radians, (lat, lon, bearing))
    n = np.array([math.cos(phi) * math.cos(lmb), math.cos(phi) * math.sin(lmb), math.sin(phi)])
    east = np.cross([0.0, 0.0, 1.0], n)
    east /= np.linalg.norm(east)
    north = np.cross(n, east)
    direction = north * math.cos(theta) + east * math.sin(theta)
    delta = distance / R
    m = n * math.cos(delta) + direction * math.sin(delta)
    return math.degrees(math.asin(m[2])), math.degrees(math.atan2(m[1], m[0]))


@pytest.mark.parametrize("lat", [0.0, 50.0, 70.0])
@pytest.mark.parametrize("bearing", [0.0, 45.0, 135.0, 270.0, 359.0])
def test_great_circle_step_agrees_with_an_n_vector_geodesic(lat, bearing):
    v = 20 * KNOT
    got = expected_displacements(state(lat, 10.0, v, bearing), 1, 120.0, 1, "great_circle")[
        0, 0
    ].numpy()
    want_lat, want_lon = nvector_destination(lat, 10.0, bearing, v * 120.0)
    assert metres(got[0] - (want_lat - lat), got[1] - (want_lon - 10.0), lat) < 0.01


def fine_integration(lat, v, psi, a, rate, seconds):
    def f(t, y):
        speed, course = v + a * t, math.radians(psi + rate * t)
        return [speed * math.cos(course) / R, speed * math.sin(course) / (R * math.cos(y[0]))]

    end = solve_ivp(
        f, (0, seconds), [math.radians(lat), 0.0], method="DOP853", rtol=1e-13, atol=1e-16
    ).y[:, -1]
    return math.degrees(end[0]) - lat, math.degrees(end[1])


TURNING = {"lat": 50.0, "v": 8.0, "psi": 30.0, "a": 0.005, "rate": 0.05}


@pytest.mark.parametrize(
    "order,earth,tolerance_m",
    [(1, "small_angle", 1.0), (1, "great_circle", 1.0), (2, "small_angle", 2.0)],
)
def test_one_step_agrees_with_fine_integration_and_converges(order, earth, tolerance_m):
    s = state(TURNING["lat"], 0.0, TURNING["v"], TURNING["psi"], TURNING["a"], TURNING["rate"])
    one_step = []
    for dt in (120.0, 60.0):
        got = expected_displacements(s, 1, dt, order, earth)[0, 0].numpy()
        want = fine_integration(*TURNING.values(), dt)
        one_step.append(metres(got[0] - want[0], got[1] - want[1], 50.0))
    assert one_step[0] < tolerance_m
    assert 6.0 < one_step[0] / one_step[1] < 10.0  # local error O(Δt³): about 8× per halving
    spans = []
    for dt in (120.0, 60.0):  # over a fixed 20 minutes the global error is O(Δt²): about 4×
        got = (
            expected_displacements(s, int(1200 / dt), dt, order, earth, "propagate")[0]
            .sum(0)
            .numpy()
        )
        want = fine_integration(*TURNING.values(), 1200.0)
        spans.append(metres(got[0] - want[0], got[1] - want[1], 50.0))
    assert 3.5 < spans[0] / spans[1] < 5.0


def test_heading_across_north_is_continuous():
    around = [
        expected_displacements(state(cog=c), 1, 120.0, 1, "great_circle")[0, 0]
        for c in (359.0, -1.0, 719.0)
    ]
    assert torch.allclose(around[0], around[1], atol=1e-15) and torch.allclose(
        around[0], around[2], atol=1e-15
    )
    east, west = (
        expected_displacements(state(cog=c, rate=r), 1, 120.0, 1, "small_angle")[0, 0]
        for c, r in ((359.0, 2 / 60), (1.0, -2 / 60))
    )
    assert torch.isclose(east[0], west[0]) and torch.isclose(east[1], -west[1])
    assert east[1] > 0  # 359° turning +2°/min: the midpoint course is 1°, east of north


def test_gradients_reach_the_predictions():
    s = state(40.6, -74.0)
    pred = torch.full((1, 5, 2), 0.5, requires_grad=True)
    loss = physics_loss(pred, physics_targets(s, 5, 120.0, 2, "small_angle", "hold", Scaler()))
    loss.backward()
    assert pred.grad is not None and pred.grad.abs().sum() > 0


def test_the_loss_is_the_mean_squared_residual_length_and_training_uses_it():
    from tasks.config import TrainConfig
    from tasks.runs.objective import losses

    s, scaler = state(40.6, -74.0, 5.0, 200.0, 0.01, -0.1), Scaler()
    targets = physics_targets(s, 5, 120.0, 1, "great_circle", "propagate", scaler)
    pred = torch.rand(1, 5, 2)
    by_hand = scaled_residual(pred, targets).pow(2).sum(dim=-1).mean()
    assert torch.allclose(physics_loss(pred, targets), by_hand, rtol=1e-6)
    model = torch.nn.Identity()  # the "model" returns its input: the loop's physics term is ours
    _, physics, _ = losses(model, pred, pred, targets, 1.0, TrainConfig(loss="mse"))
    assert torch.equal(physics, physics_loss(pred, targets))
