"""Evaluation: baselines and models scored on the test windows, metric marts, paired comparisons."""
