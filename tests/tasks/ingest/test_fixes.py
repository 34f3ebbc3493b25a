"""SOG and COG derived from consecutive fixes, on tracks with a known answer."""

from datetime import datetime, timedelta

import polars as pl
import pytest

from tasks.ingest.fixes import derive_kinematics

KNOT_MPS = 1852 / 3600


def track(mmsi: int, bearing_deg: float, n: int = 5, step_s: int = 60) -> pl.DataFrame:
    # 10 knots along a meridian (north/south) or the equator (east/west).
    step_deg = 10 * KNOT_MPS * step_s / 6_371_000 * 180 / 3.141592653589793
    north = {0.0: 1, 180.0: -1}.get(bearing_deg, 0)
    east = {90.0: 1, 270.0: -1}.get(bearing_deg, 0)
    t0 = datetime(2020, 1, 1)
    return pl.DataFrame(
        {
            "mmsi": [mmsi] * n,
            "ts": [t0 + timedelta(seconds=step_s * i) for i in range(n)],
            "lat": [north * step_deg * i for i in range(n)],
            "lon": [east * step_deg * i for i in range(n)],
            "sog_kn": [None] * n,
            "cog_deg": [None] * n,
        },
        schema_overrides={"sog_kn": pl.Float64, "cog_deg": pl.Float64},
    )


@pytest.mark.parametrize("bearing", [0.0, 90.0, 180.0, 270.0])
def test_constant_speed_track_gives_its_speed_and_course(bearing):
    out = derive_kinematics(track(1, bearing), max_gap_s=3600)
    assert out["sog_kn"].to_list() == pytest.approx([10.0] * 5, rel=1e-6)
    assert out["cog_deg"].to_list() == pytest.approx([bearing] * 5, abs=1e-6)
    assert out["kinematics_derived"].all()


def test_vessels_do_not_borrow_each_others_fixes_and_long_gaps_give_null():
    lone = track(2, 0.0, n=1)
    far = track(3, 0.0, n=2, step_s=7200)
    out = derive_kinematics(pl.concat([track(1, 90.0), lone, far]), max_gap_s=3600)
    by_vessel = {m: g["sog_kn"].to_list() for (m,), g in out.group_by("mmsi")}
    assert by_vessel[2] == [None]
    assert by_vessel[3] == [None, None]
    assert by_vessel[1] == pytest.approx([10.0] * 5, rel=1e-6)
