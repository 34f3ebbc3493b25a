"""What the command line prints: table counts, preparation outcomes, headline results, queries."""

import json
import sys
from pathlib import Path
from typing import Literal

import typer


def print_counts(data_dir: Path) -> None:
    """Row counts of every stage relation in the warehouse."""
    from tasks import sql_stages, warehouse

    con = warehouse.connect(data_dir, read_only=True)
    try:
        counts = sql_stages.table_counts(con)
    finally:
        con.close()
    width = max(len(name) for name in counts)
    typer.echo("table counts:")
    for name, rows in counts.items():
        typer.echo(f"  {name:<{width}}  {rows:>12,}")


def print_prepared(outcome: dict) -> None:
    """The data version, whether work was done, and each stage's removals."""
    typer.echo(f"data version {outcome['data_version']}: {outcome['status']}")
    if outcome["status"] == "up to date":
        typer.echo("nothing changed since it was prepared: no work done")
    for stage in outcome["stages"]:
        removed = ", ".join(f"{k} {v:,}" for k, v in stage.removed.items() if v) or "none"
        typer.echo(
            f"  {stage.stage}: {stage.rows_in:,} in, {stage.rows_out:,} out; removed: {removed}"
        )


HEADLINE_SQL = """
select kind, architecture as model, case when kind = 'model' then size end as size,
    case when kind = 'model' then target end as target, "order", horizon * 2 as minutes,
    lam as lambda, round(ade_m) as ade_m, round(fde_m) as fde_m,
    round(skill_pct, 1) as skill_pct, round(ade_reduction_pct, 1) as ade_change_pct
from fct_results where "case" = 'case1' order by ade_m
"""


def print_headline(data_dir: Path) -> None:
    """The verdict and the Case 1 results table, best ADE first."""
    import duckdb

    from tasks import warehouse
    from tasks.comparisons import LOW_POWER_VESSELS
    from tasks.verdict import physics_sentence, physics_verdicts, verdicts, warnings

    con = warehouse.connect(data_dir, read_only=True)
    try:
        relation = con.sql(HEADLINE_SQL)
        typer.echo("headline (Case 1, test split, λ chosen on validation; skill against the best")
        typer.echo("baseline, chosen on validation):")
        relation.show(max_rows=40, max_width=200)
        for verdict in verdicts(con):
            typer.echo(verdict["sentence"])
            if verdict["warning"]:
                typer.secho(f"warning: {verdict['warning']}", fg="yellow")
        for entry in physics_verdicts(con):
            typer.echo(physics_sentence(entry))
        for warning in warnings(con, LOW_POWER_VESSELS):
            typer.secho(f"warning: {warning}", fg="yellow")
    except duckdb.Error:
        typer.echo("(no results yet)")
    finally:
        con.close()


def print_relation(relation: object, format: Literal["table", "csv", "json"] | str) -> None:
    """A query result as a table, CSV or JSON on stdout."""
    table = relation.to_arrow_table()
    if format == "table":
        relation.show(max_rows=10_000, max_width=10_000)
    elif format == "csv":
        import pyarrow.csv as pacsv

        sys.stdout.flush()
        pacsv.write_csv(table, sys.stdout.buffer)
        sys.stdout.buffer.flush()
    else:
        typer.echo(json.dumps(table.to_pylist(), default=str, indent=1))
