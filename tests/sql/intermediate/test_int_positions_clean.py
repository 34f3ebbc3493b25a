"""The cleaning rules of DESIGN.md §4 (1–6) on hand-written rows, with exact expected rows."""

import pytest

from tests.rows import clean, row


def kept(con) -> list[tuple]:
    return con.execute(
        "select mmsi, ts, lat, sog_kn, cog_deg, heading_deg from int_positions_clean order by all"
    ).fetchall()


@pytest.mark.parametrize(
    ("mmsi", "is_vessel"),
    [
        (366999618, True),  # US ship station
        (201000000, True),  # lowest MID
        (775999999, True),  # highest MID
        (200999999, False),  # MID 200 is not allocated
        (776000000, False),
        (2190066, False),  # base station 00MIDxxxx (DMA writes it without the zeros)
        (21900000, False),  # group call 0MIDxxxxx
        (992111827, False),  # AtoN 99MIDxxxx
        (111219000, False),  # SAR aircraft 111MIDxxx
        (981234567, False),  # craft associated with a parent ship
        (970123456, False),  # SART / MOB / EPIRB
        (123456789, False),  # junk
        (333333333, False),  # repeated digits
        (1234567890, False),  # ten digits
    ],
)
def test_mmsi_classes(con, mmsi, is_vessel):
    counts = clean(con, [row(mmsi=mmsi)])
    assert (counts.rows_out == 1) is is_vessel
    assert counts.removed.get("invalid_mmsi", 0) == (0 if is_vessel else 1)


def test_mmsi_check_can_be_turned_off_for_anonymised_sources(con):
    counts = clean(con, [row(mmsi=42)], validate_mmsi=False)
    assert counts.rows_out == 1


@pytest.mark.parametrize(
    ("values", "reason"),
    [
        ({"lat": 91.0}, "sentinel_lat"),
        ({"lat": -91.5}, "bad_lat"),
        ({"lon": 181.0}, "sentinel_lon"),
        ({"lon": 200.0}, "bad_lon"),
        ({"sog_kn": 102.3}, "sentinel_sog"),
        ({"sog_kn": -1.0}, "bad_sog"),
        ({"sog_kn": None}, "missing_sog"),
        ({"sog_kn": 60.0}, "fast"),
        ({"cog_deg": 360.0}, "sentinel_cog"),
        ({"cog_deg": None}, "missing_cog"),
        ({"cog_deg": 720.0}, "bad_cog"),
        ({"sog_kn": 0.49}, "slow"),
    ],
)
def test_each_rule_removes_and_counts(con, values, reason):
    counts = clean(con, [row(**values), row(minutes=1)])
    assert counts.rows_out == 1
    assert counts.removed == {reason: 1, "duplicate": 0, "jump": 0}


def test_sog_half_knot_is_kept(con):
    counts = clean(con, [row(sog_kn=0.5)])
    assert counts.rows_out == 1


def test_heading_511_becomes_null_and_the_row_stays(con):
    clean(con, [row(heading_deg=511.0)])
    assert kept(con)[0][5] is None


def test_negative_cog_wraps_into_range(con):
    clean(con, [row(cog_deg=-60.6), row(minutes=1, cog_deg=-204.8), row(minutes=2, cog_deg=0.0)])
    cogs = [r[4] for r in kept(con)]
    assert cogs == pytest.approx([299.4, 155.2, 0.0])


def test_cog_360_is_null_when_kinematics_are_not_required(con):
    counts = clean(con, [row(cog_deg=360.0)], require_kinematics=False)
    assert counts.rows_out == 1
    assert kept(con)[0][4] is None


def test_duplicates_keep_one_row_whatever_the_input_order(con):
    a, b = row(lat=40.1, source_file="b.csv"), row(lat=40.2, source_file="a.csv")
    clean(con, [a, b])
    first = kept(con)
    clean(con, [b, a])
    assert kept(con) == first
    assert first[0][2] == 40.1  # the lower latitude wins: the kept columns order the copies


def test_copies_from_two_files_are_one_row_without_the_file_names(con):
    a, b = row(source="noaa", source_file="b.csv"), row(source="dma", source_file="a.csv")
    counts = clean(con, [a, b])
    assert counts.rows_out == 1
    assert counts.removed["duplicate"] == 1
    columns = {c[0] for c in con.execute("describe int_positions_clean").fetchall()}
    assert not columns & {"source", "source_file"}  # projected away before the sort


def test_region_time_and_ship_type_filters(con):
    from datetime import datetime

    rows = [
        row(lon=-130.0),
        row(minutes=1, ts=datetime(2019, 1, 1)),
        row(minutes=2, ship_type=30),
        row(minutes=3, ship_type=None),
        row(minutes=4, ship_type=80),
    ]
    counts = clean(
        con,
        rows,
        ship_types=["cargo", "tanker"],
        region={"lon_min": -80, "lon_max": -70, "lat_min": 40, "lat_max": 41},
        time_start=datetime(2020, 1, 1),
    )
    assert counts.rows_out == 1
    assert counts.removed == {
        "out_of_region": 1,
        "out_of_time_range": 1,
        "ship_type": 2,
        "duplicate": 0,
        "jump": 0,
    }


def test_counts_add_up(con):
    rows = [row(minutes=i, sog_kn=0.1 if i % 3 == 0 else 5.0) for i in range(30)]
    rows += [row(minutes=5), row(mmsi=5)]
    counts = clean(con, rows)
    assert counts.rows_in == 32
    assert counts.rows_in == counts.rows_out + sum(counts.removed.values())
    assert counts.removed == {"slow": 10, "duplicate": 1, "invalid_mmsi": 1, "jump": 0}


def test_a_region_with_no_data_stops_naming_the_setting(con):
    from tasks.warehouse import StageError

    with pytest.raises(StageError, match=r"clean\.region removed 2 rows"):
        clean(
            con,
            [row(), row(minutes=1)],
            region={"lon_min": 10, "lon_max": 11, "lat_min": 50, "lat_max": 51},
        )


def test_teleports_are_removed_counted_and_the_trips_after_them_redone(con):
    track = [row(minutes=m, lon=-74.0 + 0.01 * m) for m in (0, 1, 2)]  # 27 kn east
    track += [row(minutes=30, lon=-73.0), row(minutes=31, lon=-73.0)]  # 44 km away, twice
    track += [row(minutes=92, lon=-73.96)]  # 90 min after the last kept fix: a new trip
    other = [row(mmsi=366000001, minutes=m, lat=41.0 + 0.01 * m) for m in (0, 1)]
    counts = clean(con, track + other)
    assert counts.removed["jump"] == 2 and counts.rows_out == 6
    got = con.execute(
        "select minute(ts), trip_seq, gap_s, round(implied_kn) from int_positions_clean "
        "where mmsi = 366999618 order by ts"
    ).fetchall()
    assert got == [(0, 1, None, None), (1, 1, 60.0, 27.0), (2, 1, 60.0, 27.0), (32, 2, None, None)]
    recorded = con.execute(
        "select rows_removed from quality_counts where stage = 'int_positions_clean' "
        "and reason = 'jump'"
    ).fetchall()
    assert recorded == [(2,)]


def test_a_track_without_jumps_keeps_every_fix_and_counts_none(con):
    counts = clean(con, [row(minutes=m, lon=-74.0 + 0.01 * m) for m in range(5)])
    assert counts.removed["jump"] == 0 and counts.rows_out == 5
