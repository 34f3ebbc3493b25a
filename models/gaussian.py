"""The Gaussian output: per step a mean and a 2×2 covariance through its Cholesky factor.

A gaussian model's raw output per step is 5 numbers: the mean (2) and (a, c, b), the standard
deviations σ₁ = softplus(a) + ε, σ₂ = softplus(b) + ε and the correlation ρ = 0.99 tanh(c), held
as the lower Cholesky factor L = [[σ₁, 0], [ρ σ₂, σ₂ √(1 − ρ²)]]: its diagonal is positive, so
Σ = L Lᵀ is positive definite for every input, and |ρ| ≤ 0.99 keeps it well conditioned.
Everything scales with the target's gain: the mean and L alike.
"""

import math

import torch
import torch.nn.functional as F
from torch import nn

POINT_OUTPUTS, GAUSSIAN_OUTPUTS = 2, 5
MIN_SD = 1e-4  # ε of the standard deviations, in the model's standardised output units
MAX_CORR = 0.99


def outputs_per_step(output: str) -> int:
    """O of `y[B, H, O]`: 2 for a `point` model, 5 for a `gaussian` one."""
    return GAUSSIAN_OUTPUTS if output == "gaussian" else POINT_OUTPUTS


def forecast(raw: torch.Tensor, gain: float) -> tuple[torch.Tensor, torch.Tensor | None]:
    """Raw outputs (B, H, O) → the mean (B, H, 2) and, for O = 5, the Cholesky factor as
    (l11, l21, l22) (B, H, 3), both times `gain`; a point model's factor is None."""
    mean = raw[..., :2] * gain  # (B, H, 2)
    if raw.shape[-1] == POINT_OUTPUTS:
        return mean, None
    sd1 = F.softplus(raw[..., 2]) + MIN_SD
    sd2 = F.softplus(raw[..., 4]) + MIN_SD
    rho = MAX_CORR * torch.tanh(raw[..., 3])
    chol = torch.stack([sd1, rho * sd2, sd2 * torch.sqrt(1 - rho.square())], dim=-1)
    return mean, chol * gain  # (B, H, 3)


def mahalanobis2(delta: torch.Tensor, chol: torch.Tensor) -> torch.Tensor:
    """δᵀ Σ⁻¹ δ (B, H) of offsets δ (B, H, 2) under Σ = L Lᵀ, L as (l11, l21, l22) (B, H, 3)."""
    z1 = delta[..., 0] / chol[..., 0]
    z2 = (delta[..., 1] - chol[..., 1] * z1) / chol[..., 2]
    return z1.square() + z2.square()


def nll_per_step(mean: torch.Tensor, chol: torch.Tensor, y: torch.Tensor) -> torch.Tensor:
    """The bivariate Gaussian's negative log-likelihood of `y` (B, H, 2), per window and step."""
    log_det = torch.log(chol[..., 0]) + torch.log(chol[..., 2])  # ½ log det Σ
    return math.log(2 * math.pi) + log_det + 0.5 * mahalanobis2(y - mean, chol)  # (B, H)


def covariance(chol: torch.Tensor) -> torch.Tensor:
    """Σ = L Lᵀ (B, H, 2, 2) of the factor (l11, l21, l22) (B, H, 3)."""
    l11, l21, l22 = chol.unbind(-1)
    zero = torch.zeros_like(l11)
    lower = torch.stack([torch.stack([l11, zero], -1), torch.stack([l21, l22], -1)], -2)
    return lower @ lower.transpose(-1, -2)


class CovarianceFromDetached(nn.Module):
    """A model's linear head whose covariance outputs read its features detached: the likelihood
    shapes the covariance without moving the body the mean learns through. Same parameters
    (`weight`, `bias`) and outputs as the head it wraps."""

    def __init__(self, head: nn.Linear, horizon: int) -> None:
        super().__init__()
        self.weight, self.bias, self.horizon = head.weight, head.bias, horizon

    def forward(self, features: torch.Tensor) -> torch.Tensor:
        out = F.linear(features, self.weight, self.bias).view(-1, self.horizon, GAUSSIAN_OUTPUTS)
        cov = F.linear(features.detach(), self.weight, self.bias)
        cov = cov.view(-1, self.horizon, GAUSSIAN_OUTPUTS)[..., 2:]  # (B, H, 3)
        return torch.cat([out[..., :2], cov], dim=-1).flatten(1)  # (B, H × 5)
