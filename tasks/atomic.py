"""The one atomic writer: build a file or folder under a hidden name, then rename it into place."""

import os
import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path


def staging_path(target: Path) -> Path:
    """The hidden sibling of `target` that this process writes before renaming it into place."""
    return target.with_name(f".{target.name}.tmp-{os.getpid()}")


def remove(path: Path) -> None:
    """Delete a file, link or folder if it is there."""
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path, ignore_errors=True)
    else:
        path.unlink(missing_ok=True)


@contextmanager
def replacing(target: Path, folder: bool = False) -> Iterator[Path]:
    """Yield a fresh staging path (a made folder if `folder`); on success it replaces `target`.

    On any error the staging path is removed and `target` is left as it was.
    """
    target = Path(target)
    staging = staging_path(target)
    remove(staging)
    if folder:
        staging.mkdir(parents=True)
    else:
        staging.parent.mkdir(parents=True, exist_ok=True)
    try:
        yield staging
    except BaseException:
        remove(staging)
        raise
    try:
        if folder:
            remove(target)  # a rename cannot replace a folder that has files
        os.replace(staging, target)
    except BaseException:  # a target that cannot be replaced: nothing of ours stays beside it
        remove(staging)
        raise


def write_text(target: Path, text: str) -> Path:
    """Write `text` to `target` atomically; returns `target`."""
    with replacing(target) as staging:
        staging.write_text(text)
    return Path(target)
