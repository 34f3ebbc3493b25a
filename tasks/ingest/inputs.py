"""Which input files an ingest accepts: regular files outside the data dir, whole containers."""

import stat
from pathlib import Path

from tasks.ingest import archive
from tasks.ingest.readers import ReadError, check_container
from tasks.paths import DataDir


class IngestError(RuntimeError):
    """An input that cannot be ingested; nothing was written."""


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISFIFO(mode):
        return "a fifo"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    return "a socket" if stat.S_ISSOCK(mode) else "not a regular file"


def opened(path: Path, data_dir: Path) -> Path:
    """The real path of an input that is a regular file outside the data dir (its inbox
    aside) and whose container is sound; else an IngestError naming it."""
    given = Path(path).absolute()
    try:
        mode = given.stat().st_mode
        if not stat.S_ISREG(mode):
            raise IngestError(f"{given}: not a regular file ({_kind(mode)}); give a dump file")
        real = given.resolve(strict=True)
        _outside_data_dir(real, Path(data_dir))
        check_container(real)
    except FileNotFoundError:
        raise IngestError(f"{given}: no such file") from None
    except (OSError, RuntimeError) as exc:  # a symlink loop, a name too long, no permission
        raise IngestError(f"{str(given)[:300]}: cannot open: {exc}") from exc
    except ReadError as exc:
        raise IngestError(str(exc)) from exc
    return real


def _outside_data_dir(real: Path, data_dir: Path) -> None:
    """Refuse a file of the data dir's own (its archive, runs, prepared data): not a dump."""
    data = DataDir(data_dir.resolve())
    if real.is_relative_to(data.root) and not real.is_relative_to(data.inbox.resolve()):
        raise IngestError(
            f"{real}: inside the data dir {data.root}, which holds the archive and what is "
            "made from it; ingesting it would store its rows twice. Ingest dumps from outside "
            "it, or drop them in its inbox/"
        )


def refuse_reissue(path: Path, previous: archive.ManifestEntry | None, replace: bool) -> None:
    """Refuse an input ingested before with other content, unless `replace`."""
    if previous is not None and not replace:
        raise IngestError(
            f"{path}: was ingested before with other content (sha256 {previous.sha256[:12]}…, "
            f"{previous.rows_written:,} rows); pass --replace to swap its rows for the new ones"
        )


class IngestRefused(IngestError):
    """Some inputs of one ingest were refused (the others stored): every input's result."""

    def __init__(self, results: list, refused: list[str]) -> None:
        super().__init__(results, refused)
        self.results, self.refused = results, refused

    def __str__(self) -> str:
        if len(self.results) == 1:
            return self.refused[0]
        stored = len(self.results) - len(self.refused)
        head = f"refused {len(self.refused)} of {len(self.results)} files ({stored} stored)"
        return head + ": " + "\n".join(self.refused)
