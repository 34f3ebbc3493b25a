"""Data too small for a stage: one `not enough data` line naming what is missing and what to do."""

from collections.abc import Mapping

SPLIT_NAMES = ("train", "validation", "test")
WIDEN = "widen clean.region or the time range, or ingest more dumps"


class NotEnoughData(RuntimeError):
    """The data holds too little for the next stage; nothing was trained or published."""

    def __str__(self) -> str:
        return f"not enough data: {super().__str__()}"


def require_trips(kept: int, trips_in: int, min_duration_h: float) -> None:
    """Refuse interpolated trips of which none lasts `min_duration_h` (or no trip at all: every
    vessel moored, or too few moving fixes)."""
    if kept:
        return
    if trips_in == 0:
        raise NotEnoughData(
            "no trip after cleaning: every vessel is moored or anchored, or has fewer than "
            'clean.min_points moving fixes: lower clean.min_points, set clean.ship_types = "all", '
            f"or {WIDEN}"
        )
    raise NotEnoughData(
        f"no trip lasts segments.min_duration_h = {min_duration_h:g} h after interpolation "
        f"({trips_in:,} trips in): lower segments.min_duration_h (at least input_steps + the "
        f"longest horizon), or {WIDEN}"
    )


def require_segments(segments: int, min_duration_h: float) -> None:
    """Refuse trips of which none lasts `min_duration_h`."""
    if segments:
        return
    raise NotEnoughData(
        f"no trip lasts segments.min_duration_h = "
        f"{min_duration_h:g} h without a gap over clean.trip_gap_min: lower "
        f"segments.min_duration_h (at least input_steps + the longest horizon), or {WIDEN}"
    )


def require_splits(vessels: Mapping[str, int], kind: str) -> None:
    """Refuse a split that leaves train, validation or test without a vessel."""
    empty = [name for name in SPLIT_NAMES if not vessels.get(name)]
    if not empty:
        return
    counts = ", ".join(f"{name} {vessels.get(name, 0)}" for name in SPLIT_NAMES)
    total = sum(vessels.get(name, 0) for name in SPLIT_NAMES)
    if kind == "vessel":
        hint = (
            f"{total} vessel(s) have a segment to split, and a vessel split needs at least 3 "
            "(one each for train, validation and test): lower clean.min_points or "
            f"segments.min_duration_h, or {WIDEN}"
        )
    else:
        hint = (
            "a time split trains on the earlier months' vessels, validates on a share of them "
            "(split.validation_fraction) and tests on the newest month's: ingest more months, "
            'or use split.kind = "vessel"'
        )
    named = " and ".join(empty)
    has = "split has" if len(empty) == 1 else "splits have"
    raise NotEnoughData(f"the {named} {has} no vessel ({counts}): {hint}")
