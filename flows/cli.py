"""The `vessel-pinn` command line: ingest, prepare, run, and read-only SQL on the warehouse."""

import importlib
import os
from pathlib import Path
from typing import Annotated, Any

import typer

from flows import console
from flows.edge import GuardedApp, absolute, fail, guarded, setup_output, warehouse_dir
from flows.options import BuildDirOpt, ConfigOpt, DataDirOpt, QuietOpt, VerboseOpt, config_of
from flows.read_commands import sql, status, verify

app = GuardedApp(
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    help="Physics-informed vessel trajectory prediction from AIS archives.",
)
for command in (status, sql, verify):  # the commands that only read
    app.command()(command)
GATED_FLOWS = ("flows.prepare", "flows.pipeline")  # their gates import Great Expectations


def _run_flow(target: str, *args: object, passing: tuple[type[Exception], ...] = ()) -> Any:
    """Run the flow `module:name` on `args` under one Prefect API (started here if none is
    configured); the flow's module, and GX for the gated flows, are imported while it starts.
    The `passing` errors reach the command as they are."""
    from flows.api import shared_api

    module, name = target.split(":")
    preload = (module, "great_expectations") if module in GATED_FLOWS else (module,)

    def call() -> Any:
        with shared_api(preload):
            return getattr(importlib.import_module(module), name)(*args)

    return guarded(call, passing)


@app.command()
def ingest(
    files: Annotated[
        list[Path], typer.Argument(help="AIS dump files (.csv, .zip, .traj, .parquet)")
    ],
    source: Annotated[
        str | None,
        typer.Option(
            help="Source name: noaa, dma, tracktable, parquet or a name declared under "
            "\\[sources.NAME] in the config"
        ),
    ] = None,
    replace: Annotated[bool, typer.Option(help="Swap out rows of a re-issued file")] = False,
    config: ConfigOpt = None,
    data_dir: DataDirOpt = Path("data"),
    verbose: VerboseOpt = False,
    quiet: QuietOpt = False,
) -> None:
    """Ingest raw dump files into the canonical Parquet archive (idempotent by content)."""
    setup_output(verbose, quiet)
    paths = [str(f) for f in files]
    settings, folder = config_of(config), warehouse_dir(data_dir, required=False)
    from tasks.ingest.inputs import IngestRefused
    from tasks.ingest.interrupt import IngestInterrupted, stopping_at_chunks

    args, interrupted = (paths, settings, folder, source, replace), None
    try:
        with stopping_at_chunks():
            several = (IngestRefused,) if len(paths) > 1 else ()  # one file: one error line
            passing = (*several, IngestInterrupted)
            results = _run_flow("flows.ingest:ingest_flow", *args, passing=passing)
    except IngestRefused as exc:  # the others were stored: account for each file, then fail
        results = exc.results
    except IngestInterrupted as exc:
        results, interrupted = exc.results, exc
    console.print_ingested(results, len(paths))
    if interrupted is not None:
        typer.secho(f"interrupted: {interrupted}", fg="red", err=True)
        raise typer.Exit(code=130)
    if any(r.status == "refused" for r in results):
        raise typer.Exit(code=1)


@app.command()
def prepare(
    until: Annotated[
        str, typer.Option(help="Last stage to build: clean, trips or windows")
    ] = "windows",
    config: ConfigOpt = None,
    data_dir: DataDirOpt = Path("data"),
    verbose: VerboseOpt = False,
    quiet: QuietOpt = False,
) -> None:
    """Build the warehouse stages from the archive, with a data-quality gate after each."""
    setup_output(verbose, quiet)
    if until not in ("clean", "trips", "windows"):
        fail(ValueError(f"--until must be clean, trips or windows, not {until!r}"))
    settings, data = config_of(config), warehouse_dir(data_dir)
    from tasks.dataset.version import shaping_settings
    from tasks.prepare.publish import up_to_date

    shaping = shaping_settings(settings)  # nothing new: answered without a flow, Prefect or GX
    outcome = until == "windows" and guarded(lambda: up_to_date(data, shaping, settings.warehouse))
    outcome = outcome or _run_flow("flows.prepare:prepare_flow", settings, data, until)
    console.print_prepared(outcome)
    console.print_counts(data_dir)


@app.command()
def run(
    files: Annotated[list[Path] | None, typer.Argument(help="Files to ingest first")] = None,
    config: ConfigOpt = None,
    data_dir: DataDirOpt = Path("data"),
    build_dir: BuildDirOpt = Path("reports/build"),
    verbose: VerboseOpt = False,
    quiet: QuietOpt = False,
) -> None:
    """Ingest FILES (else the inbox, else the bundled sample), prepare, train and report."""
    setup_output(verbose, quiet)
    import time

    from flows.pipeline import ReportedWithFailures

    started, inputs = time.perf_counter(), [str(f) for f in files or []]
    try:
        summary, failure = (
            _run_flow(
                "flows.pipeline:pipeline_flow",
                inputs,
                config_of(config),
                absolute(data_dir),
                absolute(build_dir),
            ),
            None,
        )
    except ReportedWithFailures as exc:  # the rest was reported: print it, then fail
        summary, failure = exc.summary, exc
    console.print_run(summary, data_dir)
    typer.echo(f"wall time: {time.perf_counter() - started:,.0f} s")
    if failure is not None:
        typer.secho(f"error: {failure.failures}", fg="red", err=True)
        typer.echo(f"report (of every run that completed): {summary['report']}")
        raise typer.Exit(code=1)
    typer.echo(f"report: {summary['report']}")


@app.command()
def report(
    config: ConfigOpt = None,
    data_dir: DataDirOpt = Path("data"),
    build_dir: BuildDirOpt = Path("reports/build"),
    verbose: VerboseOpt = False,
    quiet: QuietOpt = False,
) -> None:
    """Render the self-contained HTML comparison report and print its path."""
    setup_output(verbose, quiet)
    settings, data = config_of(config), warehouse_dir(data_dir)
    path = _run_flow("flows.report:report_flow", settings, data, absolute(build_dir))
    console.print_headline(data_dir)
    typer.echo(f"report: {path}")


@app.command()
def train(
    plan: Annotated[bool, typer.Option("--plan", help="Print the runs; train nothing")] = False,
    config: ConfigOpt = None,
    data_dir: DataDirOpt = Path("data"),
    verbose: VerboseOpt = False,
    quiet: QuietOpt = False,
) -> None:
    """Train the config's grid on the prepared windows (finished runs are not trained again)."""
    setup_output(verbose, quiet)
    settings, data = config_of(config), warehouse_dir(data_dir)
    if plan:  # reads only: no flow, no Prefect
        from tasks.train.plan import training_plan

        typer.echo(guarded(lambda: training_plan(settings, data))["plan"])
    else:
        outcome = _run_flow("flows.train_grid:train_flow", settings, data, plan)
        typer.echo(
            f"data version {outcome['data_version']}: {outcome['runs']} runs, "
            f"{outcome['trained']} trained now"
        )


@app.command()
def serve(
    config: ConfigOpt = None,
    data_dir: DataDirOpt = Path("data"),
    build_dir: BuildDirOpt = Path("reports/build"),
    cron: Annotated[str | None, typer.Option(help="Override the cron of prefect.yaml")] = None,
) -> None:
    """Serve the monthly deployment (needs a Prefect server at PREFECT_API_URL); blocks."""
    if not os.environ.get("PREFECT_API_URL"):
        fail(
            RuntimeError(
                "serve needs a Prefect server: `prefect server start`, then set PREFECT_API_URL"
            )
        )
    from flows.deploy import serve_monthly

    serve_monthly(_str(config), str(data_dir), str(build_dir), cron)


@app.command()
def predict(
    run: Annotated[
        str,
        typer.Option(
            "--run", help="A run_id (a model or a baseline), or best (lowest validation ADE)"
        ),
    ],
    input: Annotated[Path, typer.Option("--input", help="A new dump (any ingestible format)")],
    out: Annotated[Path, typer.Option("--out", help="Where to write the predictions (.parquet)")],
    source: Annotated[
        str | None, typer.Option(help="The input's source, as for ingest (default: detected)")
    ] = None,
    max_age_min: Annotated[
        float,
        typer.Option(
            help="Skip vessels whose last fix is older than this before the input's newest"
        ),
    ] = 30.0,
    config: ConfigOpt = None,
    data_dir: DataDirOpt = Path("data"),
) -> None:
    """Predict the next positions of every vessel in a dump with a trained run."""
    from tasks.predict.predict import write_predictions

    settings = config_of(config)
    predicted, skipped = guarded(
        lambda: write_predictions(data_dir, run, input, out, settings, source, max_age_min)
    )
    typer.echo(f"{out}: {predicted} vessels predicted, {skipped} skipped (see the reason column)")


@app.command()
def export(
    out: Annotated[Path, typer.Option("--out", help="A folder for the GeoParquet and GeoJSON")],
    config: ConfigOpt = None,
    data_dir: DataDirOpt = Path("data"),
) -> None:
    """Test tracks, predicted tracks and regions as GeoParquet and GeoJSON (QGIS, GeoPandas)."""
    if config is not None:  # accepted like every command; the export needs no settings
        config_of(config)
    from tasks.export.export import export_text

    typer.echo(guarded(lambda: export_text(data_dir, out)))


@app.command()
def gc(
    yes: Annotated[bool, typer.Option("--yes", help="Free them (without: only list them)")] = False,
    data_dir: DataDirOpt = Path("data"),
) -> None:
    """List the data versions and run folders nothing current refers to; --yes frees them."""
    from tasks.inspect.gc import gc_text

    typer.echo(guarded(lambda: gc_text(data_dir, yes)))


def _str(path: Path | None) -> str | None:
    return None if path is None else str(path)


if __name__ == "__main__":
    app()
