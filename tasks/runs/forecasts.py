"""A trained model's forecasts of a split: lat/lon means, course-frame Gaussians, regions."""

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
import polars as pl
import torch

from models import build_model
from models.ensemble import MEMBERS, SeedMean, member_count
from models.gaussian import GAUSSIAN_OUTPUTS, CovarianceFromDetached, covariance, forecast
from models.geodesy import haversine_m
from models.registry import ModelShape, offset_by_inputs, zero_head
from tasks.dataset.context import context_width
from tasks.dataset.encoding import Encoding
from tasks.dataset.relative import COG
from tasks.dataset.window_dataset import WindowDataset
from tasks.runs.folder import RunFolder
from tasks.runs.regions import (
    Regions,
    calibrate,
    course_errors_m,
    empirical_shape,
    gaussian_parts,
    region_columns,
    shaped,
    speed_scale_m,
    to_course_covariance,
)
from tasks.runs.run_data import RunSplit
from tasks.runs.spec import RunSpec


def new_model(
    spec: RunSpec, encoding: Encoding, outputs: int = 2, detached_covariance: bool = False
) -> torch.nn.Module:
    """The untrained model of a spec (`outputs` per step: 2 a point, 5 a Gaussian, whose
    covariance reads the body's features detached if asked); a `residual` model starts at zero:
    its mean is constant velocity, or with the lanes context the `lanes` forecast its context
    inputs carry (the model learns what the prior gets wrong)."""
    shape = ModelShape(encoding.input_steps, spec.model_horizon, encoding.features, outputs)
    model = build_model(spec.architecture, spec.size, shape)
    model = zero_head(model) if spec.target == "residual" else model
    if spec.residual_over == "lanes":  # a zero output is the lanes forecast, not CV
        if spec.target != "residual" or spec.context == "none":
            raise ValueError(f"residual_over 'lanes' needs residual targets and a context: {spec}")
        first = encoding.features - context_width(spec.context, spec.model_horizon)
        model = offset_by_inputs(model, first, spec.model_horizon)
    if detached_covariance and outputs == GAUSSIAN_OUTPUTS:
        model.head = CovarianceFromDetached(model.head, spec.model_horizon)
    return model


def load_model(spec: RunSpec, encoding: Encoding, folder: RunFolder) -> torch.nn.Module:
    """A run folder's trained model, point or Gaussian as its weights say, or an ensemble's
    mean of its members' models."""
    state = torch.load(folder.model_file, weights_only=True)
    members = member_count(state)
    head = f"{MEMBERS}0.head.bias" if members else "head.bias"
    outputs = state[head].numel() // spec.model_horizon
    if members:
        model = SeedMean([new_model(spec, encoding, outputs) for _ in range(members)])
    else:
        model = new_model(spec, encoding, outputs)
    model.load_state_dict(state)
    return model


@dataclass(frozen=True)
class Forecasts:
    """One batch's forecasts: lat/lon degrees (B, H, 2), last states (B, 6), course-frame Σ in
    metres (B, H, 2, 2) of a Gaussian model (None for a point)."""

    pred: np.ndarray
    true: np.ndarray
    state: np.ndarray
    rows: np.ndarray
    covariance_m: np.ndarray | None


def split_forecasts(
    model: torch.nn.Module, split: RunSplit, encoding: Encoding, device: str, horizon: int
) -> Iterator[Forecasts]:
    """The model's forecasts of every window of a split at `horizon` steps, in batches."""
    model.eval()
    for start in range(0, len(split.rows), 1024):
        rows = split.rows[start : start + 1024]
        x, y, state = split.data.batch(rows, encoding)
        with torch.no_grad():
            mean, chol = forecast(model(x.to(device)), encoding.gain)
        state = state.numpy()
        units = mean[:, :horizon].cpu().numpy()
        chol = None if chol is None else chol[:, :horizon]
        yield Forecasts(
            encoding.to_latlon(units, state),
            encoding.to_latlon(y[:, :horizon].numpy(), state),
            state,
            rows,
            course_covariance_m(chol, encoding, state),
        )


def course_covariance_m(
    chol: torch.Tensor | None, encoding: Encoding, state: np.ndarray
) -> np.ndarray | None:
    """A Gaussian model's Σ (B, H, 2, 2) in metres in the course frame, of its Cholesky factors
    (B, H, 3) in loss units; None for a point model."""
    if chol is None:
        return None
    sigma = covariance(chol.double()).cpu().numpy() * encoding.stats.loss_scale_m**2
    return to_course_covariance(sigma, state[:, COG], encoding.frame)


def region_parts(
    covariance_m: np.ndarray | None, state: np.ndarray, shape: tuple | None, step_s: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(sd along, sd across, corr) (B, H) of a Gaussian's Σ, or of a calibrated shape."""
    if covariance_m is not None:
        return gaussian_parts(covariance_m)
    return shaped(shape, speed_scale_m(state, step_s))


def _parts(batch: Forecasts, shape: tuple | None, step_s: float) -> tuple:
    return region_parts(batch.covariance_m, batch.state, shape, step_s)


def fit_regions(batches: list[Forecasts], step_s: float) -> Regions:
    """Calibrate regions on validation forecasts: the model's Gaussians, or (a point model) the
    speed-scaled covariance of its errors."""
    errors = np.concatenate([course_errors_m(b.pred, b.true, b.state) for b in batches])
    states = np.concatenate([b.state for b in batches])
    shape = None
    if batches[0].covariance_m is None:
        shape = empirical_shape(errors, speed_scale_m(states, step_s))
    parts = [_parts(b, shape, step_s) for b in batches]
    joined = tuple(np.concatenate([p[i] for p in parts]) for i in range(3))
    return calibrate(errors, joined, shape)


def predictions_frame(
    batches: Iterator[Forecasts], data: WindowDataset, regions: Regions, step_s: float
) -> pl.DataFrame:
    """Predicted and observed lat/lon (degrees) and the region of every window and step."""
    frames = []
    for batch in batches:
        steps = batch.pred.shape[1]
        columns = {
            "window_id": np.repeat(data.window_ids(batch.rows), steps),
            "step": np.tile(np.arange(1, steps + 1, dtype=np.int32), len(batch.rows)),
            "lat": batch.pred[..., 0].ravel(),
            "lon": batch.pred[..., 1].ravel(),
            "lat_true": batch.true[..., 0].ravel(),
            "lon_true": batch.true[..., 1].ravel(),
        }
        parts = _parts(batch, regions.shape, step_s)
        frames.append(pl.DataFrame(columns | region_columns(parts, batch.state, regions)))
    return pl.concat(frames)


def validation_vessels(batches: list[Forecasts], data: WindowDataset) -> pl.DataFrame:
    """Each validation vessel's windows and summed window ADE (m): what the choice of the
    verdict compares (`fct_verdict_choice`)."""
    pred = np.concatenate([b.pred for b in batches])  # (B, H, 2) degrees
    true = np.concatenate([b.true for b in batches])
    ade = haversine_m(pred[..., 0], pred[..., 1], true[..., 0], true[..., 1]).mean(axis=1)  # (B,)
    mmsi = data.vessels(np.concatenate([b.rows for b in batches]))
    frame = pl.DataFrame({"mmsi": mmsi.astype(np.int64), "ade_m": ade})
    summed = frame.group_by("mmsi").agg(pl.len().alias("windows"), pl.col("ade_m").sum())
    return summed.rename({"ade_m": "ade_sum_m"}).sort("mmsi")


def forecast_run(
    model: torch.nn.Module,
    validation: RunSplit,
    test: RunSplit,
    encoding: Encoding,
    device: str,
    horizon: int,
) -> tuple[Regions, pl.DataFrame, pl.DataFrame]:
    """Regions calibrated on validation, the test predictions with them, and each validation
    vessel's ADE."""
    val = list(split_forecasts(model, validation, encoding, device, horizon))
    regions = fit_regions(val, encoding.step_s)
    test_batches = split_forecasts(model, test, encoding, device, horizon)
    predictions = predictions_frame(test_batches, test.data, regions, encoding.step_s)
    return regions, predictions, validation_vessels(val, validation.data)
