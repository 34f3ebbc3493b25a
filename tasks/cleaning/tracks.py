"""The cleaned trips as tracks: what interpolation reads, in prepare and in predict."""

import duckdb
import polars as pl

from tasks.trajectory.interpolate import Tracks


def read_tracks(con: duckdb.DuckDBPyConnection) -> tuple[Tracks, pl.DataFrame]:
    """Points of `int_trips` sorted by trip and time, and one row of facts per trip."""
    points = pl.from_arrow(
        con.sql(
            "select trip_id, epoch_us(ts) / 1e6 as t_s, lat, lon, sog_kn, cog_deg "
            "from int_trips order by trip_id, ts"
        ).to_arrow_table()
    )
    trips = pl.from_arrow(
        con.sql(
            "select trip_id, any_value(mmsi) as mmsi, bool_or(kinematics_derived) as "
            "kinematics_derived from int_trips group by trip_id"
        ).to_arrow_table()
    )
    arrays = [points[c].to_numpy() for c in ("trip_id", "t_s", "lat", "lon", "sog_kn", "cog_deg")]
    return Tracks(*arrays), trips
