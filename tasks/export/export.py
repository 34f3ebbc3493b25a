"""`vessel-pinn export`: the warehouse's test and predicted tracks as GeoParquet and GeoJSON."""

import json
from pathlib import Path
from typing import Any

import geoarrow.pyarrow as ga
import numpy as np
import pyarrow as pa
import shapely
from geoarrow.pyarrow import io as geo_io
from geoarrow.types.crs import OGC_CRS84

from tasks import atomic, warehouse
from tasks.dataset.version import current_version
from tasks.export.geodata import CRS, predicted_tracks, regions, test_tracks
from tasks.outputs import OutputError

MANIFEST = "export.json"


def write_geoparquet(path: Path, attributes: dict[str, Any], geometry: np.ndarray) -> None:
    """Attributes and WKB geometry (geoarrow, with GeoParquet's `geo` metadata and the CRS)."""
    wkb = ga.with_crs(ga.as_wkb(pa.array(shapely.to_wkb(geometry))), OGC_CRS84)  # PROJJSON
    table = pa.table({**attributes, "geometry": wkb})
    geo_io.write_geoparquet_table(table, path, write_bbox=True)


def write_geojson(path: Path, attributes: dict[str, Any], geometry: np.ndarray) -> None:
    """A FeatureCollection (RFC 7946: lon, lat in WGS 84), geometry through shapely."""
    names = list(attributes)
    columns = [pa.array(attributes[k]).cast(_json_type(attributes[k])).to_pylist() for k in names]
    shapes = shapely.to_geojson(geometry)
    with path.open("w") as out:
        out.write('{"type": "FeatureCollection", "features": [\n')
        for i, shape in enumerate(shapes):
            props = json.dumps({k: col[i] for k, col in zip(names, columns, strict=True)})
            sep = ",\n" if i else ""
            out.write(f'{sep}{{"type": "Feature", "properties": {props}, "geometry": {shape}}}')
        out.write("\n]}\n")


def _json_type(values: Any) -> pa.DataType:
    kind = values.type
    return pa.string() if pa.types.is_timestamp(kind) else kind


def _check_out(out: Path, data_dir: Path) -> None:
    """Refuse an out folder inside the data dir, or an existing one that is not an export."""
    out, data = Path(out).absolute(), Path(data_dir).resolve()
    if out.resolve() == data or data in out.resolve().parents:
        raise OutputError(f"{out}: inside the data dir {data}; export elsewhere")
    if out.exists() and (
        not out.is_dir() or (any(out.iterdir()) and not (out / MANIFEST).exists())
    ):
        raise OutputError(
            f"{out}: exists and is not an earlier export (no {MANIFEST}); it would be replaced"
        )


def export_geodata(data_dir: Path, out: Path) -> dict[str, Any]:
    """Write every layer as `<layer>.parquet` and `<layer>.geojson` into `out` (replaced whole,
    atomically) and `export.json` naming them; the manifest."""
    _check_out(out, data_dir)
    with warehouse.connect(Path(data_dir), read_only=True) as con:
        for needed in ("fct_segments", "fct_trip_points", "fct_results"):
            if not warehouse.has_relation(con, needed):
                raise warehouse.StageError(
                    f"{data_dir}: no {needed} yet: run `vessel-pinn prepare` and `train` first"
                )
        version = current_version(con)
        predictions = warehouse.run_query(con, "export_predictions", {})
        layers = {
            "test_tracks": test_tracks(con),
            "predicted_tracks": predicted_tracks(predictions),
        }
    found = regions(predictions)
    if found is not None:
        layers["regions"] = found
    manifest: dict[str, Any] = {"data_version": version, "crs": CRS, "layers": {}}
    with atomic.replacing(Path(out), folder=True) as staging:
        for name, (attributes, geometry) in layers.items():
            write_geoparquet(staging / f"{name}.parquet", attributes, geometry)
            write_geojson(staging / f"{name}.geojson", attributes, geometry)
            manifest["layers"][name] = {"features": len(geometry)}
        (staging / MANIFEST).write_text(json.dumps(manifest, indent=2) + "\n")
    return manifest


def export_text(data_dir: Path, out: Path) -> str:
    """Export, then one line per layer written."""
    manifest = export_geodata(data_dir, out)
    return "\n".join(
        f"{Path(out) / name}.parquet, .geojson: {layer['features']:,} features"
        for name, layer in manifest["layers"].items()
    )
