"""Resample every trip onto a uniform time grid with shape-preserving cubic Hermite interpolants."""

from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from multiprocessing import get_context

import numpy as np
from scipy.interpolate import CubicHermiteSpline, PchipInterpolator

EARTH_RADIUS_M = 6_371_000.0
KNOT_MPS = 1852.0 / 3600.0
TRACK_COLUMNS = ("lat", "lon", "sog_kn", "cog_deg")
# Below this many points, starting worker processes costs more than it saves.
PARALLEL_MIN_POINTS = 400_000


@dataclass(frozen=True)
class Tracks:
    """Points of many trips, sorted by (trip_id, t); `t_s` in seconds, kinematics per point."""

    trip_id: np.ndarray
    t_s: np.ndarray
    lat: np.ndarray
    lon: np.ndarray
    sog_kn: np.ndarray
    cog_deg: np.ndarray

    def __len__(self) -> int:
        return len(self.trip_id)

    def slice(self, start: int, stop: int) -> "Tracks":
        """The points in [start, stop), as views."""
        return Tracks(*(getattr(self, f)[start:stop] for f in self.__dataclass_fields__))


def trip_bounds(trip_id: np.ndarray) -> np.ndarray:
    """Start offsets of each run of equal ids, with the total length appended."""
    starts = np.flatnonzero(np.diff(trip_id)) + 1
    return np.concatenate(([0], starts, [len(trip_id)])).astype(np.int64)


def kinematic_slopes(lat: np.ndarray, sog_kn: np.ndarray, cog_deg: np.ndarray) -> np.ndarray:
    """dlat/dt and dlon/dt in degrees per second from SOG and COG, shape (n, 2)."""
    v, psi = sog_kn * KNOT_MPS, np.radians(cog_deg)
    dlat = v * np.cos(psi) / EARTH_RADIUS_M
    dlon = v * np.sin(psi) / (EARTH_RADIUS_M * np.cos(np.radians(lat)))
    return np.degrees(np.column_stack([dlat, dlon]))


def _interpolate_one(t: np.ndarray, tracks: Tracks, grid: np.ndarray, method: str) -> np.ndarray:
    """Grid values (len(grid), 4) of lat, lon, SOG, COG for one trip."""
    psi = np.radians(tracks.cog_deg)
    smooth = np.column_stack([tracks.lat, tracks.lon, tracks.sog_kn, np.sin(psi), np.cos(psi)])
    values = PchipInterpolator(t, smooth, axis=0)(grid)  # (G, 5)
    if method == "kinematic":
        slopes = kinematic_slopes(tracks.lat, tracks.sog_kn, tracks.cog_deg)
        values[:, :2] = CubicHermiteSpline(t, smooth[:, :2], slopes, axis=0)(grid)
    cog = np.degrees(np.arctan2(values[:, 3], values[:, 4])) % 360.0
    return np.column_stack([values[:, :3], cog])


def interpolate_tracks(tracks: Tracks, step_s: float, method: str) -> tuple[Tracks, int]:
    """Every trip on a grid from its first report every `step_s`; trips with < 2 times dropped."""
    bounds = trip_bounds(tracks.trip_id)
    starts, stops = bounds[:-1], bounds[1:]
    durations = tracks.t_s[stops - 1] - tracks.t_s[starts]
    usable = (stops - starts >= 2) & (durations > 0)
    sizes = np.where(usable, np.floor(durations / step_s + 1e-9).astype(np.int64) + 1, 0)
    out = np.empty((int(sizes.sum()), 4))
    out_trip, out_t = np.empty(len(out), tracks.trip_id.dtype), np.empty(len(out))
    offset = 0
    for start, stop, size in zip(starts, stops, sizes, strict=True):
        if size == 0:
            continue
        t = tracks.t_s[start:stop] - tracks.t_s[start]
        grid = np.arange(size) * step_s
        out[offset : offset + size] = _interpolate_one(t, tracks.slice(start, stop), grid, method)
        out_trip[offset : offset + size] = tracks.trip_id[start]
        out_t[offset : offset + size] = tracks.t_s[start] + grid
        offset += size
    result = Tracks(out_trip, out_t, out[:, 0], out[:, 1], out[:, 2], out[:, 3])
    return result, int((~usable).sum())


def _balanced_cuts(bounds: np.ndarray, parts: int) -> list[tuple[int, int]]:
    """Split trips into `parts` runs of about equal point counts, never inside a trip."""
    targets = np.linspace(0, bounds[-1], parts + 1)[1:-1]
    cuts = bounds[np.searchsorted(bounds, targets)]
    edges = np.unique(np.concatenate(([0], cuts, [bounds[-1]])))
    return list(zip(edges[:-1], edges[1:], strict=True))


def interpolate_parallel(
    tracks: Tracks, step_s: float, method: str, workers: int
) -> tuple[Tracks, int]:
    """`interpolate_tracks` over `workers` processes, each given whole trips."""
    if workers <= 1 or len(tracks) < PARALLEL_MIN_POINTS:
        return interpolate_tracks(tracks, step_s, method)
    chunks = [tracks.slice(a, b) for a, b in _balanced_cuts(trip_bounds(tracks.trip_id), workers)]
    # spawn, not fork: the flow process runs threads (Prefect, DuckDB) that fork would copy.
    with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn")) as pool:
        parts = list(
            pool.map(interpolate_tracks, chunks, [step_s] * len(chunks), [method] * len(chunks))
        )
    merged = Tracks(
        *(np.concatenate([getattr(p, f) for p, _ in parts]) for f in Tracks.__dataclass_fields__)
    )
    return merged, sum(dropped for _, dropped in parts)
