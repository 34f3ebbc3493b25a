"""Predicting: the next positions of every vessel in a new dump, with a trained run."""
