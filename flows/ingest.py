"""The ingest flow: raw dump files into the canonical archive, one atomic task per file."""

from pathlib import Path

from prefect import flow

from tasks.config import Config
from tasks.ingest.files import IngestResult, ingest_file_task
from tasks.ingest.inputs import IngestError, IngestRefused
from tasks.ingest.interrupt import IngestInterrupted, check_interrupt


@flow(name="ingest", log_prints=False)
def ingest_flow(
    paths: list[str],
    config: Config,
    data_dir: Path,
    source: str | None = None,
    replace: bool = False,
) -> list[IngestResult]:
    """Ingest every file; each lands whole or not at all. Refusals do not stop the others:
    the flow fails after them all, with every file's result. SIGINT stops it at the next
    chunk."""
    results, refused = [], []
    for path in paths:
        try:
            check_interrupt(Path(path))
            results.append(
                ingest_file_task(
                    Path(path), data_dir, config.ingest, config.sources, source, replace
                )
            )
        except IngestInterrupted as exc:  # SIGINT: stop here, with what was stored before
            raise IngestInterrupted(str(exc), results) from None
        except IngestError as exc:
            refused.append(str(exc))
            results.append(IngestResult(str(path), "refused", "", 0, 0, (), detail=str(exc)))
    if refused:
        raise IngestRefused(results, refused)
    return results
