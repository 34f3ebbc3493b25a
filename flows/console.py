"""What the command line prints: table counts, preparation outcomes, headline results, queries."""

import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING

import typer

if TYPE_CHECKING:
    import duckdb


def print_counts(data_dir: Path) -> None:
    """Row counts of every stage relation in the warehouse."""
    from tasks import warehouse
    from tasks.cleaning import sql_stages

    with warehouse.connect(data_dir, read_only=True) as con:
        counts = sql_stages.table_counts(con)
    width = max(len(name) for name in counts)
    typer.echo("table counts:")
    for name, rows in counts.items():
        typer.echo(f"  {name:<{width}}  {rows:>12,}")


def print_ingested(results: list, total: int) -> None:
    """A line per input (stored, skipped or refused), then, for several, the account of all
    `total`."""
    for r in results:
        if r.status == "refused":
            typer.secho(f"  refused  {r.detail}", fg="red", err=True)
            continue
        detail = f" ({r.detail})" if r.detail else f" [{r.source}] → {', '.join(r.months)}"
        typer.echo(f"{r.status:>9}  {r.input_path}: {r.rows_written:,} rows{detail}")
        if r.warning:
            typer.secho(f"warning: {r.warning}", fg="yellow", err=True)
    if total < 2:
        return
    stored = [r for r in results if r.status in ("ingested", "replaced")]
    rows = sum(r.rows_written for r in stored)
    line = f"stored {len(stored)} of {total} files, {rows:,} rows"
    counts = {s: sum(r.status == s for r in results) for s in ("skipped", "refused")}
    line += "".join(f"; {s} {n}" for s, n in counts.items() if n)
    typer.secho(line, fg="red" if counts["refused"] else None, err=bool(counts["refused"]))


def print_run(summary: dict, data_dir: Path) -> None:
    """What a `run` did: counts, the ingest, prepare and train account, the headline."""
    if summary["nothing_to_do"]:
        typer.echo("nothing to do: no new files, data and runs up to date")
    print_counts(data_dir)
    typer.echo(
        f"ingested {summary['ingested']} new file(s), skipped {summary['skipped']}; data version "
        f"{summary['data_version']} {summary['prepared']}; "
        f"{summary['runs']} runs, {summary['trained']} trained now"
    )
    if summary["trips"]:
        typer.echo(trip_points_line(summary["trips"]))
    print_headline(data_dir)


def trip_points_line(trips: dict) -> str:
    """What this prepare cleaned, and how many trips it interpolated or took from the cache."""
    months = trips.get("cleaned_months")
    cleaned = (
        "every month" if months is None else f"only the months {', '.join(months) or '(none)'}"
    )
    return (
        f"cleaned {cleaned}; trip points: {trips['interpolated']:,} trips interpolated, "
        f"{trips['cached']:,} unchanged since an earlier prepare (taken from the cache)"
    )


def print_prepared(outcome: dict) -> None:
    """The data version, whether work was done, and each stage's removals."""
    typer.echo(f"data version {outcome['data_version']}: {outcome['status']}")
    if outcome["status"] == "up to date":
        typer.echo("nothing changed since it was prepared: no work done")
    if trips := outcome.get("trips"):
        typer.echo(trip_points_line(trips))
    for stage in outcome["stages"]:
        removed = ", ".join(f"{k} {v:,}" for k, v in stage.removed.items() if v) or "none"
        typer.echo(
            f"  {stage.stage}: {stage.rows_in:,} in, {stage.rows_out:,} out; removed: {removed}"
        )


def print_headline(data_dir: Path) -> None:
    """Each failed run, the verdict and the Case 1 results table, best ADE first."""
    import duckdb

    from tasks import warehouse
    from tasks.dataset.facts import current_facts, minutes, step_of
    from tasks.dataset.version import current_version
    from tasks.report.failures import failed_runs, failure_line

    con = warehouse.connect(data_dir, read_only=True)
    try:
        for run in failed_runs(con, current_version(con)):
            typer.secho(failure_line(run), fg="red")
        facts = current_facts(data_dir, current_version(con))
        step = {"minutes_per_step": minutes(1, step_of(facts))}
        relation = warehouse.relation(con, "report_console_headline", step)
        typer.echo("headline (Case 1, test split, λ chosen on validation; skill against the best")
        typer.echo("baseline, chosen on validation):")
        relation.show(max_rows=40, max_width=200)
        _print_verdicts(con, facts)
    except duckdb.Error:
        typer.echo("(no results yet)")
    finally:
        con.close()


def _print_verdicts(con: "duckdb.DuckDBPyConnection", facts: object) -> None:
    from tasks.dataset.facts import step_of
    from tasks.evaluate.comparisons import LOW_POWER_VESSELS
    from tasks.report import verdict

    if period := verdict.period_tested(con, facts):
        typer.echo(period)
    for found in verdict.verdicts(con, step_of(facts)):
        typer.echo(found["sentence"])
        if found["warning"]:
            typer.secho(f"warning: {found['warning']}", fg="yellow")
    for entry in verdict.physics_verdicts(con):
        typer.echo(verdict.physics_sentence(entry))
    for warning in verdict.warnings(con, LOW_POWER_VESSELS):
        typer.secho(f"warning: {warning}", fg="yellow")


NESTED = ("[]", "STRUCT", "MAP", "UNION", "[")  # DuckDB type names of nested values
BATCH_ROWS = 65_536


def _nested(relation: "duckdb.DuckDBPyRelation", markers: tuple[str, ...]) -> list[str]:
    kinds = zip(relation.columns, relation.types, strict=True)
    return [name for name, kind in kinds if any(m in str(kind) for m in markers)]


def _flat(
    relation: "duckdb.DuckDBPyRelation", markers: tuple[str, ...] = NESTED
) -> "duckdb.DuckDBPyRelation":
    """The relation with every nested column (list, struct, map) as JSON text."""
    nested = _nested(relation, markers)
    if not nested:
        return relation
    quoted = {name: '"' + name.replace('"', '""') + '"' for name in relation.columns}
    columns = [
        f"to_json({quoted[n]})::varchar as {quoted[n]}" if n in nested else quoted[n]
        for n in relation.columns
    ]
    return relation.select(", ".join(columns))


def print_relation(relation: "duckdb.DuckDBPyRelation", format: str) -> None:
    """A query result as a table, CSV or JSON on stdout, streamed in batches of rows."""
    if format == "table":
        relation.show(max_rows=10_000, max_width=10_000)
        return
    maps = _nested(relation, ("MAP",))  # JSON: maps as objects, other nested values as they are
    flat = _flat(relation) if format == "csv" else _flat(relation, ("MAP",))
    batches = flat.fetch_record_batch(BATCH_ROWS)
    sys.stdout.flush()
    if format == "csv":
        import pyarrow.csv as pacsv

        with pacsv.CSVWriter(sys.stdout.buffer, batches.schema) as writer:
            for batch in batches:
                writer.write_batch(batch)
    else:
        first = True
        sys.stdout.write("[")
        for batch in batches:
            for row in batch.to_pylist():
                row |= {name: json.loads(row[name]) for name in maps if row[name] is not None}
                sys.stdout.write(("\n" if first else ",\n") + json.dumps(row, default=str))
                first = False
        sys.stdout.write("\n]\n")
    sys.stdout.flush()
