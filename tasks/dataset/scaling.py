"""Rule 13: min-max scaling to [0, 1] per feature, fitted on the training split only."""

import json
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from tasks import atomic
from tasks.dataset.files import SCALER_FILE
from tasks.trajectory.kinematics import FEATURES


@dataclass(frozen=True)
class MinMaxScaler:
    """Per-feature minimum and range, in the order of `features`."""

    features: tuple[str, ...]
    minimum: tuple[float, ...]
    range: tuple[float, ...]

    def scale(self, raw: np.ndarray) -> np.ndarray:
        """Raw feature rows (…, F) to scaled float32."""
        return ((raw - np.asarray(self.minimum)) / np.asarray(self.range)).astype(np.float32)

    def unscale(self, scaled: np.ndarray, columns: slice = slice(None)) -> np.ndarray:
        """Scaled values of `columns` (by default every feature) back to raw units."""
        lo, span = np.asarray(self.minimum)[columns], np.asarray(self.range)[columns]
        return scaled.astype(np.float64) * span + lo


def fit_scaler(train: np.ndarray) -> MinMaxScaler:
    """Fit on training rows (n, F); a constant feature gets range 1 so it scales to 0."""
    if len(train) == 0:
        raise ValueError("cannot fit a scaler on an empty training split")
    lo, hi = train.min(axis=0), train.max(axis=0)
    span = np.where(hi > lo, hi - lo, 1.0)
    return MinMaxScaler(FEATURES, tuple(map(float, lo)), tuple(map(float, span)))


def save_scaler(scaler: MinMaxScaler, folder: Path) -> Path:
    """Write `scaler.json` atomically."""
    target = Path(folder) / SCALER_FILE
    return atomic.write_text(target, json.dumps(asdict(scaler), indent=1))


def load_scaler(folder: Path) -> MinMaxScaler:
    """Read the scaler saved next to the windows."""
    data = json.loads((Path(folder) / SCALER_FILE).read_text())
    return MinMaxScaler(tuple(data["features"]), tuple(data["minimum"]), tuple(data["range"]))
