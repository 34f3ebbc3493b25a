"""Prepare: SQL cleaning and trips, interpolation, features, split and windows; gated, versioned."""
