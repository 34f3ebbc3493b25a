"""Torch access to prepared windows: model inputs and targets plus the raw last observed state."""

from pathlib import Path

import numpy as np
import polars as pl
import torch
from torch.utils.data import Dataset

from tasks.dataset.encoding import Encoding
from tasks.dataset.files import SEGMENTS_FILE, WINDOWS_FILE, raw_file, scaled_file
from tasks.ship_types import ship_group_codes


class WindowDataset(Dataset):
    """Windows of one split and horizon: `x (W_in, F)`, `y (W_out, 2)`, `state (6,)` raw."""

    def __init__(
        self, folder: Path, split: str, horizon: int, input_steps: int, limit: int | None = None
    ) -> None:
        folder = Path(folder)
        index = pl.read_parquet(folder / WINDOWS_FILE, glob=False).filter(
            (pl.col("split") == split) & (pl.col("horizon_steps") == horizon)
        )
        ids, starts = index["window_id"].to_numpy()[:limit], index["start_idx"].to_numpy()[:limit]
        # ids of one split and horizon are consecutive: keep the first, not an array of them
        contiguous = len(ids) == 0 or bool(np.all(np.diff(ids) == 1))
        self._first_id, self._ids = (int(ids[0]) if len(ids) else 0), (None if contiguous else ids)
        small = len(starts) == 0 or starts.max() < np.iinfo(np.int32).max
        self.starts = starts.astype(np.int32 if small else np.int64)
        self.segment_ids = index["segment_id"].to_numpy()[:limit]
        self.folder, self.split, self._vessels = folder, split, None
        self.scaled = np.load(folder / scaled_file(split), mmap_mode="r")
        self.raw = np.load(folder / raw_file(split), mmap_mode="r")
        self.input_steps, self.horizon = input_steps, horizon

    def window_ids(self, rows: np.ndarray) -> np.ndarray:
        """The `fct_windows.window_id` of dataset rows."""
        return self._first_id + rows if self._ids is None else self._ids[rows]

    def held_bytes(self) -> int:
        """Memory the dataset holds beyond the memory-mapped feature arrays it views."""
        held = self.starts.nbytes + self.segment_ids.nbytes
        return held + (0 if self._ids is None else self._ids.nbytes)

    def _vessel_facts(self) -> tuple[np.ndarray, np.ndarray]:
        """Each window's vessel's ship-type group and MMSI, read once from the segments."""
        if self._vessels is None:
            segments = pl.read_parquet(self.folder / SEGMENTS_FILE, glob=False)
            codes = np.asarray(ship_group_codes(segments["ship_type"].to_list()), dtype=np.int8)
            ids = segments["segment_id"].to_numpy()
            order = np.argsort(ids)
            at = order[np.searchsorted(ids[order], self.segment_ids)]
            self._vessels = codes[at], segments["mmsi"].to_numpy()[at]
        return self._vessels

    def ship_groups(self, rows: np.ndarray) -> np.ndarray:
        """The ship-type group (an index into SHIP_GROUPS) of each row's vessel."""
        return self._vessel_facts()[0][rows]

    def vessels(self, rows: np.ndarray) -> np.ndarray:
        """The MMSI of each row's vessel."""
        return self._vessel_facts()[1][rows]

    def vessel_folds(self, rows: np.ndarray, folds: int) -> np.ndarray | None:
        """Training rows' vessel folds (`mmsi % folds`, as `int_traffic_cells`); None elsewhere:
        validation and test windows read the whole prior."""
        return None if self.split != "train" else self._vessel_facts()[1][rows] % folds

    def __len__(self) -> int:
        return len(self.starts)

    def __getitem__(self, i: int) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        x, y, state = self.batch(np.array([i]))
        return x[0], y[0], state[0]

    def raw_block(self, rows: np.ndarray) -> np.ndarray:
        """Raw features of whole windows (B, W_in + W_out, 6), float64."""
        starts = self.starts[rows].astype(np.int64)
        return np.asarray(self.raw)[starts[:, None] + np.arange(self.input_steps + self.horizon)]

    def batch(
        self, rows: np.ndarray, encoding: Encoding | None = None
    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """x (B, W_in, F), y (B, W_out, 2) and the raw last state (B, 6) of many windows at once.

        Without an encoding, or with `absolute`, x and y come from the min-max-scaled arrays.
        """
        if encoding is not None and encoding.target != "absolute":
            raw = self.raw_block(rows)  # (B, W_in + W_out, 6)
            groups, folds = None, None
            if encoding.context != "none":
                groups = self.ship_groups(rows)
                folds = self.vessel_folds(rows, len(encoding.fold_priors))
            x, y = encoding.inputs(raw[:, : self.input_steps], groups, folds), encoding.outputs(raw)
            state = np.ascontiguousarray(raw[:, self.input_steps - 1])
            return torch.from_numpy(x), torch.from_numpy(y), torch.from_numpy(state)
        starts = self.starts[rows].astype(np.int64)
        steps = np.arange(self.input_steps + self.horizon)
        block = np.asarray(self.scaled)[starts[:, None] + steps]  # (B, W_in + W_out, 6)
        x = block[:, : self.input_steps]
        y = block[:, self.input_steps :, :2]
        state = np.asarray(self.raw)[starts + self.input_steps - 1]  # (B, 6)
        return torch.from_numpy(x.copy()), torch.from_numpy(y.copy()), torch.from_numpy(state)
