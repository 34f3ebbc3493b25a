"""1-D CNN forecaster: convolutions over time with ReLU, flattened into a linear head."""

import torch
from torch import nn

from models.registry import ModelShape, register

BLOCKS = {"basic": 1, "complex": 3}
CHANNELS = 64


class ConvForecaster(nn.Module):
    """`blocks` same-padded Conv1d(kernel 3) + ReLU layers, then flatten and a linear head."""

    def __init__(self, *, blocks: int, shape: ModelShape) -> None:
        super().__init__()
        layers: list[nn.Module] = []
        for i in range(blocks):
            layers += [
                nn.Conv1d(shape.features if i == 0 else CHANNELS, CHANNELS, 3, padding=1),
                nn.ReLU(),
            ]
        self.body = nn.Sequential(*layers)
        self.head = nn.Linear(CHANNELS * shape.input_steps, shape.horizon * shape.outputs)
        self.horizon, self.outputs = shape.horizon, shape.outputs

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        features = self.body(x.transpose(1, 2))  # (B, C, T)
        return self.head(features.flatten(1)).view(-1, self.horizon, self.outputs)  # (B, H, O)


@register("cnn")
def cnn(shape: ModelShape, size: str) -> nn.Module:
    """CNN: 1 conv block (basic), 3 (complex), 64 channels."""
    return ConvForecaster(blocks=BLOCKS[size], shape=shape)
