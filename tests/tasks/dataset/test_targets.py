"""Target encodings: exact round trips, an untrained residual model is constant velocity,
physics in metres, and statistics from the training split only."""

from pathlib import Path

import numpy as np
import pytest
import torch

from models import architectures
from models.baselines import constant_velocity
from models.geodesy import from_local_m, haversine_m
from models.physics import expected_displacements, physics_loss
from tasks.config import WindowsConfig
from tasks.dataset.encoding import TARGETS, Encoding
from tasks.dataset.relative import cv_positions_deg
from tasks.dataset.scaling import fit_scaler
from tasks.dataset.target_stats import fit_target_stats
from tasks.prepare.windows import SplitArrays, build_windows
from tasks.runs.forecasts import new_model
from tasks.runs.spec import RunSpec

W_IN, STEP_S = 15, 120.0


def windows_near(
    lat0: float, lon0: float, n: int, horizon: int, seed: int = 0, max_speed: float = 12.0
) -> np.ndarray:
    """Raw windows (n, W_in + H, 6) of vessels moving and turning near a point."""
    rng = np.random.default_rng(seed)
    steps = W_IN + horizon
    bearing = rng.uniform(0, 2 * np.pi, (n, 1)) + np.linspace(0, 1.5, steps) * rng.normal(
        size=(n, 1)
    )
    speed = rng.uniform(1.0, max_speed, (n, 1))
    along = (np.arange(steps) - (W_IN - 1)) * speed * STEP_S  # metres from the last input step
    north = along * np.cos(bearing) + rng.uniform(-10_000, 10_000, (n, 1))
    east = along * np.sin(bearing) + rng.uniform(-10_000, 10_000, (n, 1))
    lat, lon = from_local_m(north, east, lat0, lon0)
    cog = np.degrees(bearing) % 360.0
    accel = rng.normal(0, 0.002, (n, steps))
    rate = rng.normal(0, 0.02, (n, steps))
    return np.stack([lat, lon, np.broadcast_to(speed, (n, steps)), cog, accel, rate], axis=-1)


def encoding(
    target: str, raw: np.ndarray, horizon: int, frame: str = "course", rich: bool = True
) -> Encoding:
    """`rich`: step displacements and positions as inputs too; else the issue's 7 features."""
    starts = {horizon: np.arange(len(raw)) * (W_IN + horizon)}
    flat = raw.reshape(-1, 6)
    stats = fit_target_stats(flat, starts, W_IN, STEP_S)
    scaler = fit_scaler(flat)
    return Encoding(target, horizon, W_IN, STEP_S, scaler, stats, frame, rich, rich)


@pytest.mark.parametrize("lat0", [-85.0, -60.0, 0.0, 40.6, 60.0, 85.0])
@pytest.mark.parametrize("frame", ["north_east", "course"])
@pytest.mark.parametrize("target", TARGETS)
def test_every_target_round_trips_to_lat_lon_within_a_centimetre(target, frame, lat0):
    # relative targets also across the antimeridian; absolute (float32 min-max degrees) is
    # exact to a centimetre only while the box is regional, which ±180° is not
    lon0 = 10.0 if target == "absolute" else 179.5
    raw = windows_near(lat0, lon0, 400, 15, max_speed=28.0)  # reaching 50 km
    code = encoding(target, raw, 15, frame)
    origin = np.ascontiguousarray(raw[:, W_IN - 1])
    back = code.to_latlon(code.outputs(raw), origin)  # (B, H, 2) through float32 targets
    true = raw[:, W_IN:, :2]
    far = haversine_m(origin[:, None, 0], origin[:, None, 1], true[..., 0], true[..., 1]).max()
    assert far > 45_000  # the windows do reach ~50 km from their last observed point
    assert haversine_m(back[..., 0], back[..., 1], true[..., 0], true[..., 1]).max() < 0.01


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_the_numpy_constant_velocity_of_the_targets_is_the_torch_baseline(dtype):
    raw = windows_near(60.0, 5.0, 256, 15, seed=5, max_speed=25.0)
    origin = np.ascontiguousarray(raw[:, W_IN - 1]).astype(dtype)
    origin[:4, 3] = [90.0, 270.0, 0.0, 180.0]  # due east and west (the 0/0 limit), north, south
    origin[4, 2] = 0.0  # standing still
    ours = cv_positions_deg(origin, 15, STEP_S)
    theirs = constant_velocity(torch.from_numpy(origin.astype(np.float64)), 15, STEP_S).numpy()
    assert ours.dtype == np.float64  # float32 states too: their rhumb line needs the digits
    assert np.isfinite(ours).all()
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-12)  # degrees: rounding only
    assert np.abs(ours[:, -1] - origin[:, None, :2][:, 0]).max() > 0.1  # it does move


@pytest.mark.parametrize("name", architectures())
@pytest.mark.parametrize(("frame", "rich"), [("north_east", False), ("course", True)])
@pytest.mark.parametrize("outputs", [2, 5])
def test_an_untrained_residual_model_is_constant_velocity(name, frame, rich, outputs):
    from models.gaussian import forecast

    raw = windows_near(29.5, -94.0, 64, 15, seed=3)
    code = encoding("residual", raw, 15, frame, rich)
    assert code.features == (13 if rich else 7)
    torch.manual_seed(0)
    spec = RunSpec(name, "basic", 0, 0.0, 15, 0, target="residual")
    model = new_model(spec, code, outputs, detached_covariance=outputs == 5)
    origin = np.ascontiguousarray(raw[:, W_IN - 1])
    with torch.no_grad():
        mean, _ = forecast(model(torch.from_numpy(code.inputs(raw[:, :W_IN]))), code.gain)
        assert not mean.any()  # a zero head: the mean offset over CV is exactly 0
        out = mean.numpy()
    pred = code.to_latlon(out, origin)  # (B, 15, 2)
    cv = constant_velocity(torch.from_numpy(origin), 15, STEP_S).numpy()
    gap = haversine_m(pred[..., 0], pred[..., 1], cv[..., 0], cv[..., 1])  # (B, 15)
    assert gap.max() < 10.0
    moved = haversine_m(origin[:, None, 0], origin[:, None, 1], cv[..., 0], cv[..., 1])
    assert moved[:, -1].min() > 1_000  # CV itself goes somewhere: not a trivially zero track


@pytest.mark.parametrize("outputs", [2, 5])
def test_an_untrained_residual_model_on_real_windows_is_the_cv_baseline(ny_windows, outputs):
    from models.gaussian import forecast
    from tasks.dataset.baseline_rules import baseline_rules
    from tasks.dataset.window_dataset import WindowDataset
    from tasks.evaluate.scoring import baseline_predictions
    from tasks.runs.run_data import encoding_for

    spec = RunSpec("lstm", "basic", 0, 0.0, 10, 0, target="residual", frame="course")
    code = encoding_for(ny_windows, spec)
    data = WindowDataset(Path(ny_windows.folder), "test", 10, W_IN)
    rows = np.arange(min(len(data), 500))
    x, _, state = data.batch(rows, code)
    model = new_model(spec, code, outputs)  # 5: a Gaussian model, whose mean is the same
    with torch.no_grad():
        mean, _ = forecast(model(x), code.gain)
        pred = code.to_latlon(mean.numpy(), state.numpy())
    validation = WindowDataset(Path(ny_windows.folder), "validation", 10, W_IN)
    cv_rule = baseline_rules(Path(ny_windows.folder))["cv"]
    frame, _, _, _ = baseline_predictions(validation, data, cv_rule, STEP_S)
    cv = frame.head(len(rows) * 10)[["lat", "lon"]].to_numpy().reshape(len(rows), 10, 2)
    assert haversine_m(pred[..., 0], pred[..., 1], cv[..., 0], cv[..., 1]).max() < 10.0


@pytest.mark.parametrize("frame", ["north_east", "course"])
@pytest.mark.parametrize("target", ["offset", "residual"])
@pytest.mark.parametrize(("order", "kinematics"), [(1, "hold"), (2, "hold"), (1, "propagate")])
def test_a_track_that_follows_the_kinematics_has_zero_physics_loss_in_metres(
    target, frame, order, kinematics
):
    raw = windows_near(60.0, 5.0, 50, 10, seed=1)
    code = encoding(target, raw, 10, frame)
    state = torch.from_numpy(np.ascontiguousarray(raw[:, W_IN - 1]))
    degrees = expected_displacements(state, 10, STEP_S, order, "small_angle", kinematics)
    raw[:, W_IN:, :2] = raw[:, W_IN - 1 : W_IN, :2] + degrees.numpy().cumsum(axis=1)
    pred = torch.from_numpy(code.outputs(raw))  # the kinematic track, in loss units
    targets = code.physics_targets(state, order, "small_angle", kinematics)
    assert physics_loss(pred, targets).item() * code.stats.loss_scale_m**2 < 1e-4  # (m)²
    wrong = pred + torch.linspace(0, 1, 10).view(1, 10, 1)  # drifting away from it
    assert physics_loss(wrong, targets).item() > 1e-3


def split_arrays_from(raw: dict[str, np.ndarray], length: int) -> dict[str, SplitArrays]:
    out = {}
    for split, block in raw.items():
        flat = block.reshape(-1, 6)
        n = len(block)
        offsets = np.arange(n, dtype=np.int64) * length
        out[split] = SplitArrays(flat, np.arange(n), offsets, np.full(n, length, dtype=np.int64))
    return out


def test_scaler_and_target_statistics_come_from_the_training_split_only():
    length, config = W_IN + 15, WindowsConfig(horizons=[5, 15])
    raw = {s: windows_near(48.0, -123.0, 30, 15, seed=i) for i, s in enumerate(SPLITS)}
    scaler, stats, _ = build_windows(split_arrays_from(raw, length), config, STEP_S)
    changed = dict(raw)
    for split in ("validation", "test"):
        changed[split] = raw[split] * 1.01 + 0.3  # other positions, speeds and courses
    again = build_windows(split_arrays_from(changed, length), config, STEP_S)
    assert (again[0], again[1]) == (scaler, stats)
    changed["train"] = raw["train"] * 1.01
    other = build_windows(split_arrays_from(changed, length), config, STEP_S)
    assert other[0] != scaler and other[1] != stats
    assert set(stats.output_scale_m) == {"offset-h5", "offset-h15", "residual-h5", "residual-h15"}


SPLITS = ("train", "validation", "test")
