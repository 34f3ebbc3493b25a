"""Rule 12: vessels, stratified by ship type, go to test, then train or validation; never two."""

import numpy as np
import polars as pl

from tasks.config import SplitConfig

SPLITS = ("train", "validation", "test")


def stratified_order(strata: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """An order of vessels in which every stratum is spread evenly from first to last."""
    position = np.empty(len(strata))
    for stratum in np.unique(strata):
        members = np.flatnonzero(strata == stratum)
        ranks = rng.permutation(len(members))
        position[members] = (ranks + rng.random(len(members))) / len(members)
    return np.argsort(position, kind="stable")


def split_counts(n_vessels: int, config: SplitConfig) -> tuple[int, int]:
    """Test and validation vessel counts; at least one each once there are three vessels."""
    n_test = round(config.test_fraction * n_vessels)
    n_validation = round(config.validation_fraction * (n_vessels - n_test))
    if n_vessels >= 3:
        n_test, n_validation = max(n_test, 1), max(n_validation, 1)
    return n_test, n_validation


def vessel_order(vessels: pl.DataFrame, seed: int) -> tuple[pl.DataFrame, np.ndarray]:
    """The distinct vessels by MMSI, and a seeded order of them stratified by AIS type decade."""
    ordered = vessels.select("mmsi", "ship_type").unique("mmsi").sort("mmsi")
    strata = (ordered["ship_type"].fill_null(-10) // 10).to_numpy()
    return ordered, stratified_order(strata, np.random.default_rng(seed))


def split_vessels(vessels: pl.DataFrame, config: SplitConfig) -> pl.DataFrame:
    """`mmsi, split` for every vessel, deterministic from the seed (strata: AIS type decade)."""
    ordered, order = vessel_order(vessels, config.seed)
    n_test, n_validation = split_counts(len(ordered), config)
    labels = np.full(len(ordered), "train", dtype=object)
    labels[order[:n_test]] = "test"
    labels[order[n_test : n_test + n_validation]] = "validation"
    return ordered.select("mmsi").with_columns(pl.Series("split", labels, dtype=pl.String))
