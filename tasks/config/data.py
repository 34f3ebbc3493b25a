"""The config sections that shape the prepared data: sources, cleaning, trips, split, windows
and the traffic prior."""

import zoneinfo
from datetime import UTC, datetime
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from tasks.ship_types import SHIP_TYPE_CODES

CANONICAL_INPUT_COLUMNS = ("mmsi", "ts", "lat", "lon", "sog", "cog", "heading", "ship_type")


class Section(BaseModel):
    """A frozen config section that refuses unknown keys."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class SourceMapping(Section):
    """A user-declared source: which column holds what, and how to read it."""

    format: Literal["csv", "parquet"] = "csv"
    columns: dict[Literal[CANONICAL_INPUT_COLUMNS], str]
    timestamp_format: str | None = None
    timezone: str = "UTC"
    sog_unit: Literal["knots", "mps", "kmh"] = "knots"
    ship_type_map: dict[str, int] = {}
    mmsi_is_real: bool = True
    delimiter: str = Field(",", min_length=1, max_length=1)

    @field_validator("columns")
    @classmethod
    def _has_positions(cls, columns: dict[str, str]) -> dict[str, str]:
        missing = [name for name in ("mmsi", "ts", "lat", "lon") if name not in columns]
        if missing:
            raise ValueError(f"missing required columns: {', '.join(missing)}")
        by_header: dict[str, list[str]] = {}
        for key, header in columns.items():
            by_header.setdefault(header.strip().lstrip("#").strip().lower(), []).append(key)
        twice = [
            f"{' and '.join(keys)} both read {columns[keys[0]]!r}"
            for keys in by_header.values()
            if len(keys) > 1
        ]
        if twice:
            raise ValueError(f"one column per key: {'; '.join(twice)}")
        return columns

    @field_validator("delimiter")
    @classmethod
    def _one_byte(cls, delimiter: str) -> str:
        if not delimiter.isascii() or delimiter in '"\r\n':
            raise ValueError(
                f"one ASCII character other than a quote or line end, not {delimiter!r}"
            )
        return delimiter

    @field_validator("timezone")
    @classmethod
    def _known_zone(cls, zone: str) -> str:
        try:
            zoneinfo.ZoneInfo(zone)
        except (zoneinfo.ZoneInfoNotFoundError, ValueError) as exc:
            raise ValueError(
                f"unknown time zone {zone!r}; use an IANA name such as UTC or Europe/Copenhagen"
            ) from exc
        return zone


class IngestConfig(Section):
    """How raw files become the canonical archive."""

    bundled_sample: bool = False
    max_unparseable_fraction: float = Field(0.01, ge=0.0, le=1.0)
    derive_max_gap_s: float = Field(3600.0, gt=0.0)


class Region(Section):
    """A lon/lat bounding box in degrees."""

    lon_min: float = Field(ge=-180.0, le=180.0)
    lon_max: float = Field(ge=-180.0, le=180.0)
    lat_min: float = Field(ge=-90.0, le=90.0)
    lat_max: float = Field(ge=-90.0, le=90.0)

    @model_validator(mode="after")
    def _ordered(self) -> "Region":
        if self.lon_min >= self.lon_max or self.lat_min >= self.lat_max:
            raise ValueError("needs lon_min < lon_max and lat_min < lat_max")
        return self


class CleanConfig(Section):
    """DESIGN.md §4 rules 1–8: the filters of the SQL stages."""

    region: Region | None = None
    time_start: datetime | None = None
    time_end: datetime | None = None
    ship_types: Literal["all"] | list[str | int] = ["cargo", "tanker"]
    validate_mmsi: bool = True
    min_sog_kn: float = Field(0.5, ge=0.0)
    max_sog_kn: float = Field(50.0, gt=0.0)
    require_kinematics: bool = True
    min_points: int = Field(300, ge=1)
    trip_gap_min: float = Field(60.0, gt=0.0)

    @field_validator("ship_types")
    @classmethod
    def _known_types(cls, value: str | list[str | int]) -> str | list[str | int]:
        if value == "all":
            return value
        unknown = [v for v in value if isinstance(v, str) and v not in SHIP_TYPE_CODES]
        if unknown:
            known = ", ".join(SHIP_TYPE_CODES)
            raise ValueError(f"unknown ship types {unknown}; known: all, {known} or AIS codes")
        codes = [v for v in value if isinstance(v, int) and not 0 <= v <= 99]
        if codes:
            raise ValueError(f"AIS ship-type codes are 0–99, not {codes}")
        if not value:
            raise ValueError('needs at least one ship type, or "all"')
        return value

    @model_validator(mode="after")
    def _ordered(self) -> "CleanConfig":
        start, end = utc_naive(self.time_start), utc_naive(self.time_end)
        if start and end and start >= end:
            raise ValueError("time_start must be before time_end")
        if self.min_sog_kn > self.max_sog_kn:
            raise ValueError(
                f"min_sog_kn ({self.min_sog_kn:g}) must not be above max_sog_kn "
                f"({self.max_sog_kn:g})"
            )
        return self


def utc_naive(value: datetime | None) -> datetime | None:
    """A TOML datetime as naive UTC: zone-less ones are UTC already, others are converted."""
    if value is None or value.tzinfo is None:
        return value
    return value.astimezone(UTC).replace(tzinfo=None)


class InterpolateConfig(Section):
    """DESIGN.md §4 rule 9: every trip resampled onto a uniform time grid."""

    step_s: float = Field(120.0, gt=0.0)
    interpolation: Literal["pchip", "kinematic"] = "pchip"
    workers: int = Field(2, ge=1)


class SegmentsConfig(Section):
    """Rules 10–11: which interpolated trips are kept, and what counts as plausible motion."""

    min_duration_h: float = Field(3.0, gt=0.0)
    max_accel_mps2: float = Field(0.5, gt=0.0)
    max_cog_rate_dps: float = Field(3.0, gt=0.0)
    plausible_fraction: float = Field(0.99, ge=0.0, le=1.0)


class SplitConfig(Section):
    """Rule 12 by vessel (the paper), or by time: train on earlier months, test on the newest."""

    kind: Literal["vessel", "time"] = "vessel"
    # a month with fewer positions than this share of the median month is partial (status
    # marks it; a time split never tests on partial months alone)
    partial_month_fraction: float = Field(0.10, ge=0.0, lt=1.0)
    test_fraction: float = Field(0.10, gt=0.0, lt=1.0)
    validation_fraction: float = Field(0.20, gt=0.0, lt=1.0)
    seed: int = 42
    test_months: int = Field(1, ge=1)  # kind "time": the newest months are the test split
    validation_months: int = Field(0, ge=0)  # 0: validation is vessels of the training months
    train_months: int | None = Field(None, ge=1)  # a rolling window of months before those


class WindowsConfig(Section):
    """Rule 14: sliding windows of `input_steps` in, each horizon out, stride 1."""

    input_steps: int = Field(15, ge=2, le=10_000)
    horizons: list[int] = Field([5, 10, 15], min_length=1)

    @field_validator("horizons")
    @classmethod
    def _positive_unique(cls, horizons: list[int]) -> list[int]:
        if any(h < 1 for h in horizons) or len(set(horizons)) != len(horizons):
            raise ValueError("horizons must be distinct whole numbers of steps ≥ 1")
        return sorted(horizons)


class PriorConfig(Section):
    """The traffic prior (`fct_traffic_cells`): the training split's motion per equal-area cell
    and course sector, and how the `lanes` baseline and context inputs read it."""

    cell_m: float = Field(500.0, ge=10.0, le=100_000.0)
    sectors: int = Field(12, ge=1, le=72)
    min_speed_mps: float = Field(1.0, gt=0.0)  # the floor of the CV distance residuals divide by
    neighbourhood: int = Field(1, ge=0, le=5)  # cells each side read around the last fix
    shrink_points: float = Field(1.0, ge=0.0)  # weight of "no residual" against the cells' points
    folds: int = Field(5, ge=2, le=20)  # training windows read a prior without their vessel's fold
