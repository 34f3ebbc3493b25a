"""Report: the HTML comparison report, its tables and charts, the verdicts and `status`."""
