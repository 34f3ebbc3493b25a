"""The time split: train on earlier months, validate and test on the newest complete months."""

from collections.abc import Collection

import numpy as np
import polars as pl

from tasks import warehouse
from tasks.config import SplitConfig
from tasks.prepare.split.by_vessel import SPLITS

RANK = {"train": 0, "validation": 1, "test": 2}


def _too_few(months: list[str], complete: list[str], held: int) -> warehouse.StageError:
    partial = sorted(set(months) - set(complete))
    aside = f" (and partial {', '.join(partial)}, never tested on alone)" if partial else ""
    return warehouse.StageError(
        f'split.kind = "time" needs more than validation_months + test_months = {held} complete '
        f"month(s) of segments; the data has {len(complete)}: {', '.join(complete) or 'none'}"
        f"{aside}: ingest the next month and prepare again"
    )


def month_periods(
    months: list[str], config: SplitConfig, partial: Collection[str] = ()
) -> dict[str, list[str]]:
    """The months of each split: the newest `test_months` complete months test, the
    `validation_months` complete months before them validate, the earlier months train.
    Partial months newer than the first held month are in no split (`left_out`)."""
    months = sorted(set(months))
    complete = [m for m in months if m not in partial]
    held = config.validation_months + config.test_months
    if len(complete) <= held:
        raise _too_few(months, complete, held)
    kept = complete[len(complete) - held :]
    train = [m for m in months if m < kept[0]]
    return {
        "train": train[-config.train_months :] if config.train_months else train,
        "validation": kept[: config.validation_months],
        "test": kept[config.validation_months :],
        "left_out": [m for m in months if m > kept[0] and m not in kept],
    }


def _month_start(month: str) -> pl.Expr:
    return pl.lit(month).str.to_datetime("%Y-%m", time_unit="us")


def label_by_month(segments: pl.DataFrame, periods: dict[str, list[str]]) -> pl.DataFrame:
    """`segment_id, split, cut_ts`: the split of the start month, cut where a later split begins.

    Segments that start before the training months are left out.
    """
    month = pl.col("start_ts").dt.strftime("%Y-%m")
    split, cut = pl.lit(None, dtype=pl.String), pl.lit(None, dtype=pl.Datetime("us"))
    for name in SPLITS:
        later = [m for s in SPLITS[RANK[name] + 1 :] for m in periods[s]]
        boundary = _month_start(min(later)) if later else cut
        split = pl.when(month.is_in(periods[name])).then(pl.lit(name)).otherwise(split)
        cut = pl.when(month.is_in(periods[name])).then(boundary).otherwise(cut)
    labelled = segments.select("segment_id", split.alias("split"), cut.alias("cut_ts"))
    return labelled.filter(pl.col("split").is_not_null())


def vessel_draw(mmsi: np.ndarray, seed: int) -> np.ndarray:
    """A seeded number in [0, 1) per MMSI (splitmix64): the same for a vessel whatever other
    vessels the data holds."""
    with np.errstate(over="ignore"):
        z = mmsi.astype(np.uint64) + np.uint64(seed + 1) * np.uint64(0x9E3779B97F4A7C15)
        z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
        z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
        z = z ^ (z >> np.uint64(31))
    return (z >> np.uint64(11)).astype(np.float64) / float(1 << 53)


def validation_vessels(segments: pl.DataFrame, config: SplitConfig) -> pl.DataFrame:
    """With no validation months: the training vessels whose seeded draw is below
    `validation_fraction` (at least one, never all, of two or more). A vessel keeps its split
    as months are added, so a month's share of the traffic prior stays as it was summed."""
    vessels = segments.select("mmsi").unique().sort("mmsi")
    draw = vessel_draw(vessels["mmsi"].to_numpy(), config.seed)
    chosen = draw < config.validation_fraction
    if len(draw) >= 2 and not chosen.any():
        chosen[np.argmin(draw)] = True
    if len(draw) >= 2 and chosen.all():
        chosen[np.argmax(draw)] = False
    return vessels.filter(pl.Series(chosen & (len(draw) >= 2)))


def _validate_on_training_vessels(labelled: pl.DataFrame, config: SplitConfig) -> pl.DataFrame:
    """The segments with a seeded share of the training months' vessels moved to validation."""
    train = labelled.filter(pl.col("split") == "train")
    chosen = validation_vessels(train, config)["mmsi"]
    moved = (pl.col("split") == "train") & pl.col("mmsi").is_in(chosen.implode())
    return labelled.with_columns(
        pl.when(moved).then(pl.lit("validation")).otherwise("split").alias("split")
    )


def split_by_time(
    points: pl.DataFrame,
    segments: pl.DataFrame,
    config: SplitConfig,
    min_duration_s: float,
    partial: Collection[str] = (),
) -> tuple[pl.DataFrame, pl.DataFrame, dict[str, int], dict[str, list[str]]]:
    """Points cut at split boundaries, segments with `split`, segments dropped per reason, and
    the months of each split."""
    starts = segments["start_ts"].dt.strftime("%Y-%m")
    periods = month_periods(starts.to_list(), config, partial)
    labels = label_by_month(segments, periods)
    kept = points.join(labels, on="segment_id").filter(
        pl.col("cut_ts").is_null() | (pl.col("ts") < pl.col("cut_ts"))
    )
    spans = kept.group_by("segment_id").agg(
        pl.col("ts").min().alias("start_ts"), pl.col("ts").max().alias("end_ts"), pl.len()
    )
    seconds = (pl.col("end_ts") - pl.col("start_ts")).dt.total_microseconds() / 1e6
    long = spans.filter(seconds >= min_duration_s - 1e-6)
    labelled = (
        segments.drop("start_ts", "end_ts", "points")
        .join(long.rename({"len": "points"}).cast({"points": pl.Int64}), on="segment_id")
        .join(labels.select("segment_id", "split"), on="segment_id")
    )
    if config.validation_months == 0:
        labelled = _validate_on_training_vessels(labelled, config)
    columns = ["segment_id", "mmsi", "ship_type", "start_ts", "end_ts", "points", "split"]
    out_points = kept.join(long.select("segment_id"), on="segment_id").drop("split", "cut_ts")
    left_out = int(starts.is_in(periods["left_out"]).sum())
    dropped = {
        "before_train_months": segments.height - labels.height - left_out,
        "in_partial_month_after_test": left_out,
        "cut_short_at_split_boundary": labels.height - long.height,
    }
    out_segments = labelled.select(columns).sort("segment_id")
    return out_points.sort("segment_id", "ts"), out_segments, dropped, periods
