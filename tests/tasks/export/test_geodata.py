"""Predicted tracks and regions as geometry: one line per run × window and per observed future,
one ellipse per last step, written as GeoJSON a reader gets back."""

import json

import numpy as np
import pyarrow as pa
import shapely

from tasks.export.export import write_geojson
from tasks.export.geodata import predicted_tracks, regions


def _predictions(with_regions: bool = True) -> pa.Table:
    rows = [
        (label, kind, run, window, step)
        for label, kind, run in (("cv", "baseline", "b-cv"), ("lstm", "model", "m0"))  # sorted,
        # as export_predictions.sql orders them
        for window in (7, 9)
        for step in (1, 2, 3)
    ]
    n = len(rows)
    columns = {
        "label": [r[0] for r in rows],
        "kind": [r[1] for r in rows],
        "run_id": [r[2] for r in rows],
        "seed": [0] * n,
        "window_id": [r[3] for r in rows],
        "step": [r[4] for r in rows],
        "lat": [29.0 + 0.01 * r[4] for r in rows],
        "lon": [-94.0 + 0.01 * r[3] for r in rows],
        "lat_true": [29.0 + 0.011 * r[4] for r in rows],
        "lon_true": [-94.0 + 0.01 * r[3] for r in rows],
    }
    if with_regions:
        columns |= {"sd_along_m": [200.0] * n, "sd_across_m": [100.0] * n, "corr": [0.0] * n}
        columns |= {"course_deg": [90.0] * n, "r50": [1.2] * n, "r90": [2.1] * n}
    return pa.table(columns)


def test_one_line_per_run_and_window_and_one_per_observed_future():
    attributes, lines = predicted_tracks(_predictions())
    labels = attributes["label"].to_pylist()
    assert sorted(labels) == ["cv", "cv", "lstm", "lstm", "observed future", "observed future"]
    assert all(shapely.get_num_points(line) == 3 for line in lines)
    observed = [
        line for line, label in zip(lines, labels, strict=True) if label == "observed future"
    ]
    assert np.allclose(shapely.get_coordinates(observed[0])[:, 1], [29.011, 29.022, 29.033])


def test_the_last_steps_ellipses_have_the_calibrated_axes_and_read_back(tmp_path):
    attributes, polygons = regions(_predictions())
    assert len(polygons) == 4 and set(attributes["step"].to_pylist()) == {3}
    assert np.allclose(attributes["semi_major_m"].to_numpy(), 2.1 * 200.0)
    assert np.allclose(attributes["semi_minor_m"].to_numpy(), 2.1 * 100.0)
    centres = zip(attributes["window_id"].to_pylist(), polygons, strict=True)
    assert all(shapely.contains_xy(p, -94.0 + 0.01 * w, 29.03) for w, p in centres)
    assert not any(shapely.contains_xy(p, -94.0, 29.03) for p in polygons)  # 0.07° ≫ 420 m
    write_geojson(tmp_path / "regions.geojson", attributes, polygons)
    read = json.loads((tmp_path / "regions.geojson").read_text())
    assert len(read["features"]) == 4 and read["features"][0]["geometry"]["type"] == "Polygon"
    assert regions(_predictions(with_regions=False)) is None
