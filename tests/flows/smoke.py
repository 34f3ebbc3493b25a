"""The smoke grid trained once per session, and its report: shared by the flow tests."""

from pathlib import Path

from tasks import warehouse
from tests.conftest import CONFIGS

SMOKE = str(CONFIGS / "smoke.toml")
TABLES = [
    "sources",
    "splits",
    "removals",
    "gates",
    "headline",
    "horizons",
    "cases",
    "errors",
    "orders",
    "baselines",
    "reduction",
]
PLOTS = [
    "skill",
    "forest",
    "box",
    "steps",
    "calibration",
    "lambda",
    "map",
    "prior",
    "strata",
    "epochs",
    "tracks",
]
PROBE = """<script>
window.addEventListener("load", () => {
  const bottom = (s) => { const e = document.querySelector(s); return e ? e.getBoundingClientRect().bottom + window.scrollY : null; };
  const plots = (s) => [...document.querySelectorAll(s + " .plotly-graph-div")];
  const traces = (s) => plots(s).flatMap((d) => d.data || []);
  const named = (s, name) => traces(s).filter((t) => (t.name || "").endsWith(name)).length;
  const shown = (d) => (d.data || []).filter((t) => t.visible !== "legendonly").length;
  const drawn = plots("body").filter((d) => shown(d) > 0 && d.getBoundingClientRect().height > 100
    && d.querySelectorAll(".main-svg .trace").length === shown(d));  // every visible trace drawn
  document.body.dataset.probe = JSON.stringify({
    width: window.innerWidth, headline: bottom("#headline"), skill: bottom("#plot-skill .plotly-graph-div"),
    charts: plots("body").length, drawn: drawn.length,
    skill_bars: traces("#plot-skill").reduce((n, t) => n + t.x.length, 0),
    forest: traces("#plot-forest").reduce((n, t) => n + t.x.length, 0),
    map_land: named("#plot-map", "land"), map_splits: traces("#plot-map").length - 1,
    prior_land: named("#plot-prior", "land"), prior_cells: document.querySelectorAll("#plot-prior .scatterlayer .trace:last-child .point").length,
    strata: plots("#plot-strata").length,
    calibration: traces("#plot-calibration").length,
    ellipses: named("#plot-tracks", "90 % region"), track_land: named("#plot-tracks", "land"),
    svg_text: document.querySelectorAll("#plot-map .main-svg text").length,
  });
});
</script>"""


def query(data_dir: Path, sql: str, params: dict | None = None) -> list[tuple]:
    """Rows of a read-only query on a data dir's warehouse."""
    con = warehouse.connect(data_dir, read_only=True)
    try:
        return con.execute(sql, params or {}).fetchall()
    finally:
        con.close()


def train_edited_sample(folder: Path, name: str, edits: dict) -> tuple:
    """The smoke config with `edits` as `folder/name.toml`, the bundled sample ingested,
    prepared and its grid trained into `folder/data`: (config, the train outcome)."""
    from flows.ingest import ingest_flow
    from flows.prepare import prepare_flow
    from flows.train_grid import train_flow
    from tasks.samples import bundled_sample_path
    from tests.configs import edited_config

    config = edited_config(Path(SMOKE), folder / f"{name}.toml", edits)
    ingest_flow([str(bundled_sample_path())], config, folder / "data")
    prepare_flow(config, folder / "data")
    return config, train_flow(config, folder / "data")


def predict_next_day(folder: Path, name: str, run_id: str, out: Path):  # noqa: ANN201
    """`vessel-pinn predict` of the bundled next day with `run_id` (config `folder/name.toml`,
    data `folder/data`): the CLI's result."""
    from typer.testing import CliRunner

    from flows.cli import app
    from tasks.samples import sample_dir

    day = sample_dir() / "NYHarbor_2020_12_08.traj"
    args = ["predict", "--run", run_id, "--input", str(day), "--out", str(out)]
    args += ["--config", str(folder / f"{name}.toml"), "--data-dir", str(folder / "data")]
    return CliRunner().invoke(app, args)
