"""Train: plans the grid of runs and fits each one; every trained run is a `tasks.runs` folder."""
