"""Position jumps: fixes whose implied speed from the previous kept fix exceeds the limit."""

from dataclasses import dataclass

import duckdb
import numpy as np
import pyarrow as pa

from models.geodesy import KNOTS_PER_MPS, haversine_m
from tasks import warehouse

CHUNK = 256  # fixes compared with one anchor at a time while a jump lasts


@dataclass(frozen=True)
class Track:
    """Clean fixes of several vessels, sorted by vessel then time (seconds since the epoch)."""

    vessel: np.ndarray
    t: np.ndarray
    lat: np.ndarray
    lon: np.ndarray

    def speed_kn(self, a: np.ndarray | int, b: np.ndarray) -> np.ndarray:
        """Implied speed in knots from fix(es) `a` to fixes `b` (great circle over elapsed time)."""
        dist = haversine_m(self.lat[a], self.lon[a], self.lat[b], self.lon[b])
        return dist / (self.t[b] - self.t[a]) * KNOTS_PER_MPS


def _vessel_ends(vessel: np.ndarray) -> np.ndarray:
    """For each fix, the index one past the last fix of its vessel."""
    change = np.flatnonzero(vessel[1:] != vessel[:-1]) + 1
    ends = np.append(change, len(vessel))
    return ends[np.searchsorted(ends, np.arange(len(vessel)), side="right")]


def _first_plausible(track: Track, anchor: int, start: int, end: int, limits: tuple) -> int:
    """Index of the first fix in [start, end) plausible from `anchor` (`end` when none is)."""
    max_kn, gap_s = limits
    for lo in range(start, end, CHUNK):
        b = np.arange(lo, min(lo + CHUNK, end))
        ok = (track.t[b] - track.t[anchor] > gap_s) | (track.speed_kn(anchor, b) <= max_kn)
        if ok.any():
            return int(b[np.argmax(ok)])
    return end


def jump_mask(track: Track, max_kn: float, gap_s: float) -> np.ndarray:
    """True for each fix faster than `max_kn` from the previous kept fix of its vessel.

    The previous kept fix is only compared within `gap_s`: a fix after a longer silence starts a
    trip and is kept. Consecutive plausible steps are checked at once; only while a jump lasts
    are later fixes compared with the fix before it, one chunk at a time.
    """
    n = len(track.t)
    jump = np.zeros(n, dtype=bool)
    if n < 2:
        return jump
    steps = np.arange(1, n)
    same = track.vessel[1:] == track.vessel[:-1]
    fast = (track.t[steps] - track.t[steps - 1] <= gap_s) & (
        track.speed_kn(steps - 1, steps) > max_kn
    )
    suspect = np.append(False, same & fast)
    ends = _vessel_ends(track.vessel)
    starts = np.flatnonzero(suspect)
    i = 0
    while i < len(starts):
        first = int(starts[i])
        kept = _first_plausible(track, first - 1, first, int(ends[first]), (max_kn, gap_s))
        jump[first:kept] = True
        i = int(np.searchsorted(starts, kept, side="right"))
    return jump


def _nullable(values: np.ndarray, valid: np.ndarray) -> pa.Array:
    return pa.array(np.where(valid, values, 0.0), mask=~valid)


def refit(track: Track, gap_s: float) -> dict[str, pa.Array]:
    """Gap (s), trip number and implied speed (kn) of each fix from the fix before, per vessel."""
    n = len(track.t)
    steps = np.arange(1, n)
    gap = np.append(np.inf, np.diff(track.t))[:n]
    joined = np.append(False, track.vessel[1:] == track.vessel[:-1]) & (gap <= gap_s)
    with np.errstate(divide="ignore", invalid="ignore"):
        speed = np.append(np.nan, track.speed_kn(steps - 1, steps))[:n]
    trips = np.cumsum(~joined)
    first = np.append(True, track.vessel[1:] != track.vessel[:-1])[:n]
    before = np.maximum.accumulate(np.where(first, trips - 1, 0))
    return {
        "gap_s": _nullable(gap, joined),
        "trip_seq": pa.array((trips - before).astype(np.int32)),
        "implied_kn": _nullable(speed, joined),
    }


def _track(rows: pa.Table) -> Track:
    seconds = rows["ts"].cast(pa.int64()).to_numpy() / 1e6
    column = {name: rows[name].to_numpy() for name in ("mmsi", "lat", "lon")}
    return Track(column["mmsi"], seconds, column["lat"], column["lon"])


def remove_jumps(con: duckdb.DuckDBPyConnection, params: dict) -> int:
    """Delete jumps from `int_positions_clean` and redo the gaps, trips and speeds after them."""
    rows = warehouse.run_query(con, "int_jump_candidates", params)
    track = _track(rows)
    jump = jump_mask(track, params["max_sog_kn"], params["trip_gap_s"])
    if not jump.any():
        return 0
    hit = np.isin(track.vessel, np.unique(track.vessel[jump]))
    keep = pa.array(np.flatnonzero(hit & ~jump))
    kept = rows.select(["mmsi", "ts"]).take(keep)
    fits = pa.table(
        {
            "mmsi": kept["mmsi"],
            "ts": kept["ts"],
            **refit(_track(rows.take(keep)), params["trip_gap_s"]),
        }
    )
    lost = rows.select(["mmsi", "ts"]).filter(pa.array(jump))
    con.register("jump_lost", lost)
    con.register("jump_fits", fits)
    try:
        warehouse.execute(con, "int_positions_clean_delete_lost")
        warehouse.execute(con, "int_positions_clean_update_fits")
    finally:
        con.unregister("jump_lost")
        con.unregister("jump_fits")
    return len(lost)
