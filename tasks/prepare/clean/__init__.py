"""Cleaning: the SQL stages from staged positions to trips, incremental by month, and jumps."""
