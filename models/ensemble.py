"""The mean of several trained models' outputs: a seed ensemble with the one forward contract."""

from collections.abc import Sequence

import torch
from torch import nn

MEMBERS = "members."  # the state-dict prefix of an ensemble's weights


class SeedMean(nn.Module):
    """Several models of one spec (different seeds), their outputs averaged."""

    def __init__(self, members: Sequence[nn.Module]) -> None:
        super().__init__()
        if not members:
            raise ValueError("an ensemble needs at least one member")
        self.members = nn.ModuleList(members)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """x[B, W_in, F] → y[B, W_out, C]: the members' mean."""
        outputs = torch.stack([member(x) for member in self.members])  # [M, B, W_out, C]
        return outputs.mean(dim=0)


def member_count(state: dict[str, torch.Tensor]) -> int:
    """How many members an ensemble's state dict holds; 0 for a single model's."""
    indices = {key.split(".")[1] for key in state if key.startswith(MEMBERS)}
    return len(indices)
