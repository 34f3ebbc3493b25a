"""Real AIS days cut into boxes, each written in its source's own layout: the cut sweep's inputs."""

import zipfile
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import polars as pl

from tasks.samples import sample_dir

SHARED_DATA = Path(__file__).resolve().parents[2] / "shared" / "data"
DAYS = {  # source day → (file under ../shared/data, or None for the bundled sample; its columns)
    "gulf": ("marinecadastre/AIS_2020_01_01_gulf.zip", "LAT", "LON"),
    "salish": ("marinecadastre/AIS_2020_01_01_salish_sea.zip", "LAT", "LON"),
    "dma": ("formats/aisdk-2022-11-01-northsea-2h.zip", "Latitude", "Longitude"),
    **{
        region: (f"marinecadastre/AIS_2020_01_01_{region}.zip", "LAT", "LON")
        for region in ("alaska", "great_lakes", "gulf_east", "hawaii", "puerto_rico")
    },
    "nyharbor": (None, "lat", "lon"),
}
TRAJ_HEADER_FIELDS = 11


@dataclass(frozen=True)
class Cut:
    """One box of one real day: its name, the day it is cut from, and lat/lon bounds."""

    name: str
    day: str
    lat: tuple[float, float]
    lon: tuple[float, float]

    @property
    def file_name(self) -> str:
        """The cut's file name, in the naming of its source's own dumps."""
        if self.day == "nyharbor":
            return f"NYHarbor_2020_12_first_week_{self.name}.traj"
        if self.day == "dma":
            return f"aisdk-2022-11-01-{self.name}.csv"
        return f"AIS_2020_01_01_{self.name}.csv"


CUTS = (  # from the whole day (hundreds of vessels) to a few vessels in a harbour basin
    Cut("gulf-all", "gulf", (27.0, 30.5), (-97.5, -88.0)),
    Cut("gulf-west", "gulf", (27.0, 30.5), (-97.5, -93.0)),
    Cut("gulf-east", "gulf", (27.0, 30.5), (-93.0, -88.0)),
    Cut("gulf-houston", "gulf", (29.0, 30.0), (-95.5, -94.5)),
    Cut("gulf-galveston-bay", "gulf", (29.2, 29.5), (-95.0, -94.6)),
    Cut("gulf-mississippi", "gulf", (29.5, 30.5), (-91.5, -90.0)),
    Cut("gulf-lafourche", "gulf", (29.0, 29.5), (-90.5, -90.0)),
    Cut("gulf-corpus-christi", "gulf", (27.5, 28.0), (-97.5, -96.8)),
    Cut("gulf-offshore", "gulf", (27.0, 28.5), (-93.0, -89.0)),
    Cut("gulf-sabine", "gulf", (29.5, 30.1), (-94.2, -93.6)),
    Cut("gulf-ship-channel", "gulf", (29.68, 29.78), (-95.1, -94.95)),
    Cut("salish-all", "salish", (46.5, 49.5), (-126.0, -122.0)),
    Cut("salish-puget-sound", "salish", (47.0, 48.0), (-123.0, -122.0)),
    Cut("salish-elliott-bay", "salish", (47.5, 47.75), (-122.5, -122.25)),
    Cut("salish-vancouver", "salish", (49.0, 49.5), (-123.5, -122.8)),
    Cut("salish-juan-de-fuca", "salish", (48.0, 48.6), (-125.0, -123.0)),
    Cut("salish-san-juans", "salish", (48.4, 48.8), (-123.2, -122.6)),
    Cut("salish-seattle-piers", "salish", (47.55, 47.65), (-122.45, -122.3)),
    Cut("dma-all", "dma", (54.0, 58.5), (4.0, 11.0)),
    Cut("dma-north", "dma", (56.5, 58.5), (4.0, 11.0)),
    Cut("dma-south", "dma", (54.0, 56.5), (4.0, 11.0)),
    *(  # the regions no default was tuned on, whole
        Cut(f"{region.replace('_', '-')}-all", region, (-90.0, 90.0), (-180.0, 180.0))
        for region in ("alaska", "great_lakes", "gulf_east", "hawaii", "puerto_rico")
    ),
    Cut("ny-all", "nyharbor", (40.3, 40.9), (-74.4, -73.6)),
    Cut("ny-upper-bay", "nyharbor", (40.6, 40.75), (-74.1, -73.95)),
    Cut("ny-kill-van-kull", "nyharbor", (40.6, 40.7), (-74.2, -74.05)),
    Cut("ny-east-river", "nyharbor", (40.7, 40.8), (-74.0, -73.9)),
    Cut("ny-lower-bay", "nyharbor", (40.4, 40.6), (-74.1, -73.9)),
    Cut("ny-jamaica-bay", "nyharbor", (40.55, 40.7), (-73.95, -73.75)),
)


@cache
def _day_text(day: str) -> pl.DataFrame:
    """A real day's CSV rows as text columns, read once per process."""
    relative = DAYS[day][0]
    with zipfile.ZipFile(SHARED_DATA / relative) as archive:
        return pl.read_csv(archive.read(archive.namelist()[0]), infer_schema=False)


def _inside(cut: Cut, lat: pl.Expr, lon: pl.Expr) -> pl.Expr:
    lat, lon = lat.cast(pl.Float64, strict=False), lon.cast(pl.Float64, strict=False)
    return lat.is_between(*cut.lat, closed="left") & lon.is_between(*cut.lon, closed="left")


def _write_csv_cut(cut: Cut, out: Path) -> int:
    _, lat, lon = DAYS[cut.day]
    rows = _day_text(cut.day).filter(_inside(cut, pl.col(lat), pl.col(lon)))
    rows.write_csv(out)
    return rows.height


def _write_traj_cut(cut: Cut, out: Path) -> int:
    """Each tracktable trajectory line with only its points inside the box (lines left empty
    are dropped), in tracktable's own text format."""
    kept = 0
    source = sample_dir() / "NYHarbor_2020_12_first_week.traj"
    with source.open() as lines, out.open("w") as sink:
        for line in lines:
            fields = line.rstrip("\r\n").split(",")
            head, points = fields[:TRAJ_HEADER_FIELDS], fields[TRAJ_HEADER_FIELDS:]
            inside = [
                points[i : i + 4]
                for i in range(0, len(points) - 3, 4)
                if cut.lat[0] <= float(points[i + 3]) < cut.lat[1]
                and cut.lon[0] <= float(points[i + 2]) < cut.lon[1]
            ]
            if inside:
                head[3] = str(len(inside))
                sink.write(",".join(head + [f for point in inside for f in point]) + "\n")
                kept += len(inside)
    return kept


def write_cut(cut: Cut, folder: Path) -> tuple[Path, int]:
    """The cut written under `folder` in its source's layout; its path and rows."""
    folder.mkdir(parents=True, exist_ok=True)
    out = folder / cut.file_name
    rows = _write_traj_cut(cut, out) if cut.day == "nyharbor" else _write_csv_cut(cut, out)
    return out, rows


def needs_shared(cut: Cut) -> str | None:
    """The file under ../shared/data a cut reads (None: the bundled sample)."""
    return DAYS[cut.day][0]
