"""The `vessel-pinn` command line: ingest, prepare, run, and read-only SQL on the warehouse."""

import os
import sys
from pathlib import Path
from typing import Annotated

import typer

from flows import console


class _App(typer.Typer):
    """The command line; an unexpected exception is one line, its traceback in a log file."""

    def __call__(self, *args: object, **kwargs: object) -> object:
        try:
            return super().__call__(*args, **kwargs)
        except Exception as exc:  # anything the commands did not expect
            log = _crash_log()
            typer.secho(
                f"error: unexpected {type(exc).__name__}: {exc} (traceback: {log})",
                fg="red",
                err=True,
            )
            raise SystemExit(1) from None


def _crash_log() -> Path:
    """Write the current traceback under `<data-dir>/logs/` (else the temp dir); its path."""
    import tempfile
    import traceback
    from datetime import UTC, datetime

    argv = sys.argv
    data_dir = (
        Path(argv[argv.index("--data-dir") + 1]) if "--data-dir" in argv[:-1] else Path("data")
    )
    name = f"crash-{datetime.now(UTC).strftime('%Y%m%dT%H%M%S%fZ')}.log"
    for folder in (data_dir / "logs", Path(tempfile.gettempdir())):
        try:
            folder.mkdir(parents=True, exist_ok=True)
            (folder / name).write_text(" ".join(argv) + "\n\n" + traceback.format_exc())
            return folder / name
        except OSError:
            continue
    return Path(name)


app = _App(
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


def _setup(verbose: bool, quiet: bool) -> None:
    # Before Prefect is imported: its log level is read once, at import. Without --verbose an
    # expected failure is our one `error:` line, not Prefect's log of the failed task run.
    os.environ["PREFECT_LOGGING_LEVEL"] = "INFO" if verbose else "CRITICAL"
    if "prefect" in sys.modules:  # already imported (a caller in-process): set its loggers too
        import logging

        level = logging.INFO if verbose else logging.CRITICAL
        for name in [n for n in logging.root.manager.loggerDict if n.startswith("prefect")]:
            logging.getLogger(name).setLevel(level)
    from tasks import progress

    progress.enable(sys.stderr.isatty() and not quiet)


def _fail(exc: Exception) -> None:
    text = " / ".join(line.strip() for line in str(exc).splitlines() if line.strip())
    text = "".join(c if c.isprintable() else "?" for c in text)
    typer.secho(f"error: {text}", fg="red", err=True)
    raise typer.Exit(code=1)


def _expected_errors() -> tuple[type[Exception], ...]:
    from flows.train_grid import GridFailed
    from tasks.config import ConfigError
    from tasks.ingest.files import IngestError
    from tasks.prepare.quality import GateFailed
    from tasks.warehouse import StageError

    return (ConfigError, IngestError, GateFailed, StageError, GridFailed)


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
    _setup(verbose, quiet)
    from flows.api import shared_api
    from flows.ingest import ingest_flow

    paths = [str(f) for f in files]
    try:
        with shared_api():
            results = ingest_flow(paths, _str(config), str(data_dir), source, replace)
    except _expected_errors() as exc:
        _fail(exc)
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
    _setup(verbose, quiet)
    if until not in ("clean", "trips", "windows"):
        _fail(ValueError(f"--until must be clean, trips or windows, not {until!r}"))
    from flows.api import shared_api
    from flows.prepare import prepare_flow

    try:
        with shared_api():
            outcome = prepare_flow(_str(config), str(data_dir), until)
    except _expected_errors() as exc:
        _fail(exc)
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
    _setup(verbose, quiet)
    import time

    from flows.api import shared_api
    from flows.pipeline import pipeline_flow

    started = time.perf_counter()
    try:
        with shared_api():
            summary = pipeline_flow(
                [str(f) for f in files or []], _str(config), str(data_dir), str(build_dir)
            )
    except _expected_errors() as exc:
        _fail(exc)
    if summary["nothing_to_do"]:
        typer.echo("nothing to do: no new files, data and runs up to date")
    console.print_counts(data_dir)
    typer.echo(
        f"ingested {summary['ingested']} new file(s), skipped {summary['skipped']}; data version "
        f"{summary['data_version']} {summary['prepared']}; "
        f"{summary['runs']} runs, {summary['trained']} trained now"
    )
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
    _setup(verbose, quiet)
    from flows.api import shared_api
    from flows.report import report_flow

    try:
        with shared_api():
            path = report_flow(_str(config), str(data_dir), str(build_dir))
    except _expected_errors() as exc:
        _fail(exc)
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
    _setup(verbose, quiet)
    from flows.api import shared_api
    from flows.train_grid import train_flow

    try:
        with shared_api():
            outcome = train_flow(_str(config), str(data_dir), plan)
    except _expected_errors() as exc:
        _fail(exc)
    if plan:
        typer.echo(outcome["plan"])
    else:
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
    import os

    if not os.environ.get("PREFECT_API_URL"):
        _fail(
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
    import os

    from tasks import warehouse
    from tasks.config import load_config
    from tasks.train.predict import predict_file

    try:
        settings = load_config(config)
        con = warehouse.connect(data_dir, read_only=True)
        try:
            frame = predict_file(con, run, input, settings, source, max_age_min)
        finally:
            con.close()
    except _expected_errors() as exc:
        _fail(exc)
    tmp = out.with_name(f".{out.name}.tmp")
    frame.write_parquet(tmp)
    os.replace(tmp, out)
    predicted = frame.filter(frame["status"] == "predicted")["mmsi"].n_unique()
    skipped = frame.filter(frame["status"] == "skipped").height
    typer.echo(f"{out}: {predicted} vessels predicted, {skipped} skipped (see the reason column)")


@app.command()
def status(
    config: ConfigOpt = None,
    data_dir: DataDirOpt = Path("data"),
    build_dir: BuildDirOpt = Path("reports/build"),
) -> None:
    """What the data dir holds: months, rows per stage, data version, runs, latest report."""
    from tasks import warehouse
    from tasks.config import load_config
    from tasks.report.status import describe_status

    try:
        settings = load_config(config)
        con = warehouse.connect(data_dir, read_only=True)
    except _expected_errors() as exc:
        _fail(exc)
    try:
        typer.echo(describe_status(con, data_dir, settings, build_dir))
    finally:
        con.close()


@app.command()
def sql(
    query: Annotated[str, typer.Argument(help="A read-only SQL query")],
    format: Annotated[str, typer.Option("--format", help="table, csv or json")] = "table",
    config: ConfigOpt = None,
    data_dir: DataDirOpt = Path("data"),
) -> None:
    """Run a read-only query on the warehouse and print the result."""
    if config is not None:  # accepted like every command; the warehouse needs no settings
        from tasks.config import ConfigError, load_config

        try:
            load_config(config)
        except ConfigError as exc:
            _fail(exc)
    import duckdb

    from tasks import warehouse

    if format not in ("table", "csv", "json"):
        _fail(ValueError(f"--format must be table, csv or json, not {format!r}"))
    if not query.strip():
        _fail(ValueError("an empty query; e.g. vessel-pinn sql 'select count(*) from runs'"))
    try:
        con = warehouse.connect(data_dir, read_only=True)
        relation = con.sql(query)
        if relation is not None:
            console.print_relation(relation, format)
    except (warehouse.StageError, duckdb.Error) as exc:
        _fail(exc)


def _str(path: Path | None) -> str | None:
    return None if path is None else str(path)


if __name__ == "__main__":
    app()
