"""Results as files other tools open: GeoParquet and GeoJSON."""
