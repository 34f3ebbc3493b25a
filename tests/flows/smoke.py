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
const rect = (s) => { const e = document.querySelector(s); return e ? e.getBoundingClientRect() : null; };
document.body.dataset.probe = JSON.stringify({
  verdict: rect("#verdict .verdict").bottom, table: rect("table").top, height: window.innerHeight,
  forest: document.querySelectorAll("#plot-forest svg rect").length,
  map: document.querySelectorAll("#plot-map svg polyline").length,
  prior: document.querySelectorAll("#plot-prior svg circle").length,
  strata: document.querySelectorAll("#plot-strata svg rect").length,
  calibration: document.querySelectorAll("#plot-calibration svg polyline").length,
  ellipses: document.querySelectorAll("#plot-tracks svg ellipse.region").length,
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
