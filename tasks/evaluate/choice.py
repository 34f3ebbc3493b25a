"""The verdict's model, chosen on validation with intervals over vessels (`fct_verdict_choice`).

The lowest validation ADE of one split misleads where the validation vessels are few or one of
them holds most windows: a model that learnt something about those vessels wins by a point that
says nothing about the next region. So each candidate is scored per validation vessel; the best
is still the lowest validation ADE (windows weighted, as the report's test ADE), but a candidate
ties with it unless its paired difference is clearly above 0: a 95 % normal interval clustered by
vessel, with at least three effective vessels ((Σ w)² / Σ w² of their window weights). Among the
tied, the verdict takes the seed ensemble, then the model with the fewest inputs (no context),
then the lowest validation ADE: the more variable model must earn its place, not win by a point.
And the chosen model must beat the best baseline on validation the same way, else the verdict is
the baseline itself: on data too thin to show that a model helps, the product says to use the
rule that needs no training.
"""

from collections.abc import Iterator
from contextlib import contextmanager

import duckdb
import pyarrow as pa

from tasks import warehouse

CHOICE_Z = 1.96  # the normal 95 % interval over vessels
CHOICE_MIN_VESSELS = 3  # fewer effective validation vessels: no difference can be clear
KEYS = {"horizon": pa.int32(), "kind": pa.string(), "architecture": pa.string()}
KEYS |= {"size": pa.string(), "target": pa.string(), "context": pa.string()}
KEYS |= {"physics_order": pa.int32(), "lam": pa.float64()}
KEYS |= {"baseline": pa.string(), "beats_baseline": pa.bool_()}


def build_choice(con: duckdb.DuckDBPyConnection) -> int:
    """Rebuild `fct_verdict_choice` from the selected runs and their validation vessels; its
    rows (one per horizon that has validation vessels)."""
    params = {"z": CHOICE_Z, "min_vessels": CHOICE_MIN_VESSELS}
    return warehouse.build(con, "fct_verdict_choice", params)


@contextmanager
def recorded_choice(con: duckdb.DuckDBPyConnection) -> Iterator[None]:
    """`fct_verdict_choice` as queries read it; a warehouse evaluated before it existed gets an
    empty one for the while (registered, so a read-only connection too): its verdicts are then
    the lowest validation ADE, as they were when it was evaluated."""
    if warehouse.has_relation(con, "fct_verdict_choice"):
        yield
        return
    con.register("fct_verdict_choice", pa.table({k: pa.array([], t) for k, t in KEYS.items()}))
    try:
        yield
    finally:
        con.unregister("fct_verdict_choice")
