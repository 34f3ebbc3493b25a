"""Prediction regions: a Gaussian per window and step in the course frame, calibrated on validation.

Every forecaster gets one. A `gaussian` model predicts its own covariance; a point model or a
baseline gets the per-step covariance of its validation errors, each window's scaled by its speed
(errors grow with the distance run). Split-conformal calibration then finds, per step and level,
the radius r such that the ellipse {δ : δᵀ Σ⁻¹ δ ≤ r²} holds that share of validation positions;
its semi-axes are r times the square roots of Σ's eigenvalues.
"""

import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import polars as pl
from numpy.typing import ArrayLike

from tasks.dataset.relative import COG, SOG, local_m, to_frame

LEVELS = (0.5, 0.9)
SPEED_FLOOR_MPS = 1.0  # a moored vessel's errors are scaled as if it made 1 m/s
REGIONS_FILE = "regions.json"
REGION_COLUMNS = ("sd_along_m", "sd_across_m", "corr", "course_deg", "r50", "r90")
ELLIPSE_COLUMNS = ("major_m", "minor_m", "bearing_deg")


@dataclass(frozen=True)
class Regions:
    """A run's calibration: per step the conformal radii and, for a forecaster without its own
    covariance, the (sd along, sd across, corr) of its errors per metre of speed × step time."""

    r50: tuple[float, ...]
    r90: tuple[float, ...]
    shape: tuple[tuple[float, float, float], ...] | None = None

    def write(self, folder: Path) -> None:
        """Store as `regions.json` in a run folder."""
        (Path(folder) / REGIONS_FILE).write_text(json.dumps(asdict(self), indent=1))


def load_regions(folder: Path) -> Regions | None:
    """A run folder's calibration; None for a run from before regions."""
    path = Path(folder) / REGIONS_FILE
    if not path.exists():
        return None
    stored = json.loads(path.read_text())
    shape = stored["shape"]
    return Regions(
        tuple(stored["r50"]),
        tuple(stored["r90"]),
        None if shape is None else tuple(map(tuple, shape)),
    )


def course_errors_m(pred: np.ndarray, true: np.ndarray, state: np.ndarray) -> np.ndarray:
    """Truth minus prediction (B, H, 2) in metres along / across the last course, of lat/lon
    degrees (B, H, 2) and the raw last states (B, 6)."""
    delta = local_m(true, state) - local_m(pred, state)  # (B, H, 2) north/east
    return to_frame(delta, state[:, COG], "course")


def speed_scale_m(state: np.ndarray, step_s: float) -> np.ndarray:
    """Metres per step at the last speed, floored (B,): the unit of an empirical shape."""
    return np.maximum(state[:, SOG], SPEED_FLOOR_MPS) * step_s


def gaussian_parts(covariance: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Standard deviations along and across and their correlation of Σ (..., 2, 2)."""
    sd_along = np.sqrt(covariance[..., 0, 0])
    sd_across = np.sqrt(covariance[..., 1, 1])
    corr = np.clip(covariance[..., 0, 1] / (sd_along * sd_across), -0.999999, 0.999999)
    return sd_along, sd_across, corr


def to_course_covariance(covariance: np.ndarray, cog_deg: np.ndarray, frame: str) -> np.ndarray:
    """Σ (B, H, 2, 2) of outputs in `frame` as Σ in the course frame (R Σ Rᵀ)."""
    if frame == "course":
        return covariance
    psi = np.radians(cog_deg)[:, None]  # (B, 1)
    cos, sin = np.cos(psi), np.sin(psi)
    rotation = np.stack([np.stack([cos, sin], -1), np.stack([-sin, cos], -1)], -2)  # (B, 1, 2, 2)
    return rotation @ covariance @ np.swapaxes(rotation, -1, -2)


def mahalanobis2(errors: np.ndarray, sd_along, sd_across, corr) -> np.ndarray:  # noqa: ANN001
    """δᵀ Σ⁻¹ δ (B, H) of course-frame errors (B, H, 2) under (sd along, sd across, corr)."""
    za, zc = errors[..., 0] / sd_along, errors[..., 1] / sd_across
    return (za**2 - 2 * corr * za * zc + zc**2) / (1 - corr**2)


def empirical_shape(
    errors: np.ndarray, scale: np.ndarray
) -> tuple[tuple[float, float, float], ...]:
    """Per step (sd along, sd across, corr) of errors (N, H, 2) per unit of `scale` (N,), about
    zero: the region stays centred on the forecast."""
    unit = errors / scale[:, None, None]
    second = np.einsum("nhi,nhj->hij", unit, unit) / max(len(unit), 1)  # (H, 2, 2)
    second = second + np.eye(2) * 1e-9  # a step with no spread stays invertible
    return tuple(zip(*(part.tolist() for part in gaussian_parts(second)), strict=True))


def shaped(shape: tuple, scale: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """An empirical shape times each window's scale: (sd along, sd across, corr), each (B, H)."""
    parts = np.asarray(shape)  # (H, 3)
    corr = np.broadcast_to(parts[:, 2], (len(scale), len(parts)))
    return parts[:, 0] * scale[:, None], parts[:, 1] * scale[:, None], corr


def conformal_radius(d2: np.ndarray, level: float) -> float:
    """Split conformal: the square root of the ⌈(n + 1) level⌉-th smallest d² (inf for few n)."""
    n = len(d2)
    rank = math.ceil((n + 1) * level)
    return math.inf if rank > n else float(np.sqrt(np.partition(d2, rank - 1)[rank - 1]))


def calibrate(errors: np.ndarray, parts: tuple, shape: tuple | None = None) -> Regions:
    """Regions whose per-step ellipses hold 50 % and 90 % of the validation errors (N, H, 2)."""
    d2 = mahalanobis2(errors, *parts)  # (N, H)
    radii = {
        level: tuple(conformal_radius(d2[:, step], level) for step in range(d2.shape[1]))
        for level in LEVELS
    }
    return Regions(radii[0.5], radii[0.9], shape)


def region_columns(parts: tuple, state: np.ndarray, regions: Regions) -> dict[str, np.ndarray]:
    """The region columns of a predictions frame, each (B × H,), window-major like its rows."""
    sd_along, sd_across, corr = (np.broadcast_to(p, parts[0].shape) for p in parts)
    steps = sd_along.shape[1]
    return {
        "sd_along_m": sd_along.ravel(),
        "sd_across_m": sd_across.ravel(),
        "corr": corr.ravel(),
        "course_deg": np.repeat(state[:, COG], steps),
        "r50": np.tile(np.asarray(regions.r50[:steps]), len(state)),
        "r90": np.tile(np.asarray(regions.r90[:steps]), len(state)),
    }


def ellipse_outline(
    east_m: ArrayLike,
    north_m: ArrayLike,
    major_m: ArrayLike,
    minor_m: ArrayLike,
    bearing_deg: ArrayLike,
    n: int = 48,
) -> np.ndarray:
    """Ellipses' closed outlines [..., n + 1, 2] of (east, north) metres from centres, semi-axes
    and the major axis's bearing (degrees clockwise from north), each argument broadcast."""
    t = np.linspace(0.0, 2 * np.pi, n + 1)
    e, no, a, m, b = (
        np.asarray(v, dtype=np.float64)[..., None]
        for v in (east_m, north_m, major_m, minor_m, bearing_deg)
    )
    b = np.radians(b)
    along, across = a * np.cos(t), m * np.sin(t)  # [..., n + 1]
    east = e + along * np.sin(b) + across * np.cos(b)
    north = no + along * np.cos(b) - across * np.sin(b)
    return np.stack([east, north], axis=-1)


def ellipse_axes(frame: pl.DataFrame, level: str = "r90") -> pl.DataFrame:
    """Each row's ellipse at a level: semi-major and semi-minor axes (m) and the major axis's
    bearing (degrees clockwise from north), from its region columns."""
    sa, sc, rho = (frame[c].to_numpy() for c in ("sd_along_m", "sd_across_m", "corr"))
    cov_ac = rho * sa * sc
    half_sum, half_diff = (sa**2 + sc**2) / 2, (sa**2 - sc**2) / 2
    root = np.sqrt(half_diff**2 + cov_ac**2)
    radius = frame[level].to_numpy()
    angle = 0.5 * np.degrees(np.arctan2(2 * cov_ac, sa**2 - sc**2))  # from along to starboard
    return pl.DataFrame(
        {
            "major_m": radius * np.sqrt(half_sum + root),
            "minor_m": radius * np.sqrt(np.maximum(half_sum - root, 0.0)),
            "bearing_deg": (frame["course_deg"].to_numpy() + angle) % 180.0,
        }
    )
