"""Trip points: trips interpolated in vessel buckets, kept in a cache between prepares."""
