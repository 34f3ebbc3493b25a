"""The time split: train on earlier months, validate and test on the newest months."""

import numpy as np
import polars as pl

from tasks import warehouse
from tasks.config import SplitConfig
from tasks.prepare.split import SPLITS, vessel_order

RANK = {"train": 0, "validation": 1, "test": 2}


def month_periods(months: list[str], config: SplitConfig) -> dict[str, list[str]]:
    """The months of each split: the newest `test_months`, the `validation_months` before them."""
    months = sorted(set(months))
    held = config.validation_months + config.test_months
    if len(months) <= held:
        raise warehouse.StageError(
            f'split.kind = "time" needs more than validation_months + test_months = {held} '
            f"months of segments; the data has {len(months)}: {', '.join(months) or 'none'}"
        )
    train = months[: len(months) - held]
    return {
        "train": train[-config.train_months :] if config.train_months else train,
        "validation": months[len(months) - held : len(months) - config.test_months],
        "test": months[len(months) - config.test_months :],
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


def validation_vessels(segments: pl.DataFrame, config: SplitConfig) -> pl.DataFrame:
    """With no validation months: a seeded, ship-type-stratified share of the training vessels."""
    vessels, order = vessel_order(segments, config.seed)
    n = round(config.validation_fraction * len(vessels))
    n = max(n, 1) if len(vessels) >= 2 else 0
    return vessels[np.sort(order[:n])].select("mmsi")


def split_by_time(
    points: pl.DataFrame, segments: pl.DataFrame, config: SplitConfig, min_duration_s: float
) -> tuple[pl.DataFrame, pl.DataFrame, dict[str, int]]:
    """Points cut at split boundaries, segments with `split`, and segments dropped per reason."""
    periods = month_periods(segments["start_ts"].dt.strftime("%Y-%m").to_list(), config)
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
        train = labelled.filter(pl.col("split") == "train")
        chosen = validation_vessels(train, config)["mmsi"]
        moved = (pl.col("split") == "train") & pl.col("mmsi").is_in(chosen.implode())
        labelled = labelled.with_columns(
            pl.when(moved).then(pl.lit("validation")).otherwise("split").alias("split")
        )
    columns = ["segment_id", "mmsi", "ship_type", "start_ts", "end_ts", "points", "split"]
    out_points = kept.join(long.select("segment_id"), on="segment_id").drop("split", "cut_ts")
    dropped = {
        "before_train_months": segments.height - labels.height,
        "cut_short_at_split_boundary": labels.height - long.height,
    }
    return out_points.sort("segment_id", "ts"), labelled.select(columns).sort("segment_id"), dropped
