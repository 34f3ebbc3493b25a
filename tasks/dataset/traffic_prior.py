"""The traffic prior as forecasts read it: the cells around a last fix, and the `lanes` forecast.

A version's `traffic_cells.parquet` (`int_traffic_cells`, training vessels only) holds, per
equal-area cell and course sector, the mean residual over constant velocity at each future step
as a fraction of the CV distance. The `lanes` forecast reads the (2n + 1)² cells of the vessel's
sector around its last fix, weighted by their points and by 1 / (1 + cells away²), shrinks the
mean towards "no residual" by `points / (points + shrink_points)`, and adds it to the vessel's
own CV track. A last fix in no known cell is forecast as constant velocity.
"""

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import polars as pl

from models.geodesy import EARTH_RADIUS_M, from_local_m
from tasks.config import PriorConfig
from tasks.dataset.files import TRAFFIC_CELLS_FILE, fold_cells_file
from tasks.dataset.relative import COG, LAT, LON, SOG, cv_offsets_m, from_frame

OFFSET = 1 << 23  # cell indices fit ±2^23 at a 10 m cell; a key packs x, y and sector
SECTOR_BITS = 7


@dataclass(frozen=True)
class TrafficPrior:
    """The cells of one data version, sorted by key, with the settings that read them."""

    config: PriorConfig
    ref_lat: float
    keys: np.ndarray  # (C,) int64, sorted
    ratios: np.ndarray  # (C, S, 2) residual / CV distance, along and across, per step
    weight: np.ndarray  # (C,) points with a whole future (the curves' support)
    traffic: np.ndarray  # (C,) every point of the cell
    velocity: np.ndarray  # (C, 2) the cell's mean velocity, north and east, m/s

    @property
    def steps(self) -> int:
        """The longest horizon the prior has residuals for (0 for a prior of no cells)."""
        return self.ratios.shape[1]


def load_prior(folder: Path, config: PriorConfig, fold: int | None = None) -> TrafficPrior | None:
    """The prior of a version folder (with `fold`, the one without that fold of training
    vessels), or None for a version prepared without it."""
    path = Path(folder) / (TRAFFIC_CELLS_FILE if fold is None else fold_cells_file(fold))
    if not path.exists():
        return None
    cells = pl.read_parquet(path, glob=False).filter(pl.col("curve_points") > 0)
    ref_lat = float(cells["ref_lat"][0]) if cells.height else 0.0
    keys = cell_keys(cells["cell_x"].to_numpy(), cells["cell_y"].to_numpy(), cells["sector"])
    order = np.argsort(keys, kind="stable")
    steps = len(cells["along_ratio"][0]) if cells.height else 0  # a fold of no cells: none
    along = np.array(cells["along_ratio"].to_list(), dtype=np.float64).reshape(len(keys), steps)
    across = np.array(cells["across_ratio"].to_list(), dtype=np.float64).reshape(len(keys), steps)
    ratios = np.stack([along, across], axis=-1)[order]  # (C, S, 2)
    weight = cells["curve_points"].to_numpy().astype(np.float64)[order]
    traffic = cells["points"].to_numpy().astype(np.float64)[order]
    velocity = cells.select("north_mps", "east_mps").to_numpy().astype(np.float64)[order]
    return TrafficPrior(config, ref_lat, keys[order], ratios, weight, traffic, velocity)


def cell_keys(cell_x: np.ndarray, cell_y: np.ndarray, sector: np.ndarray) -> np.ndarray:
    """One int64 per (cell_x, cell_y, sector)."""
    x = np.asarray(cell_x, dtype=np.int64) + OFFSET
    y = np.asarray(cell_y, dtype=np.int64) + OFFSET
    return ((x << 24) + y) << SECTOR_BITS | np.asarray(sector, dtype=np.int64)


def locate(prior: TrafficPrior, origin: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The cell x, y and course sector of each last state (B, 6), as `int_traffic_cells`."""
    cfg, ref = prior.config, np.radians(prior.ref_lat)
    lat, lon = np.radians(origin[:, LAT]), np.radians(origin[:, LON])
    x = np.floor(EARTH_RADIUS_M * lon * np.cos(ref) / cfg.cell_m).astype(np.int64)
    y = np.floor(EARTH_RADIUS_M * np.sin(lat) / np.cos(ref) / cfg.cell_m).astype(np.int64)
    sector = np.floor(np.mod(origin[:, COG] + 360.0, 360.0) * cfg.sectors / 360.0)
    return x, y, sector.astype(np.int64) % cfg.sectors


def _hits(prior: TrafficPrior, keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rows of `prior` holding `keys`, and which keys it holds."""
    if len(prior.keys) == 0:
        return np.zeros(len(keys), dtype=np.int64), np.zeros(len(keys), dtype=bool)
    at = np.minimum(np.searchsorted(prior.keys, keys), len(prior.keys) - 1)
    return at, prior.keys[at] == keys


@dataclass(frozen=True)
class LaneContext:
    """What the prior says around each last state: shrunk mean residual fractions (B, H, 2),
    the weight of the points read (B,) and their mean velocity north/east (B, 2), m/s."""

    ratios: np.ndarray
    points: np.ndarray
    velocity: np.ndarray


def lane_context(prior: TrafficPrior, origin: np.ndarray, horizon: int) -> LaneContext:
    """The prior's cells of each last state's sector around it, weighted and shrunk; a prior of
    no cells (a cross-fitted fold without traffic) says "no prior here" everywhere."""
    if len(prior.keys) == 0:
        zeros = np.zeros(len(origin))
        return LaneContext(np.zeros((len(origin), horizon, 2)), zeros, np.zeros((len(origin), 2)))
    if horizon > prior.steps:
        raise ValueError(f"the traffic prior has {prior.steps} steps; {horizon} were asked for")
    x, y, sector = locate(prior, origin)
    total = np.zeros(len(origin))
    summed = np.zeros((len(origin), horizon, 2))
    velocity = np.zeros((len(origin), 2))
    reach = prior.config.neighbourhood
    for dx in range(-reach, reach + 1):
        for dy in range(-reach, reach + 1):
            rows, hit = _hits(prior, cell_keys(x + dx, y + dy, sector))
            w = np.where(hit, prior.weight[rows], 0.0) / (1.0 + dx * dx + dy * dy)
            summed += w[:, None, None] * prior.ratios[rows, :horizon]
            velocity += w[:, None] * prior.velocity[rows]
            total += w
    shrink = total / (total + prior.config.shrink_points) if prior.config.shrink_points else 1.0
    inverse = 1.0 / np.maximum(total, 1e-300)
    mean = summed * (inverse * shrink)[:, None, None]
    return LaneContext(mean, total, velocity * inverse[:, None])


def lanes_offsets_m(
    prior: TrafficPrior, origin: np.ndarray, horizon: int, step_s: float
) -> np.ndarray:
    """The `lanes` forecast in metres north/east of each last state (B, H, 2)."""
    origin = np.asarray(origin, dtype=np.float64)
    residual = lane_residual_m(prior, lane_context(prior, origin, horizon), origin, step_s)
    return cv_offsets_m(origin, horizon, step_s) + residual


def lane_residual_m(
    prior: TrafficPrior, context: LaneContext, origin: np.ndarray, step_s: float
) -> np.ndarray:
    """What the lanes add to constant velocity, metres north/east (B, H, 2)."""
    steps = np.arange(1, context.ratios.shape[1] + 1) * step_s
    scale = np.maximum(origin[:, SOG], prior.config.min_speed_mps)[:, None] * steps  # (B, H)
    return from_frame(context.ratios * scale[..., None], origin[:, COG], "course")


def lanes_forecast(
    prior: TrafficPrior, origin: np.ndarray, horizon: int, step_s: float
) -> np.ndarray:
    """The `lanes` forecast as positions (B, H, 2) in degrees."""
    origin = np.asarray(origin, dtype=np.float64)
    offsets = lanes_offsets_m(prior, origin, horizon, step_s)
    lat0, lon0 = origin[:, None, LAT], origin[:, None, LON]
    return np.stack(from_local_m(offsets[..., 0], offsets[..., 1], lat0, lon0), axis=-1)
