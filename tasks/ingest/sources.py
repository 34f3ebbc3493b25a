"""Declarative source specs that map each AIS dump format onto the canonical position row."""

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Literal

from tasks.config import BUILTIN_SOURCE_NAMES, SourceMapping
from tasks.ship_types import DMA_SHIP_TYPE_TEXT


def header_key(name: str) -> str:
    """A header name as matched: case, surrounding space and a leading `#` ignored (DMA's
    `# Timestamp` is `Timestamp` in some exports and re-saves)."""
    return name.strip().lstrip("#").strip().lower()


class SourceError(ValueError):
    """An input whose format cannot be recognised or does not match its source spec."""


@dataclass(frozen=True)
class SourceSpec:
    """How one source's files map onto canonical columns, times, units and ship types."""

    name: str
    format: Literal["csv", "traj", "parquet"]
    columns: Mapping[str, tuple[str, ...]]
    timestamp_format: str | None = None
    timezone: str = "UTC"
    sog_unit: Literal["knots", "mps", "kmh"] = "knots"
    ship_type_text: Mapping[str, int] | None = None
    mmsi_is_real: bool = True
    delimiter: str = ","
    detect_header: frozenset[str] = field(default_factory=frozenset)

    @property
    def positions_only(self) -> bool:
        """True when the source has no SOG/COG, so they are derived from consecutive fixes."""
        return "sog" not in self.columns or "cog" not in self.columns


NOAA = SourceSpec(
    name="noaa",
    format="csv",
    columns=MappingProxyType(
        {
            "mmsi": ("MMSI",),
            "ts": ("BaseDateTime",),
            "lat": ("LAT",),
            "lon": ("LON",),
            "sog": ("SOG",),
            "cog": ("COG",),
            "heading": ("Heading",),
            "ship_type": ("VesselType",),
        }
    ),
    timestamp_format="%Y-%m-%dT%H:%M:%S",
    detect_header=frozenset({"basedatetime", "mmsi", "lat", "lon"}),
)

DMA = SourceSpec(
    name="dma",
    format="csv",
    columns=MappingProxyType(
        {
            "mmsi": ("MMSI",),
            "ts": ("# Timestamp", "Timestamp"),
            "lat": ("Latitude",),
            "lon": ("Longitude",),
            "sog": ("SOG",),
            "cog": ("COG",),
            "heading": ("Heading",),
            "ship_type": ("Ship type",),
        }
    ),
    timestamp_format="%d/%m/%Y %H:%M:%S",
    ship_type_text=MappingProxyType(DMA_SHIP_TYPE_TEXT),
    detect_header=frozenset({"timestamp", "type of mobile", "mmsi", "latitude"}),
)

TRACKTABLE = SourceSpec(
    name="tracktable",
    format="traj",
    columns=MappingProxyType({"mmsi": ("mmsi",), "ts": ("ts",), "lon": ("lon",), "lat": ("lat",)}),
    timestamp_format="%Y-%m-%d %H:%M:%S",
)

CANONICAL_PARQUET = SourceSpec(
    name="parquet",
    format="parquet",
    columns=MappingProxyType(
        {
            "mmsi": ("mmsi",),
            "ts": ("ts",),
            "lat": ("lat",),
            "lon": ("lon",),
            "sog": ("sog_kn",),
            "cog": ("cog_deg",),
            "heading": ("heading_deg",),
            "ship_type": ("ship_type",),
        }
    ),
)

BUILTIN_SOURCES: Mapping[str, SourceSpec] = MappingProxyType(
    {spec.name: spec for spec in (NOAA, DMA, TRACKTABLE, CANONICAL_PARQUET)}
)
assert tuple(BUILTIN_SOURCES) == BUILTIN_SOURCE_NAMES, "tasks.config names the built-in sources"


def spec_from_mapping(name: str, mapping: SourceMapping) -> SourceSpec:
    """Build a source spec from a user-declared mapping in the config's [sources] section."""
    return SourceSpec(
        name=name,
        format=mapping.format,
        columns=MappingProxyType({k: (v,) for k, v in mapping.columns.items()}),
        timestamp_format=mapping.timestamp_format,
        timezone=mapping.timezone,
        sog_unit=mapping.sog_unit,
        ship_type_text=MappingProxyType(mapping.ship_type_map) if mapping.ship_type_map else None,
        mmsi_is_real=mapping.mmsi_is_real,
        delimiter=mapping.delimiter,
    )


def resolve_spec(
    path: Path, header: list[str] | None, name: str | None, user: Mapping[str, SourceMapping]
) -> SourceSpec:
    """Pick the spec for a file: the named one, else detect NOAA/DMA from the CSV header."""
    if name:
        if name in BUILTIN_SOURCES:
            return BUILTIN_SOURCES[name]
        if name in user:
            return spec_from_mapping(name, user[name])
        known = ", ".join([*BUILTIN_SOURCES, *user])
        raise SourceError(f"{path}: unknown source {name!r}; known sources: {known}")
    if path.suffix.lower() == ".traj":
        return TRACKTABLE
    if path.suffix.lower() == ".parquet":
        return CANONICAL_PARQUET
    lowered = {header_key(h) for h in header or []}
    for spec in (NOAA, DMA):
        if spec.detect_header <= lowered:
            return spec
    raise SourceError(
        f"{path}: cannot tell the source from its header ({', '.join(header or [])[:200]}); "
        "pass --source, or declare a mapping under [sources.NAME] in the config"
    )
