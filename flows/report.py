"""The report flow: render the comparison report from the warehouse."""

from prefect import flow

from tasks.report import report_task


@flow(name="report", log_prints=False)
def report_flow(
    config_path: str | None = None, data_dir: str = "data", build_dir: str = "reports/build"
) -> str:
    """Write the HTML report and return its path."""
    return report_task(data_dir, config_path, build_dir)
