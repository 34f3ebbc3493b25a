"""Cleaning, shared by prepare and predict: staged positions to trips, by month, as tracks."""
