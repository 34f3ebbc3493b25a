"""Window facts kept between prepares: computed once per segment, the same bits either way."""

from dataclasses import asdict
from datetime import datetime, timedelta

import numpy as np
import polars as pl

from tasks.config import WindowsConfig
from tasks.dataset.target_stats import fit_target_stats
from tasks.prepare.windows import build_windows, split_arrays
from tasks.trajectory.kinematics import FEATURES

CONFIG = WindowsConfig(input_steps=15, horizons=[5, 10])
T0 = datetime(2020, 6, 1)


def track_points(lengths: dict[int, int], seed: int = 0) -> pl.DataFrame:
    """Smooth tracks near the Gulf of Mexico, one segment per key, a point every 2 minutes."""
    rng, frames = np.random.default_rng(seed), []
    for segment, n in lengths.items():
        cog = (rng.uniform(0, 360) + np.cumsum(rng.normal(0, 3, n))) % 360.0
        sog = np.clip(rng.uniform(3, 8) + np.cumsum(rng.normal(0, 0.1, n)), 0.2, None)
        north = np.cumsum(sog * 120.0 * np.cos(np.radians(cog)))
        east = np.cumsum(sog * 120.0 * np.sin(np.radians(cog)))
        values = {
            "lat": 28.0 + north / 111_000.0,
            "lon": -90.0 + east / 98_000.0,
            "sog_mps": sog,
            "cog_deg": cog,
            "accel_mps2": np.gradient(sog) / 120.0,
            "cog_rate_dps": rng.normal(0, 0.02, n),
        }
        start = T0 + timedelta(hours=segment)
        ts = [start + timedelta(minutes=2 * i) for i in range(n)]
        frames.append(pl.DataFrame({"segment_id": [segment] * n, "ts": ts} | values))
    return pl.concat(frames).select("segment_id", "ts", *FEATURES)


def labels(splits: dict[int, str]) -> pl.DataFrame:
    return pl.DataFrame({"segment_id": list(splits), "split": list(splits.values())})


LENGTHS = {1: 60, 2: 45, 3: 80, 4: 22, 5: 50, 6: 70}
SPLITS = {1: "train", 2: "train", 3: "train", 4: "train", 5: "validation", 6: "test"}


def same(a: tuple, b: tuple) -> bool:
    """The same scaler, statistics (bit for bit) and window index."""
    return a[0] == b[0] and asdict(a[1]) == asdict(b[1]) and a[2].equals(b[2])


def kept(cache) -> dict[str, pl.DataFrame]:
    return {p.name: pl.read_parquet(p) for p in sorted(cache.glob("facts-*.parquet"))}


def test_a_second_build_computes_nothing_and_a_changed_segment_alone_again(tmp_path):
    cache, points = tmp_path / "facts", track_points(LENGTHS)
    arrays = split_arrays(points, labels(SPLITS))
    first = build_windows(arrays, CONFIG, 120.0, cache)
    assert [frame.height for frame in kept(cache).values()] == [len(LENGTHS)]
    before = kept(cache)
    assert same(build_windows(arrays, CONFIG, 120.0, cache), first)
    assert kept(cache).keys() == before.keys()  # nothing new was kept
    assert same(build_windows(arrays, CONFIG, 120.0), first)  # without a cache: the same bits
    moved = points.with_columns(
        pl.when(pl.col("segment_id") == 2).then(pl.col("lat") + 0.01).otherwise("lat")
    )
    changed = build_windows(split_arrays(moved, labels(SPLITS)), CONFIG, 120.0, cache)
    new = [kept(cache)[name] for name in kept(cache).keys() - before.keys()]
    assert [frame.height for frame in new] == [1]  # segment 2 alone was computed again
    fresh = build_windows(split_arrays(moved, labels(SPLITS)), CONFIG, 120.0)
    assert same(changed, fresh) and not same(changed, first)


def test_sums_are_kept_for_training_segments_and_taken_when_a_segment_joins_training(tmp_path):
    cache, points = tmp_path / "facts", track_points(LENGTHS)
    build_windows(split_arrays(points, labels(SPLITS)), CONFIG, 120.0, cache)
    (facts,) = kept(cache).values()
    summed = facts["sum-north_east"].is_not_null().to_list()
    assert sorted(summed) == [False, False, True, True, True, True]  # validation, test: none
    relabelled = SPLITS | {6: "train"}  # last month's test month trains now
    arrays = split_arrays(points, labels(relabelled))
    joined = build_windows(arrays, CONFIG, 120.0, cache)
    assert same(joined, build_windows(arrays, CONFIG, 120.0))
    new = [frame for name, frame in kept(cache).items() if frame.height == 1]
    assert len(new) == 1 and new[0]["sum-north_east"].is_not_null().all()


def test_statistics_from_the_sums_are_those_of_every_training_window():
    arrays = split_arrays(track_points(LENGTHS), labels(SPLITS))
    _, stats, index = build_windows(arrays, CONFIG, 120.0)
    train = index.filter(pl.col("split") == "train")
    starts = {
        h: train.filter(pl.col("horizon_steps") == h)["start_idx"].to_numpy()
        for h in CONFIG.horizons
    }
    direct = fit_target_stats(arrays["train"].raw, starts, CONFIG.input_steps, 120.0)
    assert stats.windows == direct.windows == len(starts[5]) == (60 + 45 + 80 + 22 - 4 * 19)
    for frame in stats.mean:
        assert np.allclose(stats.mean[frame], direct.mean[frame], rtol=1e-9, atol=1e-9)
        assert np.allclose(stats.std[frame], direct.std[frame], rtol=1e-7)
    for key, scale in stats.output_scale_m.items():
        assert abs(scale / direct.output_scale_m[key] - 1) < 1e-9, key


def test_an_unreadable_facts_file_is_dropped_and_its_facts_computed_again(tmp_path):
    cache, arrays = tmp_path / "facts", split_arrays(track_points(LENGTHS), labels(SPLITS))
    first = build_windows(arrays, CONFIG, 120.0, cache)
    (broken,) = cache.glob("facts-*.parquet")
    broken.write_bytes(broken.read_bytes()[:100])  # a cut-off file: a crash, a full disk
    assert same(build_windows(arrays, CONFIG, 120.0, cache), first)
    assert [frame.height for frame in kept(cache).values()] == [len(LENGTHS)]
