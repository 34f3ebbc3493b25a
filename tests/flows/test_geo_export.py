"""`vessel-pinn export` read back by GIS libraries, and the report's artifacts in Prefect's API."""

import json

import numpy as np
import pyarrow.compute as pc
import pyarrow.parquet as pq
import pytest
import shapely
from geoarrow.pyarrow import io as geo_io
from typer.testing import CliRunner

from flows.cli import app
from tests.flows.smoke import query

pytestmark = pytest.mark.slow  # trains models


@pytest.fixture(scope="module")
def exported(trained, tmp_path_factory):
    data, _ = trained
    out = tmp_path_factory.mktemp("export") / "geo"
    result = CliRunner().invoke(app, ["export", "--out", str(out), "--data-dir", str(data)])
    assert result.exit_code == 0, result.output
    return data, out, result.output


def _geoparquet(path):
    table = geo_io.read_geoparquet_table(path)
    geometry = shapely.from_wkb(table["geometry"].chunk(0).storage.to_numpy(zero_copy_only=False))
    return table, geometry


def test_test_tracks_read_back_match_the_warehouse(exported):
    data, out, output = exported
    assert "test_tracks.parquet, .geojson" in output
    table, lines = _geoparquet(out / "test_tracks.parquet")
    meta = json.loads(pq.read_schema(out / "test_tracks.parquet").metadata[b"geo"])
    assert meta["primary_column"] == "geometry" and meta["columns"]["geometry"]["encoding"] == "WKB"
    assert "OGC" in json.dumps(meta["columns"]["geometry"]["crs"])
    segments = table["segment_id"].to_pylist()
    expected = query(
        data,
        "select count(*) from fct_segments where split = 'test'",
    )[0][0]
    assert len(segments) == expected == len(set(segments))
    first = segments[0]
    points = np.array(
        query(
            data,
            "select lon, lat from fct_trip_points where segment_id = $s order by ts",
            {"s": first},
        )
    )
    assert np.allclose(np.asarray(lines[0].coords), points, atol=1e-9)
    collection = shapely.from_geojson((out / "test_tracks.geojson").read_text())
    assert len(shapely.get_parts(collection)) == len(segments)
    assert np.allclose(np.asarray(shapely.get_parts(collection)[0].coords), points, atol=1e-9)
    features = json.loads((out / "test_tracks.geojson").read_text())["features"]
    assert features[0]["properties"]["segment_id"] == first


def test_predicted_tracks_and_regions_read_back(exported):
    data, out, _ = exported
    table, lines = _geoparquet(out / "predicted_tracks.parquet")
    labels = set(table["label"].to_pylist())
    assert "observed future" in labels and any(label.startswith("baseline: ") for label in labels)
    row = table.filter(pc.not_equal(table["label"], "observed future")).slice(0, 1)
    run_id, window = row["run_id"][0].as_py(), row["window_id"][0].as_py()
    i = table["run_id"].to_pylist().index(run_id)
    i += table["window_id"].to_pylist()[i:].index(window)
    predicted = query(
        data,
        "select lon, lat from stg_predictions where run_id = $r and window_id = $w order by step",
        {"r": run_id, "w": window},
    )
    assert np.allclose(np.asarray(lines[i].coords), np.array(predicted), atol=1e-9)
    regions, polygons = _geoparquet(out / "regions.parquet")
    assert len(polygons) > 0 and all(p.is_valid and p.area > 0 for p in polygons[:50])
    centre = query(
        data,
        "select lon, lat from stg_predictions where run_id = $r and window_id = $w "
        "order by step desc limit 1",
        {"r": regions["run_id"][0].as_py(), "w": regions["window_id"][0].as_py()},
    )[0]
    assert polygons[0].contains(shapely.Point(centre))
    geojson = shapely.get_parts(shapely.from_geojson((out / "regions.geojson").read_text()))
    assert len(geojson) == len(polygons)
    manifest = json.loads((out / "export.json").read_text())
    assert manifest["layers"]["regions"]["features"] == len(polygons)


def test_export_refuses_a_folder_it_did_not_write(trained, tmp_path):
    data, _ = trained
    (tmp_path / "mine.txt").write_text("keep me")
    result = CliRunner().invoke(app, ["export", "--out", str(tmp_path), "--data-dir", str(data)])
    assert result.exit_code != 0
    assert "is not an earlier export" in result.output
    assert (tmp_path / "mine.txt").read_text() == "keep me"


def test_report_publishes_its_verdict_as_prefect_artifacts(report):
    from prefect.client.orchestration import get_client
    from prefect.client.schemas.filters import ArtifactFilter, ArtifactFilterKey

    with get_client(sync_client=True) as client:
        found = client.read_artifacts(
            artifact_filter=ArtifactFilter(
                key=ArtifactFilterKey(any_=["vessel-pinn-report", "vessel-pinn-results"])
            )
        )
    by_key = {a.key: a for a in found}
    assert by_key["vessel-pinn-report"].type == "markdown"
    assert (
        "skill" in by_key["vessel-pinn-report"].data
        and "| model |" in by_key["vessel-pinn-report"].data
    )
    assert by_key["vessel-pinn-results"].type == "table"
    rows = json.loads(by_key["vessel-pinn-results"].data)
    assert rows and {"architecture", "ade_m", "skill_pct"} <= set(rows[0])
    assert by_key["vessel-pinn-report"].flow_run_id is not None
