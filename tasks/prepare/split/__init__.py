"""The split: segments to train, validation and test, by vessel or by time."""
