"""One vocabulary of physics orders: the label marts store, the names tables show (the paper's),
the words sentences use."""

ORDER_LABELS = {0: "no physics", 1: "first order", 2: "second order"}  # fct_comparisons, charts
ORDER_NAMES = {0: "No PINN", 1: "First order", 2: "Second order"}  # the paper's table rows
ORDER_WORDS = {0: "no physics loss", 1: "first-order physics loss", 2: "second-order physics loss"}
SEED_MEAN = ", seed mean"  # an ensemble's (kind "ensemble") label after its order's


def order_label(physics_order: int, kind: str = "model") -> str:
    """A model's label in `fct_comparisons`: its order, and whether it is its seeds' mean."""
    return ORDER_LABELS[physics_order] + (SEED_MEAN if kind == "ensemble" else "")
