"""The report flow: render the comparison report from the warehouse."""

from pathlib import Path

from prefect import flow

from tasks.config import Config
from tasks.report.report import report_task


@flow(name="report", log_prints=False)
def report_flow(config: Config, data_dir: Path, build_dir: Path) -> str:
    """Write the HTML report and return its path."""
    return report_task(data_dir, config.report, config.source_text, build_dir)
