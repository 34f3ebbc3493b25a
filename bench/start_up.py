"""Benchmark how long commands take to start and answer, as a user runs them.

Ingests and prepares the bundled sample with the smoke config into a temporary data dir, then
times each read-only command and a `prepare` with nothing new, as subprocesses (median of
`--repeats`), against a bare `python -c pass` and the full prepare of the same run. Targets:
`status` ≤ 1.5 s, a no-op `prepare` ≤ 3 s; read-only commands import neither Prefect nor
Great Expectations (tests/flows/test_read_only_start_up.py checks that). Prints figures.
"""

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
CLI = [sys.executable, "-m", "flows.cli"]
SMOKE = str(REPO / "flows" / "configs" / "smoke.toml")


def seconds(command: list[str]) -> float:
    """Wall seconds of one subprocess run from the repository root (it must succeed)."""
    started = time.perf_counter()
    done = subprocess.run(command, cwd=REPO, capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(command)} failed:\n{done.stderr}")
    return time.perf_counter() - started


def main() -> None:
    from tasks.samples import bundled_sample_path

    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="vessel-pinn-bench-") as tmp:
        data = ["--data-dir", str(Path(tmp) / "data"), "--config", SMOKE]
        seconds([*CLI, "ingest", str(bundled_sample_path()), *data])
        full = seconds([*CLI, "prepare", *data])
        commands = {
            "python -c pass": [sys.executable, "-c", "pass"],
            "status": [*CLI, "status", *data, "--build-dir", tmp],
            "sql 'select count(*) from int_trips'": [
                *CLI,
                "sql",
                "select count(*) from int_trips",
                *data,
            ],
            "train --plan": [*CLI, "train", "--plan", *data],
            "predict --help": [*CLI, "predict", "--help"],
            "prepare (nothing new)": [*CLI, "prepare", *data],
        }
        timed = {name: [] for name in commands}
        for _ in range(args.repeats):  # interleaved
            for name, command in commands.items():
                timed[name].append(seconds(command))
    targets = {"status": 1.5, "prepare (nothing new)": 3.0}
    print(f"median of {args.repeats} runs; a full prepare of the sample took {full:.1f} s")
    for name, values in timed.items():
        median = statistics.median(values)
        target = targets.get(name)
        verdict = "" if target is None else f"  target ≤ {target} s: "
        verdict += "" if target is None else ("met" if median <= target else "missed")
        print(f"  {name:<36} {median:6.2f} s  {median / full:5.2f}x full prepare{verdict}")


if __name__ == "__main__":
    sys.path.insert(0, str(REPO))
    main()
