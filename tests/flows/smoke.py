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
PLOTS = ["forest", "box", "steps", "lambda", "map", "prior", "strata", "epochs", "tracks"]
PROBE = """<script>
const rect = (s) => { const e = document.querySelector(s); return e ? e.getBoundingClientRect() : null; };
document.body.dataset.probe = JSON.stringify({
  verdict: rect("#verdict .verdict").bottom, table: rect("table").top, height: window.innerHeight,
  forest: document.querySelectorAll("#plot-forest svg rect").length,
  map: document.querySelectorAll("#plot-map svg polyline").length,
  prior: document.querySelectorAll("#plot-prior svg circle").length,
  strata: document.querySelectorAll("#plot-strata svg rect").length,
});
</script>"""


def query(data_dir: Path, sql: str, params: dict | None = None) -> list[tuple]:
    """Rows of a read-only query on a data dir's warehouse."""
    con = warehouse.connect(data_dir, read_only=True)
    try:
        return con.execute(sql, params or {}).fetchall()
    finally:
        con.close()
