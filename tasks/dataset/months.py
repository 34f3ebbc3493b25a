"""Which months of the data are partial: fewer positions than a share of the median month."""

import statistics
from collections.abc import Mapping


def partial_months(positions: Mapping[str, int], fraction: float) -> dict[str, float]:
    """Months holding fewer positions than `fraction` of the median month, each with its share
    of it (a local-time dump's last hours spill into the next UTC month). The median of an
    even count is the upper middle month: of a month and its sliver, the month."""
    if not positions:
        return {}
    median = float(statistics.median_high(positions.values()))
    return {m: n / median for m, n in sorted(positions.items()) if n < fraction * median}
