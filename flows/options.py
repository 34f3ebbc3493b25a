"""The options every command shares, and the config a command reads once."""

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from flows.edge import guarded

if TYPE_CHECKING:
    from tasks.config import Config

ConfigOpt = Annotated[
    Path | None, typer.Option("--config", help="TOML config (default: flows/configs/default.toml)")
]
DataDirOpt = Annotated[
    Path, typer.Option("--data-dir", help="Where the archive, warehouse and run outputs live")
]
BuildDirOpt = Annotated[Path, typer.Option("--build-dir", help="Where reports are written")]
VerboseOpt = Annotated[bool, typer.Option("--verbose", help="Show Prefect's own logs")]
QuietOpt = Annotated[bool, typer.Option("--quiet", help="No progress lines")]


def config_of(path: Path | None) -> "Config":
    """The run's config, read once here and handed to every flow."""
    from flows.edge import read_config

    return guarded(lambda: read_config(path))
