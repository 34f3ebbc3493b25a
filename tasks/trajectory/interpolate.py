"""Resample every trip onto a uniform time grid with shape-preserving cubic Hermite interpolants."""

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from models.geodesy import EARTH_RADIUS_M, KNOT_MPS
from tasks.trajectory.hermite import Knots, grid_intervals, hermite_values, pchip_slopes, secants

TRACK_COLUMNS = ("lat", "lon", "sog_kn", "cog_deg")
PARALLEL_MIN_POINTS = 400_000  # below this, one thread: there is too little to share
CHUNK_POINTS = 100_000  # points interpolated together (whole trips)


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


def _knots(tracks: Tracks, usable: np.ndarray, starts: np.ndarray, stops: np.ndarray) -> Knots:
    """The points of the usable trips, timed from each trip's first point."""
    counts = (stops - starts)[usable]
    first = (np.cumsum(counts) - counts).astype(np.int64)  # empty when no trip is usable
    keep = np.repeat(usable, stops - starts)
    x = tracks.t_s[keep] - np.repeat(tracks.t_s[starts[usable]], counts)
    return Knots(x, first, counts)


def _check_increasing(kept: Tracks, knots: Knots, dx: np.ndarray) -> None:
    repeated = np.flatnonzero(knots.has_next() & (dx <= 0))
    if len(repeated):
        trip = kept.trip_id[repeated[0]]
        raise ValueError(f"trip {trip}: its times must increase strictly ({len(repeated)} do not)")


def interpolate_tracks(tracks: Tracks, step_s: float, method: str) -> tuple[Tracks, int]:
    """Every trip on a grid from its first report every `step_s`; trips with < 2 times dropped.

    Whole trips go in chunks of about `CHUNK_POINTS`, whose arrays stay small enough to reuse
    freed memory rather than map fresh pages (2x faster on 5 M points).
    """
    return _merged([_interpolate_chunk(chunk, step_s, method) for chunk in _chunks(tracks)])


def _chunks(tracks: Tracks) -> list[Tracks]:
    """Runs of whole trips of about `CHUNK_POINTS` points each."""
    parts = -(-len(tracks) // CHUNK_POINTS)
    if parts <= 1:
        return [tracks]
    return [tracks.slice(a, b) for a, b in _balanced_cuts(trip_bounds(tracks.trip_id), parts)]


def _interpolate_chunk(tracks: Tracks, step_s: float, method: str) -> tuple[Tracks, int]:
    bounds = trip_bounds(tracks.trip_id)
    starts, stops = bounds[:-1], bounds[1:]
    durations = tracks.t_s[stops - 1] - tracks.t_s[starts]
    usable = (stops - starts >= 2) & (durations > 0)
    sizes = np.where(usable, np.floor(durations / step_s + 1e-9).astype(np.int64) + 1, 0)
    keep = np.repeat(usable, stops - starts)
    kept = Tracks(*(getattr(tracks, f)[keep] for f in Tracks.__dataclass_fields__))
    knots = _knots(tracks, usable, starts, stops)
    dx = knots.steps()
    _check_increasing(kept, knots, dx)
    smooth = _smooth_columns(kept)  # (n, 5)
    at = grid_intervals(knots, sizes[usable], step_s)  # (G,)
    within = np.arange(len(at)) - np.repeat(np.cumsum(sizes) - sizes, sizes)
    s = within * step_s - knots.x[at]
    mk = secants(knots, smooth, dx)
    out = hermite_values(smooth, mk, pchip_slopes(knots, mk, dx), dx, at, s)  # (G, 5)
    if method == "kinematic":
        slopes = kinematic_slopes(kept.lat, kept.sog_kn, kept.cog_deg)
        out[:, :2] = hermite_values(smooth[:, :2], mk[:, :2], slopes, dx, at, s)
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
    """`interpolate_tracks` on `workers` threads, each given chunks of whole trips: the chunks'
    numpy work releases the GIL, and threads copy no arrays (processes cost more than they saved
    once the interpolation was whole-array)."""
    if workers <= 1 or len(tracks) < PARALLEL_MIN_POINTS:
        return interpolate_tracks(tracks, step_s, method)
    with ThreadPoolExecutor(max_workers=workers) as pool:
        chunks = _chunks(tracks)
        built = list(pool.map(lambda chunk: _interpolate_chunk(chunk, step_s, method), chunks))
    return _merged(built)


def _merged(parts: list[tuple[Tracks, int]]) -> tuple[Tracks, int]:
    fields = Tracks.__dataclass_fields__
    merged = Tracks(*(np.concatenate([getattr(p, f) for p, _ in parts]) for f in fields))
    return merged, sum(dropped for _, dropped in parts)
