"""The report flow: render the comparison report from the warehouse."""

from pathlib import Path

from prefect import flow

from tasks.report.report import report_task


@flow(name="report", log_prints=False)
def report_flow(
    config_path: str | None = None, data_dir: str = "data", build_dir: str = "reports/build"
) -> str:
    """Write the HTML report and return its path."""
    data_dir = str(Path(data_dir).resolve())  # stored paths must not depend on the cwd
    return report_task(data_dir, config_path, build_dir)
