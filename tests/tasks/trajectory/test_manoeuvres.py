"""A window's manoeuvre from its observed future, and the ship-type groups strata use."""

import numpy as np

from tasks.ship_types import SHIP_GROUPS, ship_group_codes
from tasks.trajectory.manoeuvres import MANOEUVRES, manoeuvres

W_IN, H = 3, 4


def _window(sog: list[float], cog: list[float]) -> np.ndarray:
    """A split of one window: W_IN − 1 steps before the last fix, the last fix, then H steps."""
    raw = np.zeros((W_IN + H, 6))
    raw[W_IN - 1 :, 2], raw[W_IN - 1 :, 3] = sog, cog
    raw[: W_IN - 1, 2], raw[: W_IN - 1, 3] = sog[0], cog[0]
    return raw


def _label(sog: list[float], cog: list[float]) -> str:
    kind = manoeuvres(_window(sog, cog), np.array([0]), W_IN, H)
    return MANOEUVRES[int(kind[0])]


def test_each_kind_of_future_gets_its_manoeuvre():
    assert _label([5, 5, 5.2, 4.9, 5.5], [90, 92, 88, 95, 99]) == "straight"
    assert _label([5, 5, 5, 5, 5], [90, 95, 100, 110, 120]) == "turning"
    assert _label([5, 5, 5, 5, 5], [355, 359, 3, 6, 12]) == "turning"  # across north
    assert _label([5, 5, 5, 5, 5], [359, 1, 358, 2, 5]) == "straight"  # wraps, not 350° apart
    assert _label([5, 5.5, 6, 6.5, 7], [90] * 5) == "speeding_up"
    assert _label([5, 4.5, 4, 3.5, 3], [90] * 5) == "slowing"
    assert _label([5, 3, 2, 1, 0.2], [90, 120, 150, 180, 200]) == "stopping"  # stopping first


def test_manoeuvres_of_many_windows_and_of_none():
    raw = np.concatenate([_window([5] * 5, [90] * 5), _window([5] * 5, [90, 100, 120, 140, 160])])
    kinds = manoeuvres(raw, np.array([0, W_IN + H]), W_IN, H)
    assert [MANOEUVRES[k] for k in kinds] == ["straight", "turning"]
    assert manoeuvres(raw, np.array([], dtype=np.int64), W_IN, H).shape == (0,)


def test_ship_types_fall_into_groups_with_other_for_the_rest():
    groups = [SHIP_GROUPS[g] for g in ship_group_codes([70, 84, 60, 30, 31, 52, 37, None, 0])]
    assert groups == [
        "cargo",
        "tanker",
        "passenger",
        "fishing",
        "towing",
        "towing",
        "other",
        "other",
        "other",
    ]
