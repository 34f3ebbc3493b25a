"""Read-only commands, and a prepare with nothing new, start without Prefect or GX and answer."""

import json
import subprocess
import sys

import pytest

from tests.conftest import REPO
from tests.flows.smoke import SMOKE

pytestmark = pytest.mark.slow  # reads the session's trained data dir

PROBE = """
import json, sys
from flows.cli import app

try:
    app(sys.argv[1:], standalone_mode=False)
except SystemExit as stop:  # --help stops with 0; a failure must still fail
    if stop.code not in (0, None):
        raise
heavy = ("prefect", "great_expectations")
print(json.dumps(sorted(m for m in heavy if m in sys.modules)))
"""


@pytest.mark.parametrize(
    ("command", "answer"),
    [
        (["status", "--build-dir", "{build}"], "data version"),
        (["sql", "select count(*) as n from runs", "--format", "csv"], "n"),
        (["train", "--plan", "--config", SMOKE], "done, 0 to train"),
        (["predict", "--help"], "--max-age-min"),
        (["prepare", "--config", SMOKE], "up to date"),  # nothing new: answered without a flow
    ],
)
def test_a_read_only_command_imports_neither_prefect_nor_gx(trained, tmp_path, command, answer):
    data, _ = trained
    args = [a.replace("{build}", str(tmp_path)) for a in command]
    done = subprocess.run(
        [sys.executable, "-c", PROBE, *args, "--data-dir", str(data)],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    *printed, imported = done.stdout.strip().splitlines()
    assert answer in "\n".join(printed), done.stdout
    assert json.loads(imported) == []


def test_the_plan_without_a_flow_is_the_flows_plan(trained):
    from flows.train_grid import train_flow
    from tasks.config import load_config
    from tasks.train.plan import training_plan

    data, _ = trained
    direct = training_plan(load_config(SMOKE), data)
    assert direct == {
        k: v for k, v in train_flow(load_config(SMOKE), data, True).items() if k != "trained"
    }
    assert "done" in direct["plan"]
