"""The `abba` command line: one entry point with a subcommand per job (DESIGN.md).

User errors (bad file, bad flag, bad value) print one line naming the file, line or
key and what is wrong, and exit with status 2: never a traceback.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Annotated, NoReturn

import typer

from abba import Network, NetworkError
from abba.display import describe, render_text

app = typer.Typer(add_completion=False, no_args_is_help=True,
                  help="ABBA behaviour networks and the two-robot cleaning simulator.")

USAGE_ERROR = 2


@app.callback()
def root() -> None:
    """ABBA behaviour networks and the two-robot cleaning simulator."""


def fail(message: str) -> NoReturn:
    """Report a user error in one line on stderr and exit 2."""
    typer.echo(f"abba: error: {message}", err=True)
    raise typer.Exit(USAGE_ERROR)


def load_network(path: Path) -> Network:
    try:
        return Network.from_yaml(path)
    except NetworkError as exc:
        fail(str(exc))
    except OSError as exc:
        fail(f"{path}: cannot read: {exc.strerror or exc}")


@app.command()
def inspect(
    network: Annotated[Path, typer.Argument(help="network file (YAML)")],
    as_json: Annotated[bool, typer.Option("--json", help="print one JSON object")] = False,
) -> None:
    """Validate a network file and print its modules, conditions, goals, params and derived links."""
    net = load_network(network)
    if as_json:
        typer.echo(json.dumps(describe(net), indent=2))
    else:
        typer.echo(render_text(net, title=f"network {network}"))


def main() -> None:
    try:
        app()
    except KeyboardInterrupt:
        sys.exit(130)


if __name__ == "__main__":
    main()
