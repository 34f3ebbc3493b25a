"""Every registered architecture and size: the forward contract, a backward pass, its size."""

import re

import pytest
import torch

from models import ARCHITECTURE_NAMES, architectures, build_model, count_parameters
from models.ensemble import SeedMean, member_count
from models.registry import SIZES, ModelShape, zero_head
from tests.conftest import REPO


def readme_counts() -> dict[tuple[str, str], list[int]]:
    rows = re.findall(
        r"^\| `(\w+)` \| (basic|complex) \|[^|]*\| ([\d,]+) \| ([\d,]+) \| ([\d,]+) \|$",
        (REPO / "docs" / "models.md").read_text(),
        re.M,
    )
    return {(a, s): [int(n.replace(",", "")) for n in ns] for a, s, *ns in rows}


def test_registry_lists_the_six_architectures():
    assert architectures() == ("lstm", "gru", "cnn", "convlstm", "tcn", "transformer")
    assert architectures() == ARCHITECTURE_NAMES  # what a config is checked against, sans torch
    with pytest.raises(KeyError, match="unknown architecture 'rnn'"):
        build_model("rnn", "basic", ModelShape(15, 5, 6))


@pytest.mark.parametrize("size", SIZES)
@pytest.mark.parametrize("name", ["lstm", "gru", "cnn", "convlstm", "tcn", "transformer"])
def test_contract_backward_and_parameter_count(name, size):
    torch.manual_seed(0)
    counts = readme_counts()
    for h, horizon in enumerate((5, 10, 15)):
        model = build_model(name, size, ModelShape(15, horizon, 6))
        x = torch.randn(4, 15, 6)
        y = model(x)
        assert tuple(y.shape) == (4, horizon, 2)
        y.pow(2).mean().backward()
        grads = [p.grad for p in model.parameters()]
        assert all(g is not None and torch.isfinite(g).all() for g in grads)
        assert any(g.abs().sum() > 0 for g in grads)
        assert count_parameters(model) == counts[(name, size)][h]


@pytest.mark.parametrize("name", ["lstm", "gru", "cnn", "convlstm", "tcn", "transformer"])
def test_input_width_comes_from_the_shape_and_a_zeroed_head_outputs_zero(name):
    model = zero_head(build_model(name, "basic", ModelShape(15, 10, 7)))
    y = model(torch.randn(3, 15, 7))  # (B, T, 7): the relative targets' inputs
    assert tuple(y.shape) == (3, 10, 2) and torch.equal(y, torch.zeros_like(y))
    with pytest.raises(RuntimeError):
        model(torch.randn(3, 15, 6))


def test_a_seed_ensemble_is_its_members_mean_and_its_weights_say_how_many():
    shape = ModelShape(15, 10, 7)
    members = []
    for seed in (0, 1, 2):
        torch.manual_seed(seed)
        members.append(build_model("gru", "basic", shape).eval())
    ensemble = SeedMean(members).eval()
    x = torch.randn(4, 15, 7)
    with torch.no_grad():
        mean = torch.stack([m(x) for m in members]).mean(dim=0)
        assert torch.allclose(ensemble(x), mean, atol=1e-6)
        assert not torch.allclose(members[0](x), members[1](x))
    assert member_count(ensemble.state_dict()) == 3
    assert member_count(members[0].state_dict()) == 0
    with pytest.raises(ValueError, match="at least one member"):
        SeedMean([])
