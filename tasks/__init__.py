"""Pipeline stages: one module per stage, pure functions with a thin Prefect task over them."""

import os

# Set before Prefect or Great Expectations is imported anywhere: no telemetry, quiet logs,
# and a startup timeout that a fresh local Prefect server on 2 cores can meet.
_QUIET_OFFLINE_DEFAULTS = {
    "DO_NOT_TRACK": "1",
    "PREFECT_SERVER_ANALYTICS_ENABLED": "false",
    "PREFECT_LOGGING_LEVEL": "WARNING",
    "PREFECT_LOGGING_TO_API_ENABLED": "false",
    "PREFECT_SERVER_EPHEMERAL_STARTUP_TIMEOUT_SECONDS": "60",
    "GX_ANALYTICS_ENABLED": "false",
}
for _name, _value in _QUIET_OFFLINE_DEFAULTS.items():
    os.environ.setdefault(_name, _value)
