"""The cut sweep: real AIS days cut into boxes, each run through `vessel-pinn run` as a new user
would, printing one row per cut (vessels, windows, outcome, best model against the best baseline).

The cuts (`tests/cuts.py`) come from the MarineCadastre Gulf of Mexico and Salish Sea days, the
DMA North Sea 2 h and the bundled NY Harbor week, from the whole day (hundreds of vessels) down to
a harbour basin of one vessel; each is written in its source's own layout and run with
`flows/configs/cut_sweep.toml` (the smoke grid with the lanes context and two seeds, so seed
ensembles too) in a fresh data dir. Every cut must end in a report, or in one `not enough data:`
line; anything else is counted as a failure. One Prefect server serves every run.

    python bench/cut_sweep.py [--only NAME ...] [--out bench/out/cut_sweep]
"""

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
CLI = Path(sys.executable).with_name("vessel-pinn")
CONFIG = REPO / "flows" / "configs" / "cut_sweep.toml"


def outcome_of(rc: int, output: str) -> str:
    """report | report, runs failed | not enough data | refused | internal error."""
    lines = [line for line in output.splitlines() if line.strip()]
    has_report = any(line.startswith("report: ") for line in lines)
    errors = [line for line in lines if line.startswith("error: ")]
    if rc == 0 and has_report:
        return "report"
    if has_report:
        return "report, runs failed"
    if len(errors) == 1 and errors[0].startswith("error: not enough data: "):
        return "not enough data"
    if any("unexpected" in line or "Traceback" in line for line in lines):
        return "internal error"
    return "refused" if errors else "internal error"


def figures(data_dir: Path) -> dict:
    """Vessels per split, test windows, and the verdict model against the best baseline."""
    import duckdb

    from tasks import warehouse
    from tasks.dataset.facts import current_facts, step_of
    from tasks.dataset.version import current_version
    from tasks.report.headline import headline_card

    found: dict = {}
    if not (data_dir / warehouse.WAREHOUSE_FILE).exists():
        return found
    with warehouse.connect(data_dir, read_only=True) as con:
        try:
            found["clean vessels"] = warehouse.scalar(con, "select count(*) from int_tracks")
        except duckdb.Error:
            return found
        version = current_version(con)
        if version is None:
            return found
        split = "select split, count(distinct mmsi) from fct_segments group by 1"
        found["split"] = dict(con.execute(split).fetchall())
        windows = "select count(*) from fct_windows where split = 'test'"
        found["test windows"] = warehouse.scalar(con, windows)
        if warehouse.has_relation(con, "fct_results"):
            card = headline_card(con, step_of(current_facts(data_dir, version)))
            found["card"] = card
    return found


def verdict_text(card: dict | None) -> str:
    """`lstm basic residual + lanes 412 m vs lanes 455 m (+9.4 % [+2.0, +15.1])`."""
    if not card:
        return ""
    r, interval = card["row"], card["skill_interval"]
    text = (
        f"{card['model']}: {r['ade_m']:,.0f} m vs {card['baseline']} "
        f"{r['best_baseline_ade_m']:,.0f} m ({r['skill_pct']:+.1f} %"
    )
    if interval:
        text += f" [{interval[0]:+.1f}, {interval[1]:+.1f}]"
    return text + ")"


def run_cut(cut, folder: Path, env: dict) -> dict:
    """Write the cut, run it, and gather its row."""
    from tests.cuts import write_cut

    path, rows = write_cut(cut, folder / "inputs")
    data_dir = folder / cut.name
    command = [str(CLI), "run", str(path), "--config", str(CONFIG), "--data-dir", str(data_dir)]
    command += ["--build-dir", str(folder / f"{cut.name}-reports"), "--quiet"]
    started = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True, env=env)
    output = done.stdout + done.stderr
    row = {"cut": cut.name, "rows": rows, "rc": done.returncode, "s": time.perf_counter() - started}
    row |= {"outcome": outcome_of(done.returncode, output), "output": output}
    row |= figures(data_dir)
    (folder / f"{cut.name}.log").write_text(" ".join(command) + "\n\n" + output)
    return row


def print_row(row: dict) -> None:
    split = row.get("split") or {}
    vessels = "/".join(str(split.get(s, 0)) for s in ("train", "validation", "test"))
    vessels = vessels if split else "—"
    windows = f"{row['test windows']:,}" if "test windows" in row else "—"
    clean = row.get("clean vessels", "—")
    detail = verdict_text(row.get("card"))
    if row["outcome"] not in ("report",):
        last = [line for line in row["output"].splitlines() if line.startswith("error: ")]
        failed = [line for line in row["output"].splitlines() if "failed run" in line]
        detail = (detail + " · " if detail else "") + ((failed or last or ["?"])[-1])[:160]
    print(
        f"{row['cut']:<22} {row['rows']:>9,} {clean!s:>6} {vessels:>12} {windows:>8} "
        f"{row['s']:>5.0f} s  {row['outcome']:<20} {detail}",
        flush=True,
    )


def main() -> None:
    from flows.api import LocalServer
    from tests.cuts import CUTS

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="*", help="cut names (default: every cut)")
    parser.add_argument("--out", type=Path, help="keep the data dirs and logs here")
    args = parser.parse_args()
    cuts = [c for c in CUTS if not args.only or c.name in args.only]
    folder = args.out or Path(tempfile.mkdtemp(prefix="cut-sweep-"))
    folder.mkdir(parents=True, exist_ok=True)
    server = LocalServer()
    server.wait_ready(60)
    env = os.environ | {"PREFECT_API_URL": server.api_url}
    print(f"{len(cuts)} cuts, config {CONFIG.name}, data dirs and logs under {folder}")
    print(
        f"{'cut':<22} {'rows':>9} {'tracks':>6} {'tr/val/test':>12} {'windows':>8} "
        f"{'wall':>7}  {'outcome':<20} best model vs best baseline (skill [95 % vessel interval])"
    )
    rows = []
    try:
        for cut in cuts:
            rows.append(run_cut(cut, folder, env))
            print_row(rows[-1])
    finally:
        server.stop()
    tally: dict[str, int] = {}
    for row in rows:
        tally[row["outcome"]] = tally.get(row["outcome"], 0) + 1
    print("outcomes: " + ", ".join(f"{n} {outcome}" for outcome, n in sorted(tally.items())))


if __name__ == "__main__":
    main()
