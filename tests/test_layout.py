"""The tree follows the DAG: imports run flows → tasks → models, stage packages form no cycle,
and no file or function outgrows what a reader takes in at once."""

import ast
import re
import subprocess
import sys
from graphlib import CycleError, TopologicalSorter
from pathlib import Path

from tasks.repo import REPO_ROOT

LAYERS = ("flows", "tasks", "models")  # each may import only those after it
STAGES = (
    "dataset",
    "trajectory",
    "cleaning",
    "runs",
    "ingest",
    "prepare",
    "train",
    "evaluate",
    "predict",
    "report",
    "export",
    "inspect",
)
CHECKED = ("flows", "tasks", "models", "tests", "bench")
MAX_FILE_LINES = 300
MAX_FUNCTION_LINES = 40


def _module(path: Path) -> str:
    parts = path.relative_to(REPO_ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imported(tree: ast.AST) -> set[str]:
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names |= {alias.name for alias in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names |= {f"{node.module}.{alias.name}" for alias in node.names} | {node.module}
    return {name for name in names if name.split(".")[0] in LAYERS}


def _package(module: str) -> str:
    """`flows`, `models`, `tasks` (the core) or `tasks.<stage>`."""
    parts = module.split(".")
    if parts[0] == "tasks" and len(parts) > 1 and parts[1] in STAGES:
        return f"tasks.{parts[1]}"
    return parts[0]


def import_edges() -> set[tuple[str, str]]:
    """(importing package, imported package) for every import between two packages."""
    edges = set()
    for layer in LAYERS:
        for path in (REPO_ROOT / layer).rglob("*.py"):
            source = _package(_module(path))
            for name in _imported(ast.parse(path.read_text())):
                if _package(name) != source:
                    edges.add((source, _package(name)))
    return edges


def _layer(package: str) -> int:
    return LAYERS.index(package.split(".")[0])


def test_imports_run_flows_then_tasks_then_models_and_never_back():
    edges = import_edges()
    backwards = sorted((a, b) for a, b in edges if _layer(a) > _layer(b))
    assert not backwards, f"imports against flows → tasks → models: {backwards}"
    assert ("flows", "tasks") in edges or any(a == "flows" for a, _ in edges)


def test_the_task_packages_form_no_cycle_and_the_core_imports_no_stage():
    edges = {(a, b) for a, b in import_edges() if a.startswith("tasks") and b.startswith("tasks")}
    graph: dict[str, set[str]] = {}
    for a, b in edges:
        graph.setdefault(a, set()).add(b)
    try:
        order = list(TopologicalSorter(graph).static_order())
    except CycleError as exc:
        raise AssertionError(f"the tasks packages import in a cycle: {exc.args[1]}") from exc
    assert not {b for a, b in edges if a == "tasks"}, "the core must not import a stage package"
    assert order.index("tasks") < order.index("tasks.dataset") < order.index("tasks.prepare")
    assert order.index("tasks.runs") < order.index("tasks.train")
    assert order.index("tasks.runs") < order.index("tasks.evaluate") < order.index("tasks.report")


# Which package may import which, besides the core (`tasks`) and `models`, that any may: the
# README's "Where things live" draws the same graph.
DOCUMENTED = {
    ("tasks.dataset", "tasks.trajectory"),
    ("tasks.cleaning", "tasks.trajectory"),
    ("tasks.prepare", "tasks.cleaning"),
    ("tasks.prepare", "tasks.dataset"),
    ("tasks.prepare", "tasks.trajectory"),
    ("tasks.runs", "tasks.dataset"),
    ("tasks.train", "tasks.dataset"),
    ("tasks.train", "tasks.runs"),
    ("tasks.evaluate", "tasks.dataset"),
    ("tasks.evaluate", "tasks.runs"),
    ("tasks.predict", "tasks.cleaning"),
    ("tasks.predict", "tasks.dataset"),
    ("tasks.predict", "tasks.ingest"),
    ("tasks.predict", "tasks.runs"),
    ("tasks.predict", "tasks.trajectory"),
    ("tasks.report", "tasks.dataset"),
    ("tasks.report", "tasks.evaluate"),
    ("tasks.report", "tasks.runs"),
    ("tasks.export", "tasks.dataset"),
    ("tasks.export", "tasks.runs"),
    ("tasks.inspect", "tasks.cleaning"),
    ("tasks.inspect", "tasks.dataset"),
    ("tasks.inspect", "tasks.ingest"),
    ("tasks.inspect", "tasks.runs"),
}
# Edges that once existed and must not come back: every stage after training meets a run only
# through `tasks.runs`, and reads data only through `tasks.dataset` (and shared cleaning).
FORBIDDEN = {
    (after, before)
    for after in ("tasks.evaluate", "tasks.predict", "tasks.inspect", "tasks.report")
    for before in ("tasks.train", "tasks.prepare")
} | {("tasks.export", "tasks.train"), ("tasks.export", "tasks.prepare")}


def test_the_stage_packages_import_exactly_the_documented_edges():
    edges = {(a, b) for a, b in import_edges() if a.startswith("tasks.") and b.startswith("tasks.")}
    for a, b in sorted(edges):
        print(f"{a} → {b}")
    assert not edges & FORBIDDEN, f"edges that must not come back: {sorted(edges & FORBIDDEN)}"
    assert edges == DOCUMENTED, (sorted(edges - DOCUMENTED), sorted(DOCUMENTED - edges))
    assert not {b for a, b in edges if a == "tasks.dataset"} - {"tasks.trajectory"}
    assert ("tasks.report", "tasks.evaluate") in edges and (
        "tasks.report",
        "tasks.train",
    ) not in edges


def _code_text() -> dict[str, str]:
    return {
        str(p.relative_to(REPO_ROOT)): p.read_text()
        for folder in ("flows", "tasks", "models")
        for p in (REPO_ROOT / folder).rglob("*.py")
    }


DATA_DIR_NAMES = "archive|prepared|cache|runs|quality|tmp|logs|inbox|warehouse\\.duckdb"
SPELLED_FOLDER = re.compile(rf"""/\s*["']({DATA_DIR_NAMES})["']|["']({DATA_DIR_NAMES})/""")


def test_only_the_data_dir_contract_spells_a_data_dir_folder():
    spelled = {
        f"{name}:{text[: m.start()].count(chr(10)) + 1}": m.group(0)
        for name, text in _code_text().items()
        if name != "tasks/paths.py"
        for m in SPELLED_FOLDER.finditer(text)
    }
    assert not spelled, f"data-dir folders spelled outside tasks/paths.py: {spelled}"


CODE_FILE = re.compile(r"""["'](?:tasks|models|flows)/[\w/]+\.py["']|["']sql/[\w/]+\.sql["']""")


def test_no_hand_kept_list_of_code_files_exists():
    listed = {
        name: CODE_FILE.findall(text)
        for name, text in _code_text().items()
        if CODE_FILE.search(text)
    }
    assert not listed, f"code digests name packages and folders, not files: {listed}"


def _python_files() -> list[Path]:
    return sorted(p for folder in CHECKED for p in (REPO_ROOT / folder).rglob("*.py"))


def test_no_file_is_over_300_lines():
    long = {
        str(p.relative_to(REPO_ROOT)): n
        for p in _python_files()
        if (n := len(p.read_text().splitlines())) > MAX_FILE_LINES
    }
    assert not long, f"files over {MAX_FILE_LINES} lines: {long}"


def test_no_function_is_over_40_lines():
    long = {}
    for path in _python_files():
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                lines = node.end_lineno - node.lineno + 1
                if lines > MAX_FUNCTION_LINES:
                    long[f"{path.relative_to(REPO_ROOT)}:{node.name}"] = lines
    assert not long, f"functions over {MAX_FUNCTION_LINES} lines: {long}"


def test_the_built_in_source_names_the_config_knows_are_the_sources_defined():
    from tasks.config import BUILTIN_SOURCE_NAMES
    from tasks.ingest.sources import BUILTIN_SOURCES

    assert tuple(BUILTIN_SOURCES) == BUILTIN_SOURCE_NAMES


def test_preparing_imports_no_torch():
    """The prepare flow and its config load without torch (~3 s of every prepare's start)."""
    probe = (
        "import sys; sys.path.insert(0, sys.argv[1]); import flows.prepare, tasks.prepare.quality.gates;"
        "from flows.edge import read_config; from tasks.repo import REPO_ROOT;"
        "read_config(REPO_ROOT / 'flows' / 'configs' / 'monthly.toml');"
        "print(sorted(m for m in sys.modules if m.split('.')[0] == 'torch')[:3])"
    )
    done = subprocess.run(
        [sys.executable, "-c", probe, str(REPO_ROOT)], capture_output=True, text=True, check=True
    )
    assert done.stdout.strip() == "[]", done.stdout


RUN_FILE_NAMES = re.compile(
    r"""["'](model\.pt|predictions\.parquet|regions\.json|result\.json|history\.parquet|error\.log)["']"""
)


def test_only_the_run_contract_spells_a_run_folders_files():
    spelled = {
        f"{name}:{text[: m.start()].count(chr(10)) + 1}": m.group(1)
        for name, text in _code_text().items()
        if not name.startswith("tasks/runs/")
        for m in RUN_FILE_NAMES.finditer(text)
    }
    assert not spelled, f"run folder files spelled outside tasks/runs/: {spelled}"
