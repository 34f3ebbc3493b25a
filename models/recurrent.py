"""LSTM and GRU forecasters: stacked recurrent layers, the last state, a linear head."""

import torch
from torch import nn

from models.registry import ModelShape, register

HIDDEN = {"basic": (64,), "complex": (64, 32)}


class RecurrentForecaster(nn.Module):
    """Recurrent layers of the given widths (a separate module each, so widths may differ)."""

    def __init__(
        self, *, cell: type[nn.Module], widths: tuple[int, ...], shape: ModelShape
    ) -> None:
        super().__init__()
        sizes = (shape.features, *widths)
        self.layers = nn.ModuleList(
            cell(sizes[i], sizes[i + 1], batch_first=True) for i in range(len(widths))
        )
        self.head = nn.Linear(widths[-1], shape.horizon * shape.outputs)
        self.horizon, self.outputs = shape.horizon, shape.outputs

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        for layer in self.layers:
            x, _ = layer(x)  # (B, T, width)
        return self.head(x[:, -1]).view(-1, self.horizon, self.outputs)  # (B, H, O)


@register("lstm")
def lstm(shape: ModelShape, size: str) -> nn.Module:
    """LSTM: 1 layer of 64 (basic), 64 → 32 (complex)."""
    return RecurrentForecaster(cell=nn.LSTM, widths=HIDDEN[size], shape=shape)


@register("gru")
def gru(shape: ModelShape, size: str) -> nn.Module:
    """GRU: 1 layer of 64 (basic), 64 → 32 (complex)."""
    return RecurrentForecaster(cell=nn.GRU, widths=HIDDEN[size], shape=shape)
