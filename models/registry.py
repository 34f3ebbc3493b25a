"""The architecture registry: a name and a size to a module with one forward contract."""

from collections.abc import Callable
from dataclasses import dataclass

import torch
from torch import nn

SIZES = ("basic", "complex")


@dataclass(frozen=True)
class ModelShape:
    """What every architecture is built for: `x[B, input_steps, features] → y[B, horizon, O]`,
    O = 2 (a point: the position) or 5 (a Gaussian: its mean and Cholesky factor)."""

    input_steps: int
    horizon: int
    features: int
    outputs: int = 2


Builder = Callable[[ModelShape, str], nn.Module]
_REGISTRY: dict[str, Builder] = {}


def register(name: str) -> Callable[[Builder], Builder]:
    """Register `builder(shape, size)` under `name`."""

    def add(builder: Builder) -> Builder:
        _REGISTRY[name] = builder
        return builder

    return add


def architectures() -> tuple[str, ...]:
    """Every registered architecture name, in registration order."""
    return tuple(_REGISTRY)


def build_model(name: str, size: str, shape: ModelShape) -> nn.Module:
    """Instantiate a registered architecture; unknown names and sizes fail here, by name."""
    if name not in _REGISTRY:
        raise KeyError(f"unknown architecture {name!r}; known: {', '.join(_REGISTRY)}")
    if size not in SIZES:
        raise KeyError(f"unknown size {size!r}; known: {', '.join(SIZES)}")
    return _REGISTRY[name](shape, size)


def zero_head(model: nn.Module) -> nn.Module:
    """Zero the output layer (every architecture names it `head`): the model then outputs 0."""
    nn.init.zeros_(model.head.weight)
    nn.init.zeros_(model.head.bias)
    return model


def offset_by_inputs(model: nn.Module, first: int, horizon: int) -> nn.Module:
    """Add to the model's mean (B, H, 2) the forecast its inputs carry in columns `first` …
    `first + 2H` of the last input step (output units): a zero head then forecasts that, and the
    model learns only what it gets wrong. The weights are unchanged (a forward hook)."""

    def add(_: nn.Module, inputs: tuple[torch.Tensor, ...], raw: torch.Tensor) -> torch.Tensor:
        x = inputs[0]  # (B, W_in, F)
        carried = x[:, -1, first : first + 2 * horizon].reshape(len(x), horizon, 2)  # (B, H, 2)
        return torch.cat([raw[..., :2] + carried, raw[..., 2:]], dim=-1)  # (B, H, O)

    model.register_forward_hook(add)
    return model


def count_parameters(model: nn.Module) -> int:
    """Trainable parameters."""
    return sum(p.numel() for p in model.parameters() if p.requires_grad)
