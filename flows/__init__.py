"""Prefect flows and the command line: wiring only, the work lives in ``tasks``."""

import tasks  # noqa: F401  (sets the offline, quiet Prefect/GX defaults before Prefect loads)
