"""The local Prefect server a command starts dies with the command and holds none of its pipes."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from tasks.samples import sample_dir

BINARY = os.fsdecode(Path(sys.executable).parent / "vessel-pinn")


def server_children(parent: int) -> list[int]:
    """Pids of live uvicorn processes whose parent is `parent`."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
            cmdline = (stat.parent / "cmdline").read_bytes()
        except OSError:
            continue
        if int(fields[1]) == parent and b"uvicorn" in cmdline:
            found.append(int(stat.parent.name))
    return found


def alive(pid: int) -> bool:
    """True while `pid` exists and is not a zombie."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def test_a_killed_command_takes_its_api_server_with_it(tmp_path):
    env = {k: v for k, v in os.environ.items() if k != "PREFECT_API_URL"}
    sample = sample_dir() / "NYHarbor_2020_12_08.traj"
    command = [BINARY, "ingest", str(sample), "--data-dir", str(tmp_path / "data")]
    cli = subprocess.Popen(command, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline, servers = time.monotonic() + 120, []
    while not servers and time.monotonic() < deadline and cli.poll() is None:
        servers = server_children(cli.pid)
        time.sleep(0.05)
    assert servers, "the command started no local API server"
    cli.send_signal(signal.SIGKILL)
    cli.communicate(timeout=30)  # returns: no server holds the caller's stdout or stderr
    deadline = time.monotonic() + 30
    while alive(servers[0]) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not alive(servers[0]), "the API server outlived its command"


SHARED_API_PROBE = """
import json, os, sys, threading
sys.path.insert(0, sys.argv[1])
import tasks
from flows.api import shared_api
from tests.flows.test_owned_server import server_children

with shared_api(("tasks.prepare.trip_points.buckets",)) as url:
    from prefect.settings import get_current_settings
    seen = []
    thread = threading.Thread(target=lambda: seen.append(get_current_settings().api.url))
    thread.start()
    thread.join()
    inside = {"url": url, "main": get_current_settings().api.url, "thread": seen[0],
              "env": os.environ.get("PREFECT_API_URL"), "servers": len(server_children(os.getpid())),
              "preloaded": "tasks.prepare.trip_points.buckets" in sys.modules}
print(json.dumps(inside | {"env_after": os.environ.get("PREFECT_API_URL"),
                           "servers_after": len(server_children(os.getpid()))}))
"""


def probe_shared_api(timeout_s: str = "60") -> subprocess.CompletedProcess:
    """Run `shared_api` in a fresh interpreter with no Prefect API configured."""
    env = {k: v for k, v in os.environ.items() if k != "PREFECT_API_URL"}
    env["PREFECT_SERVER_EPHEMERAL_STARTUP_TIMEOUT_SECONDS"] = timeout_s
    repo = str(Path(__file__).resolve().parents[2])
    command = [sys.executable, "-c", SHARED_API_PROBE, repo]
    return subprocess.run(command, env=env, capture_output=True, text=True, timeout=180)


def test_every_thread_and_worker_of_a_command_sees_its_one_local_server():
    import json

    done = probe_shared_api()
    assert done.returncode == 0, done.stderr[-2000:]
    seen = json.loads(done.stdout.strip().splitlines()[-1])
    assert seen["url"].startswith("http://127.0.0.1:") and seen["url"].endswith("/api")
    # Prefect's own threads (the process pool's event forwarder) read the global settings:
    # they must not start a second server of their own.
    assert seen["main"] == seen["thread"] == seen["env"] == seen["url"]
    assert seen["servers"] == 1 and seen["preloaded"]
    assert seen["env_after"] is None and seen["servers_after"] == 0


def test_a_server_that_does_not_answer_in_time_is_an_error_naming_the_limit():
    done = probe_shared_api(timeout_s="0")
    assert done.returncode != 0
    assert "the local Prefect server did not start in 0 s" in done.stderr
