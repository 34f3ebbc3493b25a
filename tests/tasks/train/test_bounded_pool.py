"""A training pool larger than the epochs draw is encoded batch by batch, to the same tensors."""

from dataclasses import replace

import torch

from tasks.runs.run_data import batches, encoding_for, load_split
from tasks.runs.spec import RunSpec

HEUN = RunSpec("lstm", "basic", 2, 0.1, 10, 0, target="residual", frame="course")
HEUN = replace(HEUN, step_inputs=True, position_inputs=True)


def test_a_pool_the_epochs_cannot_draw_is_encoded_per_batch_to_the_same_tensors(ny_windows):
    encoding = encoding_for(ny_windows, HEUN)
    once = load_split(ny_windows, "train", HEUN, None, encoding)
    drawn = load_split(ny_windows, "train", HEUN, None, encoding, draws=len(once.rows) // 4)
    assert once.encoded is not None and once.targets is not None  # the pool fits: encoded once
    assert (
        drawn.encoded is None
        and drawn.targets is None
        and drawn.physics == (2, "small_angle", "hold")
    )
    order = torch.randperm(len(once.rows), generator=torch.Generator().manual_seed(0))[:700]
    pairs = zip(
        batches(once, order, 128, encoding, "cpu"),
        batches(drawn, order, 128, encoding, "cpu"),
        strict=True,
    )
    seen = 0
    for (x, y, state, targets), (x2, y2, state2, targets2) in pairs:
        assert torch.equal(x, x2) and torch.equal(y, y2) and torch.equal(state, state2)
        assert torch.equal(targets.offsets, targets2.offsets)
        seen += len(x)
    assert seen == 700
