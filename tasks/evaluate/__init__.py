"""Evaluation: scores forecasters that exist (baselines, models rescored at shorter horizons, seed
ensembles) on the test windows, the metric marts and the paired comparisons."""
