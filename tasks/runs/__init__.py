"""The run contract: a run, its folder, record, forecasts and regions, as later stages read them."""
