"""Ingest: raw AIS dumps of any known source into the canonical monthly Parquet archive."""
