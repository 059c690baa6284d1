"""Command-line interface: ``slipadapt <command>``. Each command calls one library function.

Output is human-readable by default and JSON (sorted keys) with ``--json``.
Bad input prints one line to stderr and exits with status 2.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import click

from .errors import InputError, SlipadaptError
from .grid import Grid
from .integrators import DEFAULT_INTEGRATOR, INTEGRATORS
from .params import SLIPParams

EXIT_INPUT = 2
EXIT_INTERRUPTED = 130


def _emit(as_json: bool, payload: dict, text: str) -> None:
    from .store import dumps_json

    click.echo(dumps_json(payload) if as_json else text)


def model_options(f):
    """Options for the SLIPParams constants (defaults: the paper's, §2.1)."""
    d = SLIPParams()
    opts = [
        click.option("--mass", type=float, default=d.mass, show_default=True, help="Body mass m, kg."),
        click.option("--rest-length", type=float, default=d.rest_length, show_default=True, help="Leg rest length l0, m."),
        click.option("--gravity", type=float, default=d.gravity, show_default=True, help="g, m/s^2."),
        click.option("--dt", type=float, default=d.dt, show_default=True, help="Euler time step, s."),
        click.option("--duration", type=float, default=d.duration, show_default=True, help="Episode length counted as stable, s."),
        click.option("--speed", "vx0", type=float, default=d.vx0, show_default=True, help="Start (apex) horizontal speed, m/s."),
        click.option("--height", "y0", type=float, default=d.y0, show_default=True, help="Start (apex) height, m."),
    ]
    for opt in reversed(opts):
        f = opt(f)
    return f


def _params(kw: dict) -> SLIPParams:
    return SLIPParams(**{k: kw.pop(k) for k in ("mass", "rest_length", "gravity", "dt", "duration", "vx0", "y0")})


def grid_options(f):
    """Options for the grid of starts (defaults: the paper's 40 × 40, §2.2)."""
    d = Grid()
    opts = [
        click.option("--alpha-min", type=float, default=d.alpha_min, show_default=True, help="Smallest attack angle, deg."),
        click.option("--alpha-max", type=float, default=d.alpha_max, show_default=True, help="Largest attack angle, deg."),
        click.option("--n-alpha", type=int, default=d.n_alpha, show_default=True, help="Number of attack angles."),
        click.option("--stiffness-min", type=float, default=d.stiffness_min, show_default=True, help="Smallest stiffness, N/m."),
        click.option("--stiffness-max", type=float, default=d.stiffness_max, show_default=True, help="Largest stiffness, N/m."),
        click.option("--n-stiffness", type=int, default=d.n_stiffness, show_default=True, help="Number of stiffnesses."),
    ]
    for opt in reversed(opts):
        f = opt(f)
    return f


def _grid(kw: dict) -> Grid:
    names = ("alpha_min", "alpha_max", "n_alpha", "stiffness_min", "stiffness_max", "n_stiffness")
    return Grid(**{k: kw.pop(k) for k in names})


integrator_option = click.option(
    "--integrator", type=str, default=DEFAULT_INTEGRATOR, show_default=True,
    help=f"Integrator: {' | '.join(INTEGRATORS)}.")
json_option = click.option("--json", "as_json", is_flag=True, help="Print JSON with stable keys.")


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="slipadapt")
def cli() -> None:
    """slipadapt: a SLIP model that adapts attack angle and stiffness by trial and error."""


@cli.command()
@click.option("--alpha", type=float, required=True, help="Attack angle α, degrees from the ground.")
@click.option("--stiffness", type=float, required=True, help="Leg stiffness k, N/m.")
@integrator_option
@click.option("--trajectory", type=click.Path(dir_okay=False, path_type=Path),
              help="Write the time series (t, x, y, vx, vy, phase) to this .csv or .parquet file.")
@model_options
@json_option
def episode(alpha, stiffness, integrator, trajectory, as_json, **kw):
    """Run one episode (§2.1) and report how far and how long it went."""
    from .episode import TRAJECTORY_COLUMNS, run_episode
    from .store import check_table_path, write_table

    params = _params(kw)
    if trajectory is not None:
        check_table_path(trajectory)
    res = run_episode(alpha, stiffness, params, integrator=integrator, trajectory=trajectory is not None)
    if trajectory is not None:
        write_table(trajectory, {c: res.trajectory[:, i] for i, c in enumerate(TRAJECTORY_COLUMNS)},
                    metadata=res.summary())
    text = (f"episode α = {res.alpha_deg:g}°, k = {res.stiffness:g} N/m ({res.integrator}): "
            f"{'stable' if res.stable else 'fell'} after {res.duration:.3f} s, "
            f"distance D = {res.distance:.4f} m, {res.stance_phases} stance phases, "
            f"relative energy change {res.energy_change:.3e}")
    _emit(as_json, res.summary(), text)


@cli.command()
@integrator_option
@grid_options
@model_options
@click.option("--out", type=click.Path(file_okay=False, path_type=Path),
              help="Directory for baseline.parquet and baseline.png (Fig. 3).")
@json_option
def baseline(integrator, out, as_json, **kw):
    """Map the non-learning SLIP over the grid of starts (§3.1, Fig. 3)."""
    from .baseline import baseline_map, save_baseline

    grid, params = _grid(kw), _params(kw)
    t0 = time.perf_counter()
    bmap = baseline_map(grid, params, integrator=integrator)
    seconds = time.perf_counter() - t0
    if out is not None:
        from .figures import plot_baseline, save_figure

        save_baseline(bmap, out)
        save_figure(plot_baseline(bmap), out / "baseline.png")
    payload = dict(bmap.summary(), seconds=seconds)
    text = (f"baseline ({bmap.integrator}): {bmap.stable_count} of {bmap.grid.size} starts stable "
            f"= {bmap.success_rate:.2f}% (paper §3.1: 60 of 1600 = 3.75%) in {seconds:.3f} s"
            + (f"\nwrote {out / 'baseline.parquet'} and {out / 'baseline.png'}" if out else ""))
    _emit(as_json, payload, text)


def main(argv: list[str] | None = None) -> None:
    """Console-script entry point: run the CLI, turning errors into one line and an exit status."""
    try:
        cli.main(args=argv, prog_name="slipadapt", standalone_mode=False)
    except click.exceptions.Exit as e:
        sys.exit(e.exit_code)
    except click.ClickException as e:
        click.echo(f"slipadapt: error: {e.format_message()}", err=True)
        sys.exit(EXIT_INPUT if isinstance(e, click.UsageError) else e.exit_code)
    except InputError as e:
        click.echo(f"slipadapt: error: {e}", err=True)
        sys.exit(EXIT_INPUT)
    except (KeyboardInterrupt, click.exceptions.Abort):
        click.echo("slipadapt: interrupted", err=True)
        sys.exit(EXIT_INTERRUPTED)
    except SlipadaptError as e:
        click.echo(f"slipadapt: error: {e}", err=True)
        sys.exit(1)
