"""ConvLSTM forecaster (Shi et al. 2015, as Keras' ConvLSTM1D): LSTM gates are 1-D convolutions."""

import torch
from torch import nn

from models.registry import ModelShape, register

FILTERS = {"basic": (64,), "complex": (64, 32)}
KERNEL = 3


class ConvLSTMCell(nn.Module):
    """One ConvLSTM layer over the feature axis: input-to-state and state-to-state convolutions."""

    def __init__(self, *, in_channels: int, filters: int) -> None:
        super().__init__()
        self.filters = filters
        self.gates = nn.Conv1d(in_channels + filters, 4 * filters, KERNEL, padding=KERNEL // 2)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        batch, steps, _, length = x.shape  # (B, T, C_in, F)
        h = x.new_zeros(batch, self.filters, length)
        c = torch.zeros_like(h)
        outputs = []
        for t in range(steps):
            i, f, g, o = self.gates(torch.cat([x[:, t], h], dim=1)).chunk(
                4, dim=1
            )  # (B, filters, F) each
            c = torch.sigmoid(f) * c + torch.sigmoid(i) * torch.tanh(g)
            h = torch.sigmoid(o) * torch.tanh(c)
            outputs.append(h)
        return torch.stack(outputs, dim=1)  # (B, T, filters, F)


class ConvLSTMForecaster(nn.Module):
    """Stacked ConvLSTM layers over the 6 features as a 1-D signal; last state to a linear head."""

    def __init__(self, *, filters: tuple[int, ...], shape: ModelShape) -> None:
        super().__init__()
        channels = (1, *filters)
        self.layers = nn.ModuleList(
            ConvLSTMCell(in_channels=channels[i], filters=channels[i + 1])
            for i in range(len(filters))
        )
        self.head = nn.Linear(filters[-1] * shape.features, shape.horizon * shape.outputs)
        self.horizon, self.outputs = shape.horizon, shape.outputs

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        states = x.unsqueeze(2)  # (B, T, 1, F)
        for layer in self.layers:
            states = layer(states)  # (B, T, filters, F)
        return self.head(states[:, -1].flatten(1)).view(-1, self.horizon, self.outputs)  # (B, H, O)


@register("convlstm")
def convlstm(shape: ModelShape, size: str) -> nn.Module:
    """ConvLSTM: 1 layer of 64 filters (basic), 64 → 32 (complex), kernel 3."""
    return ConvLSTMForecaster(filters=FILTERS[size], shape=shape)
