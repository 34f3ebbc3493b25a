"""What a data dir holds, across every stage: months, rows per stage, data version, runs, report."""
