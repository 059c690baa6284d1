"""Command-line interface: ``slipadapt <command>``. Each command calls one library function.

Output is human-readable by default and JSON (sorted keys) with ``--json``.
Bad input prints one line to stderr and exits with status 2.
"""

from __future__ import annotations

import sys

import click

from ..errors import InputError, SlipadaptError
from ..results.chunkstore import StoreMismatch
from .commands import cli

EXIT_INPUT = 2
EXIT_INTERRUPTED = 130

__all__ = ["cli", "main"]


def main(argv: list[str] | None = None) -> None:
    """Console-script entry point: run the CLI, turning errors into one line and an exit status."""
    try:
        cli.main(args=argv, prog_name="slipadapt", standalone_mode=False)
    except click.exceptions.Exit as e:
        sys.exit(e.exit_code)
    except click.ClickException as e:
        click.echo(f"slipadapt: error: {e.format_message()}", err=True)
        sys.exit(EXIT_INPUT if isinstance(e, click.UsageError) else e.exit_code)
    except (InputError, StoreMismatch) as e:
        click.echo(f"slipadapt: error: {e}", err=True)
        sys.exit(EXIT_INPUT)
    except (KeyboardInterrupt, click.exceptions.Abort):
        click.echo("slipadapt: interrupted; finished chunks are kept, run the same command to resume", err=True)
        sys.exit(EXIT_INTERRUPTED)
    except SlipadaptError as e:
        click.echo(f"slipadapt: error: {e}", err=True)
        sys.exit(1)
