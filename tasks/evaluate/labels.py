"""One vocabulary of physics orders: the label marts store, the names tables show (the paper's),
the words sentences use."""

ORDER_LABELS = {0: "no physics", 1: "first order", 2: "second order"}  # fct_comparisons, charts
ORDER_NAMES = {0: "No PINN", 1: "First order", 2: "Second order"}  # the paper's table rows
ORDER_WORDS = {0: "no physics loss", 1: "first-order physics loss", 2: "second-order physics loss"}
