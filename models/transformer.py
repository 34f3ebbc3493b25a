"""Encoder-only Transformer forecaster with sinusoidal positional encoding."""

import math

import torch
from torch import nn

from models.registry import ModelShape, register

D_MODEL, HEADS, FEED_FORWARD, DROPOUT = 128, 4, 256, 0.1
LAYERS = {"basic": 2, "complex": 4}


def sinusoidal_encoding(steps: int, width: int) -> torch.Tensor:
    """Vaswani et al.'s fixed positional encoding, shape (steps, width)."""
    position = torch.arange(steps).unsqueeze(1)
    scale = torch.exp(torch.arange(0, width, 2) * (-math.log(10_000.0) / width))
    table = torch.zeros(steps, width)
    table[:, 0::2], table[:, 1::2] = torch.sin(position * scale), torch.cos(position * scale)
    return table


class TransformerForecaster(nn.Module):
    """Project features to d_model, add positions, encode, read the last step into a linear head."""

    def __init__(self, *, layers: int, shape: ModelShape) -> None:
        super().__init__()
        self.embed = nn.Linear(shape.features, D_MODEL)
        self.register_buffer("positions", sinusoidal_encoding(shape.input_steps, D_MODEL))
        block = nn.TransformerEncoderLayer(D_MODEL, HEADS, FEED_FORWARD, DROPOUT, batch_first=True)
        self.encoder = nn.TransformerEncoder(block, layers, enable_nested_tensor=False)
        self.head = nn.Linear(D_MODEL, shape.horizon * shape.outputs)
        self.horizon, self.outputs = shape.horizon, shape.outputs

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        encoded = self.encoder(self.embed(x) + self.positions)  # (B, T, D)
        return self.head(encoded[:, -1]).view(-1, self.horizon, self.outputs)  # (B, H, O)


@register("transformer")
def transformer(shape: ModelShape, size: str) -> nn.Module:
    """Transformer encoder (d_model 128, 4 heads, ff 256, dropout 0.1): 2 layers, 4 (complex)."""
    return TransformerForecaster(layers=LAYERS[size], shape=shape)
