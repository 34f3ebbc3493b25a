"""`vessel-pinn gc`: the data versions and run folders nothing current refers to, and freeing them.

Current is what the report, `predict --run best` and the metric tables read: the grid last
evaluated (`evaluated_runs`: its models, seed ensembles and baselines), every run of the current
data version made by the current code (a grid trained but not yet evaluated), and the data
versions these and the current version stand on. Every other run folder (runs of older data or
code no evaluated grid holds) and every other data version is unreferenced; the trip-point cache
is not swept (its entries are reused by the next prepare). Nothing is swept without `--yes`; a
dry run lists what would go and how much it frees. Freeing removes the warehouse rows first (one
transaction), then renames each folder out of the way and deletes it, so an interrupted sweep
leaves hidden `.gc-*` folders that nothing reads and the next `gc` finishes.
"""

import shutil
from dataclasses import dataclass
from pathlib import Path

import duckdb

from tasks import warehouse
from tasks.paths import DataDir
from tasks.runs.planned import code_version
from tasks.runs.record import create_run_tables, refresh_predictions

TRASH_PREFIX = ".gc-"


@dataclass(frozen=True)
class Unreferenced:
    """A folder `gc` would free: what it is, its name, its size and why nothing needs it."""

    kind: str  # "data version" | "run"
    name: str
    path: Path
    size_bytes: int
    why: str


def _size(path: Path) -> int:
    return sum(p.stat().st_size for p in path.rglob("*") if p.is_file())


def _folders(root: Path) -> list[Path]:
    """A folder's visible subfolders (staging and trash folders start with a dot)."""
    return (
        sorted(p for p in root.iterdir() if p.is_dir() and not p.name.startswith("."))
        if root.is_dir()
        else []
    )


def unreferenced(con: duckdb.DuckDBPyConnection, data_dir: Path) -> list[Unreferenced]:
    """Every data version and run folder of `data_dir` that nothing current refers to."""
    data = DataDir(data_dir)
    if not warehouse.has_relation(con, "evaluated_runs"):
        return []  # never evaluated: nothing says which runs are current, so none go
    evaluated = {run_id for (run_id,) in warehouse.fetch(con, "gc_kept_runs")}
    current = {v for v, is_current in warehouse.fetch(con, "gc_versions") if is_current}
    runs = {r: (v, code) for r, v, code in warehouse.fetch(con, "gc_run_versions")}
    code = code_version()
    pending = {r for r, (v, made_by) in runs.items() if v in current and made_by == code}
    kept = evaluated | pending  # a grid trained on the current data and code, not yet evaluated
    needed = current | {runs[r][0] for r in kept if r in runs}
    found = [
        Unreferenced("run", p.name, p, _size(p), "not in the grid last evaluated, nor current")
        for p in _folders(data.runs)
        if p.name not in kept
    ]
    found += [
        Unreferenced(
            "data version", p.name, p, _size(p), "not current, and no evaluated run reads it"
        )
        for p in _folders(data.prepared_root)
        if p.name not in needed
    ]
    return found


def free(con: duckdb.DuckDBPyConnection, found: list[Unreferenced]) -> None:
    """Remove the rows of what `unreferenced` found (one transaction), then its folders."""
    with warehouse.transaction(con):
        create_run_tables(con)
        for item in found:
            if item.kind == "run":
                for stem in ("runs", "run_epochs", "run_validation_vessels"):
                    warehouse.execute(con, f"{stem}_delete_run", {"id": item.name})
            else:
                warehouse.execute(con, "data_versions_delete", {"v": item.name})
        refresh_predictions(con)  # the predictions view over the runs that stay
    for item in found:
        trash = item.path.with_name(TRASH_PREFIX + item.name)
        item.path.rename(trash)
        shutil.rmtree(trash)


def sweep_trash(data_dir: Path) -> int:
    """Delete what an interrupted `gc` left renamed out of the way; how many folders."""
    data = DataDir(data_dir)
    left = [p for root in (data.runs, data.prepared_root) if root.is_dir()
            for p in root.glob(f"{TRASH_PREFIX}*")]  # fmt: skip
    for path in left:
        shutil.rmtree(path, ignore_errors=True)
    return len(left)


def gc_text(data_dir: Path, sweep: bool) -> str:
    """What `gc` would free (or, with `sweep`, freed): one line each, then the total."""
    sweep_trash(data_dir) if sweep else None
    with warehouse.connect(Path(data_dir), read_only=not sweep) as con:
        found = unreferenced(con, Path(data_dir))
        if sweep and found:
            free(con, found)
    verb = "freed" if sweep else "would free"
    lines = [f"{verb} {i.kind} {i.name}: {i.why} ({i.size_bytes / 1e6:,.1f} MB)" for i in found]
    if not found:
        return "nothing to free: every data version and run folder is current"
    runs = sum(i.kind == "run" for i in found)
    total = sum(i.size_bytes for i in found) / 1e6
    summary = f"{verb} {total:,.1f} MB: {len(found) - runs} data version(s), {runs} run(s)"
    hint = "" if sweep else "; `vessel-pinn gc --yes` frees them"
    return "\n".join([*lines, summary + hint])
