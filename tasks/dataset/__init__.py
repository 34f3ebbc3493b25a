"""The contract between prepare and every later stage: what a data version is and holds."""
