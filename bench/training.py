"""Benchmark training on the NY Harbor windows: seconds per epoch by physics order, samples/s.

LSTM basic with no physics, order 1 and order 2 in the same run on one thread (targets: each
order ≤ 1.10× the no-physics epoch), then samples/s of every architecture × size. Prints
figures; asserts nothing.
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


def main() -> None:
    from models import architectures
    from tasks.config import TrainConfig
    from tasks.datasets import WindowDataset
    from tasks.train import RunSpec, train_one
    from tests.prepared import prepare_ny_week

    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--epochs", type=int, default=4)
    parser.add_argument("--horizon", type=int, default=10)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="vessel-pinn-bench-") as tmp:
        work = Path(tmp)
        windows = prepare_ny_week(work / "data")
        # patience above the epoch count: every run does every epoch
        config = TrainConfig(
            epochs=args.epochs, patience=args.epochs + 1, max_validation_windows=2000
        )
        samples = {0: [], 1: [], 2: []}
        for repeat in range(args.repeats):  # interleaved, so drift on a shared machine hits all
            for order in samples:
                spec = RunSpec("lstm", "basic", order, 0.1, args.horizon, seed=0)
                out = work / f"order{order}-{repeat}"
                samples[order].append(epoch_seconds(train_one, spec, windows, config, out))
        per_order = {order: statistics.median(values) for order, values in samples.items()}
        n_train = len(
            WindowDataset(Path(windows.folder), "train", args.horizon, windows.input_steps)
        )
        print(
            f"LSTM basic, {n_train:,} training windows, horizon {args.horizon}, 1 thread; median "
            f"epoch of {args.repeats} interleaved runs × {args.epochs - 1} timed epochs:"
        )
        for order, seconds in per_order.items():
            label = {0: "no physics", 1: "order 1 (Euler + midpoint)", 2: "order 2 (Heun)"}[order]
            print(f"  {label:<28} {seconds:6.2f} s  ({seconds / per_order[0]:.3f}x; target ≤ 1.10)")
        capped = TrainConfig(
            epochs=2, patience=3, max_train_windows=4000, max_validation_windows=500
        )
        print("\nsamples/s (training, batch 32, 1 thread, order 1):")
        for name in architectures():
            for size in ("basic", "complex"):
                spec = RunSpec(name, size, 1, 0.1, args.horizon, seed=0)
                seconds = epoch_seconds(train_one, spec, windows, capped, work / f"{name}-{size}")
                print(f"  {name:<12} {size:<8} {4000 / seconds:8,.0f}")


if __name__ == "__main__":
    main()
