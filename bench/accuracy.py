"""Results on real data: a medium grid on the full NY Harbor week, about an hour on 2 cores.

LSTM, ConvLSTM and TCN (basic) × no physics / first / second order × three λ, the 30-minute
horizon, one seed, up to 30 epochs with early stopping, no window cap, plus the CV and CTRA
baselines. Writes the HTML report and `reports/results/nyharbor-2020-12.md` (headline Case 1 /
Case 2 ADE/FDE, ADE change vs No PINN, baselines, wall time, config, commit).
"""

import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

CONFIG = """
[ingest]
bundled_sample = true

[clean]
ship_types = "all"

[windows]
horizons = [15]

[train]
epochs = 30
patience = 3

[grid]
architectures = ["lstm", "convlstm", "tcn"]
sizes = ["basic"]
orders = [0, 1, 2]
lambdas = [0.001, 0.01, 0.1]
horizons = [15]
seeds = [0]

[executor]
kind = "process"
workers = 2
"""

SUMMARY_SQL = """
select architecture, "order", lam, "case", windows,
    round(ade_m) as ade_m, round(ade_std_m) as ade_std,
    round(fde_m) as fde_m, round(fde_std_m) as fde_std,
    round(ade_reduction_pct, 1) as ade_change_pct
from fct_results order by "case", architecture in ('cv', 'ctra'), architecture, "order"
"""


def markdown(rows: list[dict], wall_s: float, commit: str, report: str) -> str:
    head = "| model | order | λ | case | windows | ADE (m) | FDE (m) | ADE change vs No PINN |"
    lines = [
        "# NY Harbor, 2020-12-01..07: physics-informed vs plain models",
        "",
        head,
        "|---|---|---|---|---:|---:|---:|---:|",
    ]
    names = {0: "none", 1: "first", 2: "second"}
    for r in rows:
        change = (
            ""
            if r["ade_change_pct"] is None or r["architecture"] in ("cv", "ctra")
            else f"{r['ade_change_pct']:+.1f} %"
        )
        lines.append(
            f"| {r['architecture']} | {names[r['order']]} | {r['lam']:g} | {r['case']} | "
            f"{r['windows']:,} | "
            f"{r['ade_m']:,.0f} ± {r['ade_std'] or 0:,.0f} | "
            f"{r['fde_m']:,.0f} ± {r['fde_std'] or 0:,.0f} | {change} |"
        )
    lines += [
        "",
        f"Wall time: {wall_s / 60:.1f} min on 2 cores. Commit `{commit}`. Report: `{report}`.",
        "",
        "Config:",
        "",
        "```toml",
        CONFIG.strip(),
        "```",
        "",
    ]
    return "\n".join(lines)


def main() -> None:
    from flows.api import shared_api
    from flows.pipeline import pipeline_flow
    from tasks import warehouse

    with tempfile.TemporaryDirectory(prefix="vessel-pinn-accuracy-") as tmp:
        config = Path(tmp) / "accuracy.toml"
        config.write_text(CONFIG)
        data = Path(tmp) / "data"
        started = time.perf_counter()
        with shared_api():
            outcome = pipeline_flow([], str(config), str(data), str(REPO / "reports" / "build"))
        wall = time.perf_counter() - started
        con = warehouse.connect(data, read_only=True)
        rows = con.sql(SUMMARY_SQL).to_arrow_table().to_pylist()
        con.close()
    commit = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], cwd=REPO, capture_output=True, text=True
    ).stdout.strip()
    target = REPO / "reports" / "results" / "nyharbor-2020-12.md"
    target.parent.mkdir(parents=True, exist_ok=True)
    target.write_text(markdown(rows, wall, commit, outcome["report"]))
    print(target.read_text())


if __name__ == "__main__":
    main()
