"""The ingest flow: raw dump files into the canonical archive, one atomic task per file."""

from pathlib import Path

from prefect import flow

from tasks.config import Config
from tasks.ingest.files import IngestError, IngestResult, ingest_file_task


@flow(name="ingest", log_prints=False)
def ingest_flow(
    paths: list[str],
    config: Config,
    data_dir: Path,
    source: str | None = None,
    replace: bool = False,
) -> list[IngestResult]:
    """Ingest every file; each lands whole or not at all, and failures are reported together."""
    results, failures = [], []
    for path in paths:
        try:
            results.append(
                ingest_file_task(
                    Path(path), data_dir, config.ingest, config.sources, source, replace
                )
            )
        except IngestError as exc:
            failures.append(str(exc))
    if failures:
        raise IngestError("\n".join(failures))
    return results
