"""Test tracks, predicted tracks and prediction regions as GeoParquet and GeoJSON for GIS tools."""

from typing import Any

import numpy as np
import polars as pl
import pyarrow as pa
import pyarrow.compute as pc
import shapely

from models.geodesy import from_local_m
from tasks import warehouse
from tasks.runs.regions import REGION_COLUMNS, ellipse_axes, ellipse_outline

CRS = "OGC:CRS84"  # longitude, latitude (WGS 84), the GeoJSON order


def _lines(coords: np.ndarray, groups: np.ndarray) -> np.ndarray:
    """One LineString per run of equal `groups` (sorted) over coords [N, 2] of (lon, lat)."""
    _, index = np.unique(groups, return_inverse=True)
    return shapely.linestrings(coords, indices=index)


def _first_rows(table: pa.Table, groups: np.ndarray, columns: list[str]) -> dict[str, Any]:
    """Each group's first row of `columns` (groups sorted, as `_lines` numbers them)."""
    _, first = np.unique(groups, return_index=True)
    return {name: table[name].take(pa.array(first)) for name in columns}


def test_tracks(con: Any) -> tuple[dict[str, Any], np.ndarray]:
    """Every test segment's interpolated track: attributes and LineStrings."""
    points = warehouse.run_query(con, "export_test_tracks", {})
    ids = points["segment_id"].to_numpy()
    coords = np.column_stack([points["lon"].to_numpy(), points["lat"].to_numpy()])
    attributes = _first_rows(points, ids, ["segment_id", "mmsi", "start_ts", "end_ts"])
    return attributes, _lines(coords, ids)


def predicted_tracks(predictions: pa.Table) -> tuple[dict[str, Any], np.ndarray]:
    """One LineString per shown run × test window over its predicted steps, and one per window
    for the observed future (label `observed future`)."""
    keys = np.char.add(
        np.asarray(predictions["label"].to_pylist(), dtype=str),
        np.char.zfill(predictions["window_id"].to_numpy().astype(str), 12),
    )
    coords = np.column_stack([predictions["lon"].to_numpy(), predictions["lat"].to_numpy()])
    columns = ["label", "kind", "run_id", "seed", "window_id"]
    attributes = _first_rows(predictions, keys, columns)
    lines = _lines(coords, keys)
    first_label = predictions["label"][0].as_py() if len(predictions) else None
    observed = predictions.filter(pc.equal(predictions["label"], first_label))
    true = np.column_stack([observed["lon_true"].to_numpy(), observed["lat_true"].to_numpy()])
    windows = observed["window_id"].to_numpy()
    observed_rows = _first_rows(observed, windows, columns)
    n = len(observed_rows["window_id"])
    observed_rows |= {
        "label": pa.array(["observed future"] * n),
        "kind": pa.array(["observed"] * n),
        "run_id": pa.nulls(n, pa.string()),
        "seed": pa.nulls(n, predictions["seed"].type),
    }
    merged = {
        k: pa.concat_arrays([_array(attributes[k]), _array(observed_rows[k])]) for k in columns
    }
    return merged, np.concatenate([lines, _lines(true, windows)])


def _array(values: Any) -> pa.Array:
    return values.combine_chunks() if isinstance(values, pa.ChunkedArray) else values


def regions(predictions: pa.Table) -> tuple[dict[str, Any], np.ndarray] | None:
    """The calibrated 90 % region of each prediction's last step, as a Polygon; None when the
    shown runs predate regions."""
    if "r90" not in predictions.schema.names:
        return None
    last = pc.max(predictions["step"]).as_py()
    rows = predictions.filter(
        pc.and_(pc.equal(predictions["step"], last), pc.is_valid(predictions["r90"]))
    )
    if not len(rows):
        return None
    axes = ellipse_axes(pl.from_arrow(rows.select(list(REGION_COLUMNS))))
    outline = ellipse_outline(0.0, 0.0, *(axes[c].to_numpy() for c in axes.columns))  # [K, n, 2]
    lat0, lon0 = rows["lat"].to_numpy()[:, None], rows["lon"].to_numpy()[:, None]
    lat, lon = from_local_m(outline[..., 1], outline[..., 0], lat0, lon0)
    polygons = shapely.polygons(np.stack([lon, lat], axis=-1))
    attributes = {k: rows[k] for k in ("label", "kind", "run_id", "seed", "window_id", "step")}
    attributes |= {
        "semi_major_m": pa.array(axes["major_m"].to_numpy()),
        "semi_minor_m": pa.array(axes["minor_m"].to_numpy()),
        "bearing_deg": pa.array(axes["bearing_deg"].to_numpy()),
        "level": pa.array([0.9] * len(rows)),
    }
    return attributes, polygons
