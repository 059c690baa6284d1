"""Command-line interface: ``slipadapt <command>``. Each command calls one library function.

Output is human-readable by default and JSON (sorted keys) with ``--json``.

Exit status: 0 success; 2 for anything the user has to fix — bad input, an
output directory that holds other results or is in use by another run, a
damaged stored result, a file that cannot be written or read (full disk,
permissions) — with one line on stderr naming the cause; 130 when
interrupted (finished chunks are kept); 1 for an error slipadapt did not
foresee (a bug: please report it). Warnings (a damaged chunk set aside and
computed again, say) are printed as one ``slipadapt: warning:`` line each.
"""

from __future__ import annotations

import signal
import sys
import warnings

import click

from ..errors import SlipadaptError, SlipadaptWarning, quote
from .commands import cli

EXIT_INPUT = 2
EXIT_INTERRUPTED = 130

__all__ = ["cli", "main"]


def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    if issubclass(category, SlipadaptWarning):
        click.echo(f"slipadapt: warning: {quote(message, 300)}", err=True)
    else:
        _default_show(message, category, filename, lineno, file, line)


_default_show = warnings.showwarning


def _fail(message: str, status: int = EXIT_INPUT):
    click.echo(f"slipadapt: error: {' '.join(str(message).split())}", err=True)
    sys.exit(status)


def main(argv: list[str] | None = None) -> None:
    """Console-script entry point: run the CLI, turning errors into one line and an exit status."""
    previous = warnings.showwarning
    warnings.showwarning = _show_warning
    try:
        cli.main(args=argv, prog_name="slipadapt", standalone_mode=False)
    except click.exceptions.Exit as e:
        sys.exit(e.exit_code)
    except click.ClickException as e:
        _fail(quote(e.format_message(), 200), EXIT_INPUT if isinstance(e, click.UsageError) else e.exit_code)
    except (KeyboardInterrupt, click.exceptions.Abort):
        click.echo("slipadapt: interrupted; finished chunks are kept, run the same command to resume", err=True)
        sys.exit(EXIT_INTERRUPTED)
    except SlipadaptError as e:
        _fail(str(e))
    except MemoryError:
        _fail("out of memory; use a smaller grid or fewer rule sets (docs/limits.md)")
    except OSError as e:
        where = f" {quote(e.filename)}" if getattr(e, "filename", None) else ""
        _fail(f"input/output error{where}: {e.strerror or quote(str(e))}")
    finally:
        warnings.showwarning = previous
        if argv is None:
            # The console script's work is done (or has failed cleanly); a Ctrl-C arriving while the
            # interpreter shuts down would otherwise kill it with no message and status -2.
            signal.signal(signal.SIGINT, signal.SIG_IGN)
