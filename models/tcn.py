"""Temporal convolutional network: residual blocks of dilated causal convolutions."""

import torch
from torch import nn
from torch.nn import functional as F

from models.registry import ModelShape, register

DILATIONS = (1, 2, 4, 8, 16)
SETTINGS = {"basic": {"channels": 32, "convs": 1}, "complex": {"channels": 64, "convs": 2}}
KERNEL = 3


class CausalBlock(nn.Module):
    """`convs` dilated causal Conv1d + ReLU layers with a residual connection."""

    def __init__(self, *, in_channels: int, channels: int, dilation: int, convs: int) -> None:
        super().__init__()
        self.pad = (KERNEL - 1) * dilation
        self.convs = nn.ModuleList(
            nn.Conv1d(in_channels if i == 0 else channels, channels, KERNEL, dilation=dilation)
            for i in range(convs)
        )
        self.skip = (
            nn.Conv1d(in_channels, channels, 1) if in_channels != channels else nn.Identity()
        )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        out = x  # (B, C_in, T)
        for conv in self.convs:
            out = F.relu(conv(F.pad(out, (self.pad, 0))))  # (B, C, T): left padding keeps it causal
        return F.relu(out + self.skip(x))


class TCNForecaster(nn.Module):
    """One residual block per dilation 1, 2, 4, 8, 16; the last step feeds a linear head."""

    def __init__(self, *, channels: int, convs: int, shape: ModelShape) -> None:
        super().__init__()
        widths = (shape.features, *[channels] * len(DILATIONS))
        self.blocks = nn.Sequential(
            *(
                CausalBlock(in_channels=widths[i], channels=channels, dilation=d, convs=convs)
                for i, d in enumerate(DILATIONS)
            )
        )
        self.head = nn.Linear(channels, shape.horizon * shape.outputs)
        self.horizon, self.outputs = shape.horizon, shape.outputs

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        features = self.blocks(x.transpose(1, 2))  # (B, C, T)
        return self.head(features[:, :, -1]).view(-1, self.horizon, self.outputs)  # (B, H, O)


@register("tcn")
def tcn(shape: ModelShape, size: str) -> nn.Module:
    """TCN: dilations 1..16; 32 channels, 1 conv per block (basic); 64 channels, 2 (complex)."""
    return TCNForecaster(shape=shape, **SETTINGS[size])
