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
