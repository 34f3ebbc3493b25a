"""Resample every trip onto a uniform time grid with shape-preserving cubic Hermite interpolants."""

from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from multiprocessing import get_context

import numpy as np
from scipy.interpolate import CubicHermiteSpline, PchipInterpolator

from models.geodesy import EARTH_RADIUS_M, KNOT_MPS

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


def _smooth_columns(tracks: Tracks) -> np.ndarray:
    """lat, lon, SOG and the COG unit vector (sin, cos), shape (n, 5)."""
    psi = np.radians(tracks.cog_deg)
    return np.column_stack([tracks.lat, tracks.lon, tracks.sog_kn, np.sin(psi), np.cos(psi)])


def interpolate_tracks(tracks: Tracks, step_s: float, method: str) -> tuple[Tracks, int]:
    """Every trip on a grid from its first report every `step_s`; trips with < 2 times dropped."""
    bounds = trip_bounds(tracks.trip_id)
    starts, stops = bounds[:-1], bounds[1:]
    durations = tracks.t_s[stops - 1] - tracks.t_s[starts]
    usable = (stops - starts >= 2) & (durations > 0)
    sizes = np.where(usable, np.floor(durations / step_s + 1e-9).astype(np.int64) + 1, 0)
    smooth = _smooth_columns(tracks)  # (n, 5)
    kinematic = method == "kinematic"
    slopes = kinematic_slopes(tracks.lat, tracks.sog_kn, tracks.cog_deg) if kinematic else None
    grid = np.arange(int(sizes.max(initial=0))) * step_s
    out = np.empty((int(sizes.sum()), 5))  # (G, 5)
    offsets = np.concatenate(([0], np.cumsum(sizes)))
    for i in np.flatnonzero(sizes):
        a, b, o, size = starts[i], stops[i], offsets[i], sizes[i]
        t = tracks.t_s[a:b] - tracks.t_s[a]
        out[o : o + size] = PchipInterpolator(t, smooth[a:b], axis=0)(grid[:size])
        if slopes is not None:
            hermite = CubicHermiteSpline(t, smooth[a:b, :2], slopes[a:b], axis=0)
            out[o : o + size, :2] = hermite(grid[:size])
    within = np.arange(len(out)) - np.repeat(offsets[:-1], sizes)
    cog = np.degrees(np.arctan2(out[:, 3], out[:, 4])) % 360.0
    result = Tracks(
        np.repeat(tracks.trip_id[starts], sizes),
        np.repeat(tracks.t_s[starts], sizes) + within * step_s,
        out[:, 0],
        out[:, 1],
        out[:, 2],
        cog,
    )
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
