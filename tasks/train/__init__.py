"""Train: the grid of runs, their training and records, evaluation and the comparison marts."""
