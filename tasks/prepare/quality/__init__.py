"""Data-quality gates: Great Expectations suites and exact checks between the stages."""
