"""The repository: its root, and digests of its code by package (what versions data and runs)."""

import hashlib
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[1]


def code_files(name: str) -> list[Path]:
    """The files a code name stands for: a dotted package (every `.py` under it) or module of
    the repository (`tasks.cleaning`, `models.geodesy`), or a folder of SQL or templates
    (`sql/marts`: every file under it)."""
    if "/" in name:
        return sorted(p for p in (REPO_ROOT / name).rglob("*") if p.is_file())
    path = REPO_ROOT / name.replace(".", "/")
    return sorted(path.rglob("*.py")) if path.is_dir() else [path.with_suffix(".py")]


def digest_code(*names: str) -> str:
    """Hash, paths and contents, of the code under packages and folders (`code_files`): what
    names a version of the code that shapes data, runs or reports. No list of files is kept:
    a file added to or moved within a package is in its digest."""
    digest = hashlib.sha256()
    for name in names:
        files = code_files(name)
        if not files:
            raise FileNotFoundError(f"no code under {name!r}")
        for file in files:
            digest.update(file.relative_to(REPO_ROOT).as_posix().encode() + file.read_bytes())
    return digest.hexdigest()
