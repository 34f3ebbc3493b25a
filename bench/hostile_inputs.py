"""Count the hostile-input suite and account for every line of its CSV cases.

Each hostile CSV of `tests/hostile.py` is ingested by `ingest_file` into a fresh data dir: its
data lines must each be a stored row or a counted unparseable reason (or the whole file is
refused). Every other hostile file of `tests/flows/test_hostile_inputs.py` must be refused with
one `IngestError`, every hostile config of `tests/tasks/config/test_config_refusals.py` with
one `ConfigError`. Prints a line per CSV case and the totals; exits 1 if any case misbehaves.
"""

import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from tasks.config import ConfigError, IngestConfig, load_config  # noqa: E402
from tasks.ingest.files import IngestError, ingest_file  # noqa: E402
from tests.hostile import CASES, REFUSED, accounting, data_lines  # noqa: E402


def csv_cases(root: Path) -> tuple[int, int, list[str]]:
    """Lines in all CSV cases, lines accounted for, and the cases that lost or made lines."""
    lines = accounted = 0
    wrong = []
    print(f"{'case':<34} {'lines':>6} {'stored':>6}  counted / refused")
    for name, content in CASES.items():
        path, data = root / name, root / f"data-{name}"
        path.write_bytes(content)
        try:
            ingest_file(path, data, IngestConfig(), {})
        except IngestError as exc:
            n = data_lines(content)
            lines, accounted = lines + n, accounted + n
            print(f"{name:<34} {n:>6} {'—':>6}  refused: {str(exc).split(': ', 1)[1][:70]}")
            wrong += [] if name in REFUSED else [name]
            continue
        account = accounting(data, content)
        lines += account.lines
        accounted += account.stored + sum(account.counted.values())
        print(f"{name:<34} {account.lines:>6} {account.stored:>6}  {account.counted or ''}")
        wrong += [] if account.balanced and name not in REFUSED else [name]
    return lines, accounted, wrong


def refused_files(root: Path) -> tuple[int, list[str]]:
    """Hostile non-CSV-accounting inputs: how many, and those not refused in one IngestError."""
    from tests.flows.test_hostile_inputs import HOSTILE

    wrong = []
    for name, content in HOSTILE.items():
        path = root / "inputs" / name
        path.parent.mkdir(exist_ok=True)
        path.write_bytes(content)
        try:
            ingest_file(path, root / "data-refused", IngestConfig(), {})
            wrong.append(name)
        except IngestError:
            pass
    return len(HOSTILE), wrong


def refused_configs(root: Path) -> tuple[int, list[str]]:
    """Hostile configs: how many, and those not refused with a ConfigError at load."""
    from tests.tasks.config.test_config_refusals import REFUSED as CONFIGS

    wrong = []
    for name, (text, _) in CONFIGS.items():
        path = root / f"{name}.toml"
        path.write_text(text)
        try:
            load_config(path)
            wrong.append(name)
        except ConfigError:
            pass
    return len(CONFIGS), wrong


def main() -> int:
    with tempfile.TemporaryDirectory(prefix="vessel-pinn-hostile-") as tmp:
        root = Path(tmp)
        lines, accounted, bad_csv = csv_cases(root)
        files, bad_files = refused_files(root)
        configs, bad_configs = refused_configs(root)
    print(f"\nCSV cases: {len(CASES)}; data lines: {lines:,}; accounted for: {accounted:,}")
    print(f"other hostile files refused in one error: {files - len(bad_files)} of {files}")
    print(f"hostile configs refused at load: {configs - len(bad_configs)} of {configs}")
    print(f"hostile cases in all: {len(CASES) + files + configs}")
    bad = bad_csv + bad_files + bad_configs
    if bad:
        print(f"MISBEHAVED: {', '.join(bad)}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
