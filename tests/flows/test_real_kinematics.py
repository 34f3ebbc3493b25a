"""A MarineCadastre day with reported SOG/COG (the Salish Sea cut) ingested and prepared."""

from pathlib import Path

import numpy as np

from flows.ingest import ingest_flow
from flows.prepare import prepare_flow
from tasks import warehouse
from tasks.config import load_config
from tasks.dataset.target_stats import load_target_stats
from tests.conftest import CONFIGS, require_shared

SALISH = str(CONFIGS / "salish.toml")


def test_the_salish_sea_day_is_ingested_and_prepared_with_its_reported_kinematics(tmp_path):
    day = require_shared("marinecadastre/AIS_2020_01_01_salish_sea.zip")
    ingested = ingest_flow([str(day)], load_config(SALISH), tmp_path)
    assert [(r.source, r.rows_written) for r in ingested] == [("noaa", 662_577)]
    outcome = prepare_flow(load_config(SALISH), tmp_path)
    assert outcome["status"] == "prepared"
    stages = {s.stage: s for s in outcome["stages"]}
    clean = stages["int_positions_clean"]
    assert (clean.rows_in, clean.removed["slow"]) == (662_577, 498_471)
    assert clean.removed["sentinel_cog"] > 80_000  # COG = 360: not available
    assert clean.removed["jump"] == 49  # faster than 50 kn from the previous kept fix
    con = warehouse.connect(tmp_path, read_only=True)
    try:
        fastest = con.sql("select max(implied_kn) from int_positions_clean").fetchall()[0][0]
        assert 30 < fastest <= 50
        derived = con.sql("select count(*) filter (where kinematics_derived) from fct_trip_points")
        assert derived.fetchall() == [(0,)]  # reported SOG/COG, none derived from positions
        region = con.sql("select min(lat), max(lat), min(lon), max(lon) from fct_trip_points")
        lat_min, lat_max, lon_min, lon_max = region.fetchall()[0]
        assert lat_min >= 46.5 and lat_max <= 49.5 and lon_min >= -126 and lon_max <= -122
        splits = dict(con.sql("select split, vessels from fct_split_summary").fetchall())
        folder = Path(con.sql("select folder from data_versions where is_current").fetchall()[0][0])
    finally:
        con.close()
    assert sum(splits.values()) == 83 and min(splits.values()) >= 8  # test: 8 vessels
    stats = load_target_stats(folder)
    assert stats.input_steps == 15 and 100 < stats.loss_scale_m < 2_000  # metres per 2 min
    assert stats.output_scale_m["residual-h15"] < stats.output_scale_m["offset-h15"]
    # one horizon and fewer than 100,000 training windows: the statistics saw every one of them
    assert stats.windows == outcome["windows"]["train"] < len(np.load(folder / "train_raw.npy"))
