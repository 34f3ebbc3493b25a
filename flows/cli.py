"""The `vessel-pinn` command line: ingest, prepare, run, and read-only SQL on the warehouse."""

import importlib
import os
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from flows import console
from flows.edge import GuardedApp, absolute, fail, guarded, setup_output, warehouse_dir

if TYPE_CHECKING:
    from tasks.config import Config

app = GuardedApp(
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    help="Physics-informed vessel trajectory prediction from AIS archives.",
)
ConfigOpt = Annotated[
    Path | None, typer.Option("--config", help="TOML config (default: flows/configs/default.toml)")
]
DataDirOpt = Annotated[
    Path, typer.Option("--data-dir", help="Where the archive, warehouse and run outputs live")
]
BuildDirOpt = Annotated[Path, typer.Option("--build-dir", help="Where reports are written")]
VerboseOpt = Annotated[bool, typer.Option("--verbose", help="Show Prefect's own logs")]
QuietOpt = Annotated[bool, typer.Option("--quiet", help="No progress lines")]


def _config(path: Path | None) -> "Config":
    """The run's config, read once here and handed to every flow."""
    from flows.edge import read_config

    return guarded(lambda: read_config(path))


GATED_FLOWS = ("flows.prepare", "flows.pipeline")  # their gates import Great Expectations


def _run_flow(target: str, *args: object) -> Any:
    """Run the flow `module:name` on `args` under one Prefect API (started here if none is
    configured); the flow's module, and GX for the gated flows, are imported while it starts."""
    from flows.api import shared_api

    module, name = target.split(":")
    preload = (module, "great_expectations") if module in GATED_FLOWS else (module,)

    def call() -> Any:
        with shared_api(preload):
            return getattr(importlib.import_module(module), name)(*args)

    return guarded(call)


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
    settings, folder = _config(config), warehouse_dir(data_dir, required=False)
    results = _run_flow("flows.ingest:ingest_flow", paths, settings, folder, source, replace)
    for r in results:
        detail = f" ({r.detail})" if r.detail else f" [{r.source}] → {', '.join(r.months)}"
        typer.echo(f"{r.status:>9}  {r.input_path}: {r.rows_written:,} rows{detail}")
        if r.warning:
            typer.secho(f"warning: {r.warning}", fg="yellow", err=True)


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
    settings, data = _config(config), warehouse_dir(data_dir)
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

    started = time.perf_counter()
    inputs = [str(f) for f in files or []]
    summary = _run_flow(
        "flows.pipeline:pipeline_flow",
        inputs,
        _config(config),
        absolute(data_dir),
        absolute(build_dir),
    )
    if summary["nothing_to_do"]:
        typer.echo("nothing to do: no new files, data and runs up to date")
    console.print_counts(data_dir)
    typer.echo(
        f"ingested {summary['ingested']} new file(s), skipped {summary['skipped']}; data version "
        f"{summary['data_version']} {summary['prepared']}; "
        f"{summary['runs']} runs, {summary['trained']} trained now"
    )
    if summary["trips"]:
        typer.echo(console.trip_points_line(summary["trips"]))
    console.print_headline(data_dir)
    typer.echo(f"report: {summary['report']}")
    typer.echo(f"wall time: {time.perf_counter() - started:,.0f} s")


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
    settings, data = _config(config), warehouse_dir(data_dir)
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
    settings, data = _config(config), warehouse_dir(data_dir)
    if plan:  # reads only: no flow, no Prefect
        from tasks.train.runs import training_plan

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

    settings = _config(config)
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
        _config(config)
    from tasks.export.export import export_text

    typer.echo(guarded(lambda: export_text(data_dir, out)))


@app.command()
def status(
    config: ConfigOpt = None,
    data_dir: DataDirOpt = Path("data"),
    build_dir: BuildDirOpt = Path("reports/build"),
) -> None:
    """What the data dir holds: months, rows per stage, data version, runs, latest report."""
    from tasks.inspect.status import status_text

    settings = _config(config)
    typer.echo(guarded(lambda: status_text(data_dir, settings, build_dir)))


@app.command()
def sql(
    query: Annotated[str, typer.Argument(help="A read-only SQL query")],
    format: Annotated[str, typer.Option("--format", help="table, csv or json")] = "table",
    config: ConfigOpt = None,
    data_dir: DataDirOpt = Path("data"),
) -> None:
    """Run a read-only query on the warehouse and print the result."""
    if config is not None:  # accepted like every command; the warehouse needs no settings
        _config(config)
    import duckdb

    from tasks import warehouse

    if format not in ("table", "csv", "json"):
        fail(ValueError(f"--format must be table, csv or json, not {format!r}"))
    if not query.strip():
        fail(ValueError("an empty query; e.g. vessel-pinn sql 'select count(*) from runs'"))
    try:
        warehouse.check_read_only(query)
        con = warehouse.query_connection(data_dir)
        relation = con.sql(query)
        if relation is not None:
            console.print_relation(relation, format)
    except (warehouse.StageError, duckdb.Error) as exc:
        fail(exc)


def _str(path: Path | None) -> str | None:
    return None if path is None else str(path)


if __name__ == "__main__":
    app()
