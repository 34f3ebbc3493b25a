"""The baselines a data version offers: the kinematic rules, and `lanes` where it has a prior."""

from collections.abc import Callable
from functools import partial
from pathlib import Path

import numpy as np
import torch

from models.baselines import BASELINES
from tasks.dataset.facts import load_prepared
from tasks.dataset.traffic_prior import lanes_forecast, load_prior

Rule = Callable[[np.ndarray, int, float], np.ndarray]  # states (B, 6), H, step s → (B, H, 2) °


def _kinematic(name: str, state: np.ndarray, horizon: int, step_s: float) -> np.ndarray:
    return BASELINES[name](torch.from_numpy(np.ascontiguousarray(state)), horizon, step_s).numpy()


def baseline_rules(folder: Path) -> dict[str, Rule]:
    """Every baseline of the version in `folder`, by name, each reading only last states."""
    rules: dict[str, Rule] = {name: partial(_kinematic, name) for name in BASELINES}
    prior = load_prior(Path(folder), load_prepared(folder).prior())
    if prior is not None:
        rules["lanes"] = partial(lanes_forecast, prior)
    return rules
