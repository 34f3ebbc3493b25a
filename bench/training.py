"""Benchmark training on the NY Harbor windows: seconds per epoch by physics order, samples/s.

LSTM basic with no physics, order 1 and order 2, for the paper's absolute targets and for
offset targets, in the same run on one thread (targets: each order ≤ 1.10× the no-physics epoch
of the same target), then samples/s of every architecture × size, then samples/s of epochs
drawn from the whole pool (`[train] epoch_windows`) against a pool capped to the same count
(`max_train_windows`). Prints figures; asserts nothing.
"""

import argparse
import statistics
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))


def epoch_seconds(train_one, spec, windows, config, out: Path) -> float:
    import polars as pl

    train_one(spec, windows, config, out)
    seconds = pl.read_parquet(out / "history.parquet")["seconds"].to_list()
    return statistics.median(seconds[1:] if len(seconds) > 1 else seconds)


def _physics_cost(windows: object, args: argparse.Namespace, work: Path) -> None:
    """Median epoch seconds of each physics order and target, against no physics."""
    from tasks.config import TrainConfig
    from tasks.dataset.window_dataset import WindowDataset
    from tasks.runs.spec import RunSpec
    from tasks.train.train import train_one

    # patience above the epoch count: every run does every epoch
    config = TrainConfig(epochs=args.epochs, patience=args.epochs + 1, max_validation_windows=2000)
    targets = ("absolute", "offset")
    samples = {(t, order): [] for t in targets for order in (0, 1, 2)}
    for repeat in range(args.repeats):  # interleaved, so drift on a shared machine hits all
        for target, order in samples:
            spec = RunSpec("lstm", "basic", order, 0.1, args.horizon, seed=0, target=target)
            out = work / f"{target}-order{order}-{repeat}"
            samples[target, order].append(epoch_seconds(train_one, spec, windows, config, out))
    per_order = {key: statistics.median(values) for key, values in samples.items()}
    n_train = len(WindowDataset(Path(windows.folder), "train", args.horizon, windows.input_steps))
    print(
        f"LSTM basic, {n_train:,} training windows, horizon {args.horizon}, 1 thread; median "
        f"epoch of {args.repeats} interleaved runs × {args.epochs - 1} timed epochs:"
    )
    names = {0: "no physics", 1: "order 1 (Euler + midpoint)", 2: "order 2 (Heun)"}
    for (target, order), seconds in per_order.items():
        ratio = seconds / per_order[target, 0]
        label = f"{target:<9} {names[order]}"
        print(f"  {label:<38} {seconds:6.2f} s  ({ratio:.3f}x; target ≤ 1.10)")
    offset_cost = per_order["offset", 0] / per_order["absolute", 0]
    print(f"  offset vs absolute targets, no physics: {offset_cost:.2f}x per epoch")


def _throughput(windows: object, horizon: int, work: Path) -> None:
    """Training samples per second of every architecture and size."""
    from models import architectures
    from tasks.config import TrainConfig
    from tasks.runs.spec import RunSpec
    from tasks.train.train import train_one

    capped = TrainConfig(epochs=2, patience=3, max_train_windows=4000, max_validation_windows=500)
    print("\nsamples/s (training, batch 32, 1 thread, order 1):")
    for name in architectures():
        for size in ("basic", "complex"):
            spec = RunSpec(name, size, 1, 0.1, horizon, seed=0)
            seconds = epoch_seconds(train_one, spec, windows, capped, work / f"{name}-{size}")
            print(f"  {name:<12} {size:<8} {4000 / seconds:8,.0f}")


def _sampled_epochs(windows: object, horizon: int, repeats: int, work: Path) -> None:
    """Samples/s when each epoch draws N windows of the pool, against a pool of N."""
    from tasks.config import TrainConfig
    from tasks.runs.spec import RunSpec
    from tasks.train.train import train_one

    n, common = 8000, {"epochs": 4, "patience": 5, "max_validation_windows": 1000}
    configs = {
        "pool capped at 8,000 (max_train_windows)": TrainConfig(max_train_windows=n, **common),
        "8,000 drawn per epoch (epoch_windows)": TrainConfig(epoch_windows=n, **common),
    }
    rates: dict[str, list[float]] = {name: [] for name in configs}
    spec = RunSpec("lstm", "basic", 1, 0.1, horizon, seed=0)
    for repeat in range(repeats):  # interleaved
        for k, (name, config) in enumerate(configs.items()):
            seconds = epoch_seconds(
                train_one, spec, windows, config, work / f"sampled-{k}-{repeat}"
            )
            rates[name].append(n / seconds)
    print(f"\nsamples/s, LSTM basic order 1, median of {repeats} interleaved runs × 3 epochs:")
    medians = {name: statistics.median(values) for name, values in rates.items()}
    for name, rate in medians.items():
        print(f"  {name:<44} {rate:8,.0f}")
    capped, drawn = medians.values()
    print(f"  drawn / capped: {capped and drawn / capped:.3f}x (target: unchanged, ~1.00)")


def main() -> None:
    from tests.prepared import prepare_ny_week

    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--epochs", type=int, default=4)
    parser.add_argument("--horizon", type=int, default=10)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--parts", default="physics,throughput,sampled")
    args = parser.parse_args()
    parts = set(args.parts.split(","))
    with tempfile.TemporaryDirectory(prefix="vessel-pinn-bench-") as tmp:
        work = Path(tmp)
        windows = prepare_ny_week(work / "data")
        if "physics" in parts:
            _physics_cost(windows, args, work)
        if "throughput" in parts:
            _throughput(windows, args.horizon, work)
        if "sampled" in parts:
            _sampled_epochs(windows, args.horizon, args.repeats, work)


if __name__ == "__main__":
    main()
