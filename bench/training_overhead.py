"""Benchmark the product's training loop against a bare PyTorch loop, per architecture.

For every architecture (basic size, the default's residual target in the course frame with
step and position inputs, order 1, λ 0.1, batch 256, one thread), on the NY Harbor windows:
`train_one` (the product's path: seeded batches, physics targets, clipping, validation loss
and ADE, early-stopping bookkeeping) against a bare loop over the same model and the same
tensors pre-loaded (randperm, slice, forward, loss, backward, clip, step; a no-grad validation
pass of the same size), interleaved, median epoch seconds. Target: bare / product ≥ 0.8.
Then the FLOPs of one training step per window, to show where each architecture's time goes,
and the Transformer against the LSTM (target ≤ 3× the LSTM's seconds per window).
Prints figures; asserts nothing.
"""

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

TRAIN_WINDOWS, VALIDATION_WINDOWS, BATCH = 8192, 2048, 256


def _spec(name: str, horizon: int):  # noqa: ANN202
    from tasks.runs.spec import RunSpec

    return RunSpec(name, "basic", 1, 0.1, horizon, seed=0, target="residual", frame="course",
                   step_inputs=True, position_inputs=True)  # fmt: skip


def _config(epochs: int):  # noqa: ANN202
    from tasks.config import TrainConfig

    return TrainConfig(
        epochs=epochs,
        patience=epochs + 1,
        batch_size=BATCH,
        learning_rate=3e-3,
        max_train_windows=TRAIN_WINDOWS,
        max_validation_windows=VALIDATION_WINDOWS,
    )


def product_epoch(windows: object, name: str, horizon: int, epochs: int, out: Path) -> float:
    """Median seconds of the product's epochs after the first (training plus validation)."""
    import polars as pl

    from tasks.train.train import train_one

    train_one(_spec(name, horizon), windows, _config(epochs), out)
    seconds = pl.read_parquet(out / "history.parquet")["seconds"].to_list()
    return statistics.median(seconds[1:])


def _bare_tensors(windows: object, spec: object, config: object) -> tuple:
    """x, y and physics offsets of the training and validation windows, pre-loaded."""
    from tasks.runs.run_data import encoding_for, load_split

    encoding = encoding_for(windows, spec)
    train = load_split(windows, "train", spec, config.max_train_windows, encoding)
    validation = load_split(windows, "validation", spec, config.validation_limit(), encoding)
    parts = [(s.encoded[0], s.encoded[1], s.targets.offsets) for s in (train, validation)]
    return parts[0], parts[1], encoding


def bare_epoch(windows: object, name: str, horizon: int, epochs: int) -> float:
    """Median seconds of a bare loop's epochs after the first, on the same model and tensors."""
    import torch

    from models.physics import PhysicsTargets, physics_loss
    from tasks.runs.forecasts import new_model
    from tasks.runs.objective import data_loss

    spec, config = _spec(name, horizon), _config(epochs)
    torch.manual_seed(0)
    torch.set_num_threads(1)
    (x, y, phy), (xv, yv, phyv), encoding = _bare_tensors(windows, spec, config)
    model, gain = new_model(spec, encoding), encoding.gain
    optimizer = torch.optim.Adam(model.parameters(), lr=config.learning_rate)
    seconds = []
    for _ in range(epochs):
        started = time.perf_counter()
        model.train()
        for idx in torch.randperm(len(x)).split(BATCH):
            pred = model(x[idx]) * gain  # (B, H, 2)
            loss = data_loss(pred, y[idx], "distance") + 0.1 * physics_loss(
                pred, PhysicsTargets(phy[idx])
            )
            optimizer.zero_grad(set_to_none=True)
            loss.backward()
            torch.nn.utils.clip_grad_norm_(model.parameters(), 1.0)
            optimizer.step()
        model.eval()
        with torch.no_grad():
            for start in range(0, len(xv), 1024):
                pred = model(xv[start : start + 1024]) * gain
                data_loss(pred, yv[start : start + 1024], "distance").item()
        seconds.append(time.perf_counter() - started)
    return statistics.median(seconds[1:])


def flops_per_window(windows: object, name: str, horizon: int) -> float:
    """FLOPs of one training step (forward and backward) per window."""
    from torch.utils.flop_counter import FlopCounterMode

    from tasks.runs.forecasts import new_model

    spec, config = _spec(name, horizon), _config(2)
    (x, y, _), _, encoding = _bare_tensors(windows, spec, config)
    model = new_model(spec, encoding)
    with FlopCounterMode(display=False) as counter:
        model(x[:BATCH]).square().mean().backward()
    return counter.get_total_flops() / BATCH + _fused_lstm_flops(model, x.shape[1])


def _fused_lstm_flops(model: object, steps: int) -> float:
    """The CPU's fused LSTM kernel is invisible to the FLOP counter: 4 gates of (in + hidden) ×
    hidden multiply-adds per step, forward and twice that backward, per window."""
    import torch

    lstms = [m for m in model.modules() if isinstance(m, torch.nn.LSTM)]
    return sum(3 * 2 * 4 * m.hidden_size * (m.input_size + m.hidden_size) * steps for m in lstms)


def main() -> None:
    from models import architectures
    from tests.prepared import prepare_ny_week

    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--epochs", type=int, default=3)
    parser.add_argument("--horizon", type=int, default=10)
    parser.add_argument("--repeats", type=int, default=2)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="vessel-pinn-bench-") as tmp:
        windows = prepare_ny_week(Path(tmp) / "data")
        names = architectures()
        product = {n: [] for n in names}
        bare = {n: [] for n in names}
        for repeat in range(args.repeats):  # interleaved, so drift on a shared machine hits all
            for name in names:
                out = Path(tmp) / f"{name}-{repeat}"
                product[name].append(product_epoch(windows, name, args.horizon, args.epochs, out))
                bare[name].append(bare_epoch(windows, name, args.horizon, args.epochs))
        _print(windows, names, product, bare, args)


def _print(windows: object, names: list[str], product: dict, bare: dict, args) -> None:  # noqa: ANN001
    print(
        f"{TRAIN_WINDOWS:,} training + {VALIDATION_WINDOWS:,} validation windows per epoch, "
        f"horizon {args.horizon}, batch {BATCH}, 1 thread; median of {args.repeats} interleaved "
        f"runs × {args.epochs - 1} timed epochs"
    )
    print(
        f"  {'architecture':<12} {'product s':>9} {'bare s':>7} {'bare/product':>12}  target ≥ 0.8"
    )
    per_window = {}
    for name in names:
        p, b = statistics.median(product[name]), statistics.median(bare[name])
        per_window[name] = p / TRAIN_WINDOWS
        verdict = "met" if b / p >= 0.8 else "missed"
        print(f"  {name:<12} {p:9.2f} {b:7.2f} {b / p:12.3f}  {verdict}")
    print(
        "\nwhere the time goes: FLOPs of a training step per window, and what the CPU made of them"
    )
    flops = {name: flops_per_window(windows, name, args.horizon) for name in names}
    for name in names:
        rate = flops[name] / per_window[name] / 1e9
        print(f"  {name:<12} {flops[name] / 1e6:8.2f} MFLOP/window  {rate:6.2f} GFLOP/s")
    if "transformer" in names and "lstm" in names:
        slower = per_window["transformer"] / per_window["lstm"]
        heavier = flops["transformer"] / flops["lstm"]
        verdict = "met" if slower <= 3 else "missed"
        print(
            f"  transformer / lstm: {slower:.2f}x the seconds per window (target ≤ 3: {verdict}), "
            f"{heavier:.2f}x the FLOPs"
        )


if __name__ == "__main__":
    main()
