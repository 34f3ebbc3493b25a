"""The commands that only read the data dir: status, sql and verify."""

from pathlib import Path
from typing import Annotated

import typer

from flows import console
from flows.edge import fail, guarded
from flows.options import BuildDirOpt, ConfigOpt, DataDirOpt, config_of


def status(
    config: ConfigOpt = None,
    data_dir: DataDirOpt = Path("data"),
    build_dir: BuildDirOpt = Path("reports/build"),
) -> None:
    """What the data dir holds: months, rows per stage, data version, runs, latest report."""
    from tasks.inspect.status import status_text
    from tasks.train.grid import expand_grid

    settings = config_of(config)
    typer.echo(guarded(lambda: status_text(data_dir, settings, build_dir, expand_grid)))


def sql(
    query: Annotated[str, typer.Argument(help="A read-only SQL query")],
    format: Annotated[str, typer.Option("--format", help="table, csv or json")] = "table",
    config: ConfigOpt = None,
    data_dir: DataDirOpt = Path("data"),
) -> None:
    """Run a read-only query on the warehouse and print the result."""
    if config is not None:  # accepted like every command; the warehouse needs no settings
        config_of(config)
    import duckdb

    from tasks import user_query, warehouse

    if format not in ("table", "csv", "json"):
        fail(ValueError(f"--format must be table, csv or json, not {format!r}"))
    if not query.strip():
        fail(ValueError("an empty query; e.g. vessel-pinn sql 'select count(*) from runs'"))
    try:
        user_query.check_read_only(query)
        con = user_query.query_connection(data_dir)
        relation = con.sql(query)
        if relation is not None:
            console.print_relation(relation, format)
    except (warehouse.StageError, duckdb.Error) as exc:
        fail(exc)


def verify(data_dir: DataDirOpt = Path("data")) -> None:
    """Check the data dir, changing nothing: archive files against the manifest, the
    warehouse and its views, each prepared version's files; a line per problem, exit 1 if any."""
    from tasks.inspect.verify import verify_data_dir

    problems = guarded(lambda: verify_data_dir(data_dir))
    for problem in problems.problems:
        typer.secho(f"problem: {problem}", fg="red")
    typer.echo(problems.summary)
    if problems.problems:
        raise typer.Exit(code=1)
