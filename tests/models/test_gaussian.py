"""The Gaussian head: always a valid covariance, an exact likelihood, and it learns the noise."""

import math

import numpy as np
import pytest
import torch

from models import architectures, build_model
from models.gaussian import covariance, forecast, mahalanobis2, nll_per_step
from models.registry import ModelShape


@pytest.mark.parametrize("magnitude", [1e-3, 1.0, 30.0, 1e4])
def test_the_covariance_is_positive_definite_for_any_raw_output(magnitude):
    raw = torch.randn(4096, 15, 5, generator=torch.Generator().manual_seed(0)) * magnitude
    raw[:4, :, 2:] = torch.tensor([-1e6, 1e6, -1e6])  # the extremes: floors, |ρ| at its bound
    raw[4:8, :, 2:] = torch.tensor([1e6, -1e6, 1e6])
    mean, chol = forecast(raw, gain=3.0)  # float32, as trained
    assert (chol[..., 0] > 0).all() and (chol[..., 2] > 0).all()  # L's diagonal: Σ = L Lᵀ ≻ 0
    assert torch.isfinite(nll_per_step(mean, chol, torch.zeros_like(mean))).all()
    sigma = covariance(chol.double())
    assert (torch.linalg.det(sigma) > 0).all()
    correlation = sigma[..., 0, 1] / torch.sqrt(sigma[..., 0, 0] * sigma[..., 1, 1])
    assert (correlation.abs() <= 0.99 + 1e-6).all()  # float32 rounding of 0.99
    moderate = raw.abs().amax(dim=(1, 2)) < 60  # well inside float range: Cholesky succeeds
    torch.linalg.cholesky(sigma[moderate])


def test_the_likelihood_is_the_bivariate_normal_density():
    generator = torch.Generator().manual_seed(1)
    mean, y = torch.randn(64, 3, 2, generator=generator), torch.randn(64, 3, 2, generator=generator)
    raw = torch.cat([mean, torch.randn(64, 3, 3, generator=generator)], dim=-1).double()
    mean, chol = forecast(raw, gain=1.0)
    sigma = covariance(chol)
    reference = torch.distributions.MultivariateNormal(mean, covariance_matrix=sigma)
    assert torch.allclose(nll_per_step(mean, chol, y.double()), -reference.log_prob(y.double()))
    delta = (y.double() - mean).unsqueeze(-1)
    direct = (delta.transpose(-1, -2) @ torch.linalg.inv(sigma) @ delta)[..., 0, 0]
    assert torch.allclose(mahalanobis2(y.double() - mean, chol), direct)


@pytest.mark.parametrize("name", architectures())
def test_every_architecture_builds_a_gaussian_head(name):
    model = build_model(name, "basic", ModelShape(15, 10, 7, outputs=5))
    assert model(torch.zeros(3, 15, 7)).shape == (3, 10, 5)


def test_a_trained_gaussian_head_recovers_the_noise_scale():
    """y = 2x + noise with sd 0.3 along and 1.2 across, correlated 0.5: the fitted covariance."""
    torch.manual_seed(0)
    n, sd = 8_000, np.array([0.3, 1.2])
    x = torch.randn(n, 1)
    correlation = (
        torch.tensor([[1.0, 0.5], [0.5, 1.0]]) * torch.from_numpy(np.outer(sd, sd)).float()
    )
    noise = torch.distributions.MultivariateNormal(torch.zeros(2), correlation).sample((n,))
    y = (2 * x + noise).unsqueeze(1)  # (n, 1, 2)
    model = torch.nn.Linear(1, 5)
    optimizer = torch.optim.LBFGS(model.parameters(), max_iter=200, line_search_fn="strong_wolfe")

    def closure() -> torch.Tensor:
        optimizer.zero_grad()
        mean, chol = forecast(model(x).unsqueeze(1), gain=1.0)
        loss = nll_per_step(mean, chol, y).mean()
        loss.backward()
        return loss

    optimizer.step(closure)  # full-batch: the likelihood's optimum, not an optimiser's noise
    with torch.no_grad():
        _, chol = forecast(model(torch.zeros(1, 1)).unsqueeze(1), gain=1.0)
        fitted = covariance(chol)[0, 0].numpy()
    assert np.sqrt(np.diag(fitted)) == pytest.approx(sd, rel=0.10)
    assert fitted[0, 1] / math.sqrt(fitted[0, 0] * fitted[1, 1]) == pytest.approx(0.5, abs=0.05)


@pytest.mark.parametrize("name", architectures())
def test_a_detached_covariance_moves_only_the_head(name):
    from models.gaussian import CovarianceFromDetached

    model = build_model(name, "basic", ModelShape(15, 4, 7, outputs=5))
    plain = model(torch.ones(2, 15, 7)).detach()
    model.head = CovarianceFromDetached(model.head, 4)
    model.eval()
    out = model(torch.ones(2, 15, 7))
    if name != "transformer":  # dropout in training mode aside, the same outputs
        assert torch.allclose(out, plain, atol=1e-6)
    out[..., 2:].sum().backward()  # a loss of the covariance outputs alone
    body = [p for n, p in model.named_parameters() if not n.startswith("head.")]
    assert all(p.grad is None or not p.grad.any() for p in body)
    assert model.head.weight.grad.abs().sum() > 0
    assert set(model.state_dict()) >= {"head.weight", "head.bias"}
