"""Window counts, Case 2 positions, the train-only scaler, and the torch dataset."""

from datetime import datetime, timedelta

import numpy as np
import polars as pl
import pytest

from tasks.config import WindowsConfig
from tasks.dataset.scaling import load_scaler
from tasks.dataset.window_dataset import WindowDataset
from tasks.prepare.windows import build_windows, save_windows, split_arrays, window_index
from tasks.trajectory.kinematics import FEATURES

T0 = datetime(2020, 12, 1)


def points(lengths: dict[int, int]) -> pl.DataFrame:
    rows = []
    for segment, n in lengths.items():
        for i in range(n):
            rows.append(
                {"segment_id": segment, "ts": T0 + timedelta(minutes=2 * i)}
                | {f: float(segment * 1000 + i) for f in FEATURES}
            )
    return pl.DataFrame(rows)


def segments(splits: dict[int, str]) -> pl.DataFrame:
    return pl.DataFrame({"segment_id": list(splits), "split": list(splits.values())})


def test_window_count_and_case2_positions_on_a_known_segment():
    arrays = split_arrays(
        points({1: 40, 2: 19, 3: 25}), segments({1: "train", 2: "train", 3: "train"})
    )
    index = window_index(arrays["train"], input_steps=15, horizon=5)
    counts = dict(index.group_by("segment_id").len().iter_rows())
    assert counts == {1: 40 - 15 - 5 + 1, 3: 25 - 15 - 5 + 1}  # 19 < 20: no window
    first = index.filter(pl.col("segment_id") == 1)
    positions = first.filter(pl.col("case2_position").is_not_null())
    assert positions.select("start_idx", "case2_position").rows() == [
        (0, "begin"),
        (10, "middle"),
        (20, "end"),
    ]
    seg3 = index.filter(pl.col("segment_id") == 3)
    assert seg3["start_idx"].min() == 40 + 19  # offsets run over the whole split array


def test_split_arrays_sort_shuffled_points_and_leave_out_segments_not_kept():
    data = points({4: 30, 1: 25, 2: 20, 3: 22})
    kept = segments({4: "train", 1: "train", 3: "test"})  # segment 2 was cut
    ordered = split_arrays(data, kept)
    shuffled = split_arrays(data.sample(fraction=1.0, shuffle=True, seed=3), kept)
    train = ordered["train"]
    assert train.segment_id.tolist() == [1, 4] and train.length.tolist() == [25, 30]
    assert train.offset.tolist() == [0, 25] and train.raw[25, 0] == 4000.0  # segment 4's first
    assert ordered["test"].segment_id.tolist() == [3] and len(ordered["validation"].raw) == 0
    empty = window_index(ordered["validation"], input_steps=15, horizon=5)
    assert empty.height == 0 and empty.columns == [
        "segment_id",
        "start_idx",
        "manoeuvre",
        "case2_position",
    ]
    for split, arrays in ordered.items():
        for field in ("raw", "segment_id", "offset", "length"):
            assert np.array_equal(getattr(arrays, field), getattr(shuffled[split], field)), split


def test_scaler_is_fitted_on_train_only(tmp_path):
    data = points({1: 30, 2: 30, 3: 30})
    arrays = split_arrays(data, segments({1: "train", 2: "validation", 3: "test"}))
    scaler, stats, index = build_windows(arrays, WindowsConfig(horizons=[5]), 120.0)
    save_windows(tmp_path, arrays, scaler, stats, index)
    train = np.load(tmp_path / "train_scaled.npy")
    test = np.load(tmp_path / "test_scaled.npy")
    assert train.min() == 0.0 and train.max() == 1.0
    assert test.min() > 1.0  # values that only exist in test stay outside [0, 1]
    assert load_scaler(tmp_path) == scaler


def test_dataset_yields_scaled_inputs_targets_and_the_raw_last_state(tmp_path):
    arrays = split_arrays(
        points({1: 30, 2: 30, 3: 30}), segments({1: "train", 2: "validation", 3: "test"})
    )
    scaler, stats, index = build_windows(arrays, WindowsConfig(horizons=[5, 10]), 120.0)
    save_windows(tmp_path, arrays, scaler, stats, index)
    data = WindowDataset(tmp_path, "train", horizon=10, input_steps=15)
    assert len(data) == 30 - 15 - 10 + 1
    x, y, state = data[2]
    assert tuple(x.shape) == (15, 6) and tuple(y.shape) == (10, 2) and tuple(state.shape) == (6,)
    assert state[0].item() == pytest.approx(1000 + 2 + 14)  # raw lat of the last observed step
    expected_y = scaler.scale(arrays["train"].raw[17:27])[:, :2]
    assert np.allclose(y.numpy(), expected_y)
    xb, yb, sb = data.batch(np.array([0, 2]))
    assert np.array_equal(xb[1].numpy(), x.numpy()) and tuple(yb.shape) == (2, 10, 2)
