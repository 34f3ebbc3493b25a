"""Vessel point thresholds and trip gaps on hand-written rows."""

from tasks.cleaning import sql_stages
from tasks.config import CleanConfig
from tests.rows import clean, row


def build(con, rows, **overrides):
    clean(con, rows, **overrides)
    return sql_stages.build_trips(con, CleanConfig(**({"ship_types": "all"} | overrides)))


def test_vessel_with_299_points_is_kept_out_300_kept_in(con):
    rows = [row(mmsi=366000001, minutes=i) for i in range(299)]
    rows += [row(mmsi=366000002, minutes=i) for i in range(300)]
    tracks, trips = build(con, rows)
    assert con.execute("select mmsi, n_points from int_tracks").fetchall() == [(366000002, 300)]
    assert tracks.removed == {"short_track": 299}
    assert trips.rows_out == 300


def test_gap_of_exactly_60_minutes_stays_in_the_trip(con):
    rows = [row(minutes=0), row(minutes=60), row(minutes=120 + 1 / 60), row(minutes=121)]
    build(con, rows, min_points=1)
    got = con.execute("select trip_seq, gap_s from int_trips order by ts").fetchall()
    assert got == [(1, None), (1, 3600.0), (2, None), (2, 59.0)]


def test_trip_table_summarises_each_trip(con):
    rows = [row(minutes=m) for m in (0, 10, 20, 200, 210)]
    build(con, rows, min_points=1)
    trips = con.execute("select trip_id, n_points, max_gap_s from fct_trips order by 1").fetchall()
    assert trips == [(366999618000001, 3, 600.0), (366999618000002, 2, 600.0)]
