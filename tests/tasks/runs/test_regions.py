"""Prediction regions: split-conformal radii cover what they say, and ellipses are the Gaussian's."""

import numpy as np
import polars as pl
import pytest

from tasks.runs.regions import (
    calibrate,
    conformal_radius,
    course_errors_m,
    ellipse_axes,
    empirical_shape,
    gaussian_parts,
    mahalanobis2,
    shaped,
    to_course_covariance,
)


def _heavy_tailed(rng: np.random.Generator, n: int, steps: int) -> np.ndarray:
    """Errors (n, steps, 2) that grow with the step, t-distributed (a Gaussian shape is wrong)."""
    scale = np.array([3.0, 1.0]) * np.arange(1, steps + 1)[:, None]  # (steps, 2)
    return rng.standard_t(3, size=(n, steps, 2)) * scale


def test_conformal_regions_reach_nominal_coverage_on_exchangeable_data():
    rng = np.random.default_rng(0)
    calibration, test = _heavy_tailed(rng, 4000, 5), _heavy_tailed(rng, 20000, 5)
    ones = np.ones(4000)
    shape = empirical_shape(calibration, ones)  # scale 1: every window alike
    regions = calibrate(calibration, shaped(shape, ones), shape)
    d2 = mahalanobis2(test, *shaped(shape, np.ones(20000)))  # (n, steps)
    for step in range(5):
        assert np.mean(d2[:, step] <= regions.r50[step] ** 2) == pytest.approx(0.5, abs=0.02)
        assert np.mean(d2[:, step] <= regions.r90[step] ** 2) == pytest.approx(0.9, abs=0.015)
    naive = np.mean(d2 <= -2 * np.log(0.5))  # the Gaussian's own 50 % radius: wrong for t tails
    assert naive > 0.6


def test_the_conformal_rank_is_finite_sample_valid():
    d2 = np.arange(1.0, 10.0)  # n = 9: the 90 % rank is ⌈10 × 0.9⌉ = 9, the largest
    assert conformal_radius(d2, 0.9) == pytest.approx(3.0)
    assert conformal_radius(d2, 0.5) == pytest.approx(np.sqrt(5.0))
    assert conformal_radius(np.arange(1.0, 5.0), 0.9) == np.inf  # too few to promise 90 %


def test_course_errors_are_along_and_across_the_last_course():
    state = np.array([[45.0, -60.0, 5.0, 90.0, 0.0, 0.0]])  # heading due east
    pred = np.array([[[45.0, -60.0]]])
    true = np.array([[[45.0 + 100 / 111_195, -60.0]]])  # 100 m north: to port, across = −100
    errors = course_errors_m(pred, true, state)
    assert errors[0, 0] == pytest.approx([0.0, -100.0], abs=0.05)


def test_a_north_east_covariance_turns_into_the_course_frame():
    sigma = np.array([[[[100.0, 0.0], [0.0, 4.0]]]])  # sd 10 m north, 2 m east
    turned = to_course_covariance(sigma, np.array([90.0]), "north_east")  # course due east
    sd_along, sd_across, corr = gaussian_parts(turned)
    assert (sd_along.item(), sd_across.item(), corr.item()) == pytest.approx((2.0, 10.0, 0.0))


def test_ellipse_axes_are_the_scaled_eigenvectors():
    frame = pl.DataFrame(
        {"sd_along_m": [30.0], "sd_across_m": [10.0], "corr": [0.0], "course_deg": [45.0]}
    ).with_columns(pl.lit(2.0).alias("r90"))
    axes = ellipse_axes(frame).row(0, named=True)
    assert axes == pytest.approx({"major_m": 60.0, "minor_m": 20.0, "bearing_deg": 45.0})
