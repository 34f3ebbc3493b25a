"""The whole pipeline as one flow: ingest what is new, prepare, train the grid, report."""

from pathlib import Path

from prefect import flow

from flows.ingest import ingest_flow
from flows.prepare import prepare_flow
from flows.report import report_flow
from flows.train_grid import train_flow
from tasks.config import Config
from tasks.paths import DataDir
from tasks.report.builds import up_to_date_report_task
from tasks.samples import bundled_sample_path
from tasks.train.plan import failed_runs_text

INBOX_SUFFIXES = (".csv", ".zip", ".traj", ".parquet")


def inbox_files(data_dir: Path) -> list[str]:
    """Dump files waiting in `<data-dir>/inbox/`, in name order."""
    inbox = DataDir(data_dir).inbox
    return sorted(str(p) for p in inbox.glob("*") if p.suffix.lower() in INBOX_SUFFIXES)


class ReportedWithFailures(RuntimeError):
    """Some runs failed; the rest was scored and reported. `summary` is what `run` prints."""

    def __init__(self, failures: str, summary: dict) -> None:
        super().__init__(failures, summary)
        self.failures, self.summary = failures, summary

    def __str__(self) -> str:
        return f"{self.failures}; the report of the rest: {self.summary['report']}"


@flow(name="pipeline", log_prints=False)
def pipeline_flow(files: list[str], config: Config, data_dir: Path, build_dir: Path) -> dict:
    """Ingest FILES, else the inbox, else the bundled sample when the config asks; then the rest.
    Failed runs do not stop the report; the flow fails after it, naming them and the report."""
    inputs = files or inbox_files(data_dir)
    if not inputs and config.ingest.bundled_sample:
        inputs = [str(bundled_sample_path())]
    results = ingest_flow(inputs, config, data_dir) if inputs else []
    new = sum(r.status != "skipped" for r in results)
    prepared = prepare_flow(config, data_dir)
    trained = train_flow(config, data_dir, raise_failed=False)
    idle = new == 0 and prepared["status"] == "up to date" and trained["trained"] == 0
    existing = up_to_date_report_task(data_dir) if idle else None
    idle = existing is not None  # a report of exactly these data and runs exists
    report = existing if idle else report_flow(config, data_dir, build_dir)
    summary = {"ingested": new, "skipped": len(results) - new, "prepared": prepared["status"]}
    summary["trips"] = prepared.get("trips")
    summary |= trained | {"report": report, "nothing_to_do": idle}
    if trained["failed"]:
        failures = failed_runs_text(trained["failed"], trained["runs"])
        raise ReportedWithFailures(failures, summary)
    return summary
