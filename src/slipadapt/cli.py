"""Command-line interface: ``slipadapt <command>``. Each command calls one library function.

Output is human-readable by default and JSON (sorted keys) with ``--json``.
Bad input prints one line to stderr and exits with status 2.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import click

from .chunkstore import StoreMismatch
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
        click.option("--rest-length", type=float, default=d.rest_length, show_default=True,
                     help="Leg rest length l0, m."),
        click.option("--gravity", type=float, default=d.gravity, show_default=True, help="g, m/s^2."),
        click.option("--dt", type=float, default=d.dt, show_default=True, help="Euler time step, s."),
        click.option("--duration", type=float, default=d.duration, show_default=True,
                     help="Episode length counted as stable, s."),
        click.option("--speed", "vx0", type=float, default=d.vx0, show_default=True,
                     help="Start (apex) horizontal speed, m/s."),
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
        click.option("--alpha-min", type=float, default=d.alpha_min, show_default=True,
                     help="Smallest attack angle, deg."),
        click.option("--alpha-max", type=float, default=d.alpha_max, show_default=True,
                     help="Largest attack angle, deg."),
        click.option("--n-alpha", type=int, default=d.n_alpha, show_default=True, help="Number of attack angles."),
        click.option("--stiffness-min", type=float, default=d.stiffness_min, show_default=True,
                     help="Smallest stiffness, N/m."),
        click.option("--stiffness-max", type=float, default=d.stiffness_max, show_default=True,
                     help="Largest stiffness, N/m."),
        click.option("--n-stiffness", type=int, default=d.n_stiffness, show_default=True,
                     help="Number of stiffnesses."),
    ]
    for opt in reversed(opts):
        f = opt(f)
    return f


def _grid(kw: dict) -> Grid:
    names = ("alpha_min", "alpha_max", "n_alpha", "stiffness_min", "stiffness_max", "n_stiffness")
    return Grid(**{k: kw.pop(k) for k in names})


_INTERP_DEST = {"alpha_min": "learn_alpha_min", "alpha_max": "learn_alpha_max"}


def interpretation_options(f):
    """One option per open choice of the paper (defaults: :data:`slipadapt.interpretation.DEFAULT`)."""
    from enum import IntEnum

    from .interpretation import DEFAULT, INTERPRETATION_FIELDS

    d = DEFAULT.to_dict()
    opts = []
    for name in INTERPRETATION_FIELDS:
        value = getattr(DEFAULT, name)
        dest = _INTERP_DEST.get(name, name)
        flag = "--" + dest.replace("_", "-")
        if isinstance(value, IntEnum):
            choices = [m.name.lower() for m in type(value)]
            opts.append(click.option(flag, dest, type=click.Choice(choices), default=d[name], show_default=True,
                                     help=(type(value).__doc__ or "").strip().splitlines()[0]))
        else:
            opts.append(click.option(flag, dest, type=type(value), default=value, show_default=True,
                                     help={"stiffness_factor": "Factor on stiffness amounts (footnote 1).",
                                           "max_episodes": "Episodes in a lifetime (§2.1).",
                                           "alpha_min": "Smallest allowed attack angle, deg (§2.2).",
                                           "alpha_max": "Largest allowed attack angle, deg (§2.2)."}[name]))
    opts.append(click.option("--literal", is_flag=True,
                             help="Start from the straightforward reading instead of the calibrated default "
                                  "(options given explicitly still apply)."))
    for opt in reversed(opts):
        f = opt(f)
    return f


def _interpretation(kw: dict):
    from .interpretation import DEFAULT, INTERPRETATION_FIELDS, PAPER_LITERAL

    ctx = click.get_current_context()
    literal = kw.pop("literal")
    base = PAPER_LITERAL if literal else DEFAULT
    dest = {k: _INTERP_DEST.get(k, k) for k in INTERPRETATION_FIELDS}
    values = {k: kw.pop(dest[k]) for k in INTERPRETATION_FIELDS}
    given = {k: v for k, v in values.items()
             if ctx.get_parameter_source(dest[k]) is not click.core.ParameterSource.DEFAULT}
    return base.replace(**given)


def _rule(text):
    from .rules import RuleSet

    return None if text is None else RuleSet.parse(text)


rule_options = [
    click.option("--angle-rule", help='Angle rule set A1–A5, e.g. "Increase, Unfixed, Fixed, 0.67, 0.23".'),
    click.option("--stiffness-rule", help='Stiffness rule set S1–S5, e.g. "Increase, Fixed, Fixed, 0.89, 1.00".'),
]


def rules_options(f):
    for opt in reversed(rule_options):
        f = opt(f)
    return f


def study_options(f):
    """Grid, interpretation and model options together: what every learning result depends on."""
    return grid_options(interpretation_options(model_options(f)))


def _study(kw: dict):
    return _grid(kw), _interpretation(kw), _params(kw)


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


@cli.command()
@click.option("--alpha", type=float, required=True, help="Start attack angle α, degrees.")
@click.option("--stiffness", type=float, required=True, help="Start stiffness k, N/m.")
@rules_options
@interpretation_options
@model_options
@json_option
def lifetime(alpha, stiffness, angle_rule, stiffness_rule, as_json, **kw):
    """Run one lifetime of up to 100 episodes, learning between them (§2.2)."""
    from .lifetime import run_lifetime

    interp, params = _interpretation(kw), _params(kw)
    res = run_lifetime(alpha, stiffness, _rule(angle_rule), _rule(stiffness_rule), interp, params)
    lines = [f"lifetime from α = {res.alpha0:g}°, k = {res.stiffness0:g} N/m",
             f"  angle rule: {res.angle_rule or 'none (fixed α)'}",
             f"  stiffness rule: {res.stiffness_rule or 'none (fixed k)'}",
             f"  {'episode':>7} {'α (deg)':>10} {'k (N/m)':>11} {'D (m)':>10} {'ΔD (m)':>10}  stable"]
    for e in res.summary()["episode_log"]:
        delta = "—" if e["delta_distance"] is None else f"{e['delta_distance']:.4f}"
        lines.append(f"  {e['episode']:>7} {e['alpha_deg']:>10.4f} {e['stiffness']:>11.1f} "
                     f"{e['distance']:>10.4f} {delta:>10}  {'yes' if e['stable'] else 'no'}")
    lines.append(f"outcome: {res.end.label} after {res.episodes} episodes — {res.end.message}")
    _emit(as_json, res.summary(), "\n".join(lines))


@cli.command()
@rules_options
@study_options
@click.option("--out", type=click.Path(file_okay=False, path_type=Path),
              help="Directory for the map of successful starts (PNG).")
@json_option
def success(angle_rule, stiffness_rule, out, as_json, **kw):
    """Success rate of one rule set, or one angle/stiffness pair, over the grid (§2.2)."""
    from .success import success_map

    grid, interp, params = _study(kw)
    t0 = time.perf_counter()
    smap = success_map(_rule(angle_rule), _rule(stiffness_rule), grid, interp, params)
    seconds = time.perf_counter() - t0
    if out is not None:
        from .baseline import baseline_map
        from .figures import plot_learning_map, save_figure

        save_figure(plot_learning_map(smap, baseline_map(grid, params).distance), out / "success_map.png")
    names = " + ".join(f"[{r}]" for r in (smap.angle_rule, smap.stiffness_rule) if r)
    _emit(as_json, dict(smap.summary(), seconds=seconds),
          f"{names}: {smap.successes} of {smap.grid.size} starts succeed = {smap.success_rate:.2f}% "
          f"({smap.summary()['unsuitable']} unsuitable, {smap.summary()['exhausted']} exhausted) in {seconds:.2f} s")


def _sweep_figures(result, out: Path) -> None:
    from . import paper
    from .baseline import baseline_map
    from .figures import plot_learning_map, plot_rule_sweep, save_figure

    base = baseline_map(result.grid, result.params)
    published = paper.TABLE1 if result.parameter == "angle" else paper.TABLE2
    fig = "fig4" if result.parameter == "angle" else "fig6"
    save_figure(plot_rule_sweep(result, base.success_rate, paper_top=[r for r, _ in published]),
                out / f"{fig}a_{result.parameter}_sweep.png")
    save_figure(plot_learning_map(result.success_map(int(result.ranking()[0])), base.distance),
                out / f"{fig}b_{result.parameter}_map.png")


@cli.command()
@click.argument("parameter", type=click.Choice(["angle", "stiffness"]))
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), required=True,
              help="Result directory (resumed if it holds an unfinished sweep with the same settings).")
@study_options
@json_option
def sweep(parameter, out, as_json, **kw):
    """All 800 rule sets of PARAMETER over the grid (§3.2–3.3, Figs. 4 and 6)."""
    from .baseline import baseline_map
    from .sweep import run_sweep

    grid, interp, params = _study(kw)
    result = run_sweep(parameter, out, interp, params, grid, progress=True)
    _sweep_figures(result, out)
    summary = result.summary(baseline_map(grid, params).success_rate)
    lines = [f"{parameter} sweep: {len(result.rules)} rule sets × {grid.size} starts in {result.seconds:.1f} s "
             f"(this run); {summary['beat_baseline']} of {len(result.rules)} beat the baseline "
             f"{summary['baseline_rate']:.2f}%", "top rule sets:"]
    lines += [f"  {n + 1:>2}. {t['rule']:<38} {t['success_rate']:6.2f}%" for n, t in enumerate(summary["top"][:5])]
    lines.append(f"wrote {out}")
    _emit(as_json, summary, "\n".join(lines))


@cli.command()
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), required=True,
              help="Result directory; the two sweeps go to OUT/sweep-angle and OUT/sweep-stiffness.")
@study_options
@json_option
def combine(out, as_json, **kw):
    """Best angle + best stiffness rule set (Fig. 7) and the 25 top-5 combinations (Table 3)."""
    from .baseline import baseline_map
    from .figures import plot_combination, save_figure
    from .reproduce import combine_from_sweeps
    from .study import COMBINE_DIR, SWEEP_DIRS
    from .sweep import run_sweep

    grid, interp, params = _study(kw)
    sweeps = {p: run_sweep(p, out / d, interp, params, grid, progress=True) for p, d in SWEEP_DIRS.items()}
    result = combine_from_sweeps(out / COMBINE_DIR, sweeps["angle"], sweeps["stiffness"], interp, params, grid)
    base = baseline_map(grid, params)
    for source in ("ours", "paper"):
        save_figure(plot_combination(result, result.best_pair(source), base.distance),
                    out / COMBINE_DIR / f"fig7_{source}.png")
    summary = result.summary()
    lines = []
    for source, title in (("paper", "the paper's top-5 lists"), ("ours", "our top-5 lists")):
        lines.append(f"Table 3 from {title} (best 5 of 25):")
        lines += [f"  angle #{c['angle_rank']} + stiffness #{c['stiffness_rank']}: {c['success_rate']:6.2f}%"
                  for c in summary["table3"][source][:5]]
    f7 = summary["fig7"]["paper"]
    lines.append(f"Fig. 7 pair [{f7['angle_rule']}] + [{f7['stiffness_rule']}]: {f7['success_rate']:.2f}% "
                 "(paper: 75.56%)")
    _emit(as_json, summary, "\n".join(lines))


@cli.command()
@click.option("--full", type=click.IntRange(min=0), default=0, show_default=True,
              help="Also run both 800-rule sweeps for the best N readings and check the paper's claims.")
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), help="Write calibrate.json here.")
@model_options
@json_option
def calibrate(full, out, as_json, **kw):
    """Score candidate readings of the paper's open choices against its published numbers."""
    from .calibrate import calibrate as run
    from .calibrate import candidates
    from .grid import Grid
    from .store import write_json

    params = _params(kw)
    scores = run(candidates(), params, Grid(), progress=True, full=full)
    payload = {"scores": [s.summary() for s in scores]}
    if out is not None:
        write_json(out / "calibrate.json", payload)
    lines = ["mean |gap| (points) over Tables 1–3 and Fig. 7, best first:"]
    lines += [f"  {s.errors()['all']:6.2f}  T1 {s.errors()['table1']:5.2f}  T2 {s.errors()['table2']:5.2f}  "
              f"T3 {s.errors()['table3']:5.2f}  {s.interpretation.label()}" for s in scores]
    _emit(as_json, payload, "\n".join(lines))


@cli.command()
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), required=True,
              help="Directory for every result, the figures and report.md / report.html.")
@click.option("--skip-calibrate", is_flag=True, help="Do not score the candidate readings (saves ~2 minutes).")
@click.option("--search", "with_search", is_flag=True,
              help="Also run (or resume) the combined search over all 640,000 pairs (hours; see docs/benchmarks.md).")
@study_options
@json_option
def reproduce(out, skip_calibrate, with_search, as_json, **kw):
    """Reproduce the whole paper and write a report comparing every number (the main job)."""
    from .reproduce import reproduce as run

    grid, interp, params = _study(kw)
    timings = run(out, interp, params, grid, calibrate=not skip_calibrate, search=with_search, progress=True)
    _emit(as_json, {"out": str(out), "seconds": timings, "report": str(out / "report.md")},
          "\n".join([f"  {k:<16} {v:8.1f} s" for k, v in timings.items()]
                    + [f"report: {out / 'report.md'} and {out / 'report.html'}"]))


@cli.command()
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), required=True,
              help="A directory written by `slipadapt reproduce`.")
@json_option
def report(out, as_json):
    """Rewrite report.md / report.html from the results stored in a reproduce directory (no simulation)."""
    from .report import write_report
    from .study import BASELINE_DIR, COMBINE_DIR, FIG5_DIR, SWEEP_DIRS

    missing = [d for d in (BASELINE_DIR, *SWEEP_DIRS.values(), COMBINE_DIR, FIG5_DIR) if not (out / d).is_dir()]
    if missing:
        raise InputError(f"{out} is not a finished `slipadapt reproduce` directory (missing: {', '.join(missing)})")
    md, page = write_report(out)
    _emit(as_json, {"report": str(md), "html": str(page)}, f"report: {md} and {page}")


@cli.group()
def search() -> None:
    """Searches beyond the paper."""


@search.command()
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), required=True,
              help="Result directory (resumed if it holds an unfinished search with the same settings).")
@click.option("--sample", type=int, default=None,
              help="Search a uniform random sample of N pairs instead of all 640,000.")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the sample.")
@click.option("--chunk-pairs", type=click.IntRange(min=1), default=200, show_default=True,
              help="Pairs per chunk (the unit of resuming and of a Dask task).")
@click.option("--workers", type=click.IntRange(min=1), default=None,
              help="Run the chunks on a local Dask cluster of N worker processes.")
@click.option("--scheduler", default=None, help="Run the chunks on an existing Dask cluster at tcp://HOST:PORT.")
@study_options
@json_option
def combined(out, sample, seed, chunk_pairs, workers, scheduler, as_json, **kw):
    """Every angle rule set × every stiffness rule set (640,000 pairs, §3.4) over the grid."""
    from .search import run_search

    if workers is not None and scheduler is not None:
        raise InputError("give --workers or --scheduler, not both")
    grid, interp, params = _study(kw)
    if workers is None and scheduler is None:
        result = run_search(out, interp, params, grid, sample, seed, chunk_pairs, progress=True)
    else:
        from .distributed import DaskExecutor

        with DaskExecutor(scheduler=scheduler, workers=workers) as executor:
            result = run_search(out, interp, params, grid, sample, seed, chunk_pairs, executor=executor,
                                progress=True)
    summary = result.summary(None if sample is not None else 100)
    lines = [f"combined search: {summary['completed']} of {summary['pairs']} pairs × {grid.size} starts; "
             f"{result.seconds:.1f} s in this run", "best pairs:"]
    lines += [f"  {n + 1:>2}. [{r['angle_rule']}] + [{r['stiffness_rule']}]  {r['success_rate']:6.2f}%"
              for n, r in enumerate(summary["results"][:10])]
    lines.append(f"wrote {out}")
    _emit(as_json, summary, "\n".join(lines))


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
