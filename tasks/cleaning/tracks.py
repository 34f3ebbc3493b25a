"""The cleaned trips as tracks: what interpolation reads, in prepare and in predict."""

import duckdb
import polars as pl

from tasks import warehouse
from tasks.trajectory.interpolate import Tracks


def read_tracks(con: duckdb.DuckDBPyConnection) -> tuple[Tracks, pl.DataFrame]:
    """Points of `int_trips` sorted by trip and time, and one row of facts per trip."""
    points = pl.from_arrow(warehouse.run_query(con, "int_trip_fixes", {}))
    trips = pl.from_arrow(warehouse.run_query(con, "int_trip_facts", {}))
    arrays = [points[c].to_numpy() for c in ("trip_id", "t_s", "lat", "lon", "sog_kn", "cog_deg")]
    return Tracks(*arrays), trips
