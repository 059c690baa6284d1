"""The ``slipadapt`` commands. Each parses its options, calls one library function and prints.

The functions they call are in :mod:`slipadapt.study.jobs` (and
:func:`slipadapt.study.reproduce.reproduce`); output is human-readable by
default and JSON with sorted keys with ``--json``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import click

from .._version import __version__
from ..errors import InputError, SlipadaptError, quote
from ..experiments.distributed import check_scheduler_address
from ..model import limits, presets
from ..model.conditions import CONDITIONS, DEFAULT_READINGS
from ..model.families import FAMILIES
from ..model.interpretation import DEFAULT
from ..model.rules import all_rule_sets
from ..model.startset import StartSet
from .options import (
    Choice,
    Location,
    Number,
    constant_options,
    constants_from,
    emit,
    grid_from,
    grid_options,
    integrator_option,
    interpretation_from,
    interpretation_options,
    json_option,
    learner_from,
    model_options,
    params_from,
    rules_options,
    study_from,
    study_options,
)

N_RULE_SETS = len(all_rule_sets())
"""Rule sets of one parameter (§2.2: 800)."""
SWEEP_CHUNK = 100
ALL_CONDITIONS = tuple(CONDITIONS)
"""Rule sets per kernel call of a sweep (:func:`~slipadapt.experiments.sweep.run_sweep`'s ``chunk_rules``)."""
OPTIMIZERS = ("random", "ga", "cmaes", "tpe")
"""The methods of ``optimize`` and ``learners`` (:data:`slipadapt.experiments.optimize.METHODS`, named here so
that the command line starts without the compiled engines)."""
SEARCH_ROW = 800
"""Most pairs of one search job made of several chunks (one angle rule's row, :mod:`slipadapt.experiments.search`)."""


def one_line(message: str, argv) -> str:
    """``message`` as one printable line, each long argument in it quoted to about 80 characters."""
    for arg in sorted({a for a in argv or () if isinstance(a, str) and len(a) > 80}, key=len, reverse=True):
        message = message.replace(repr(arg), quote(repr(arg))).replace(arg, quote(arg))
    return "".join(c if c.isprintable() else c.encode("unicode_escape", "backslashreplace").decode("ascii")
                   for c in message)


class Commands(click.Group):
    """The ``slipadapt`` group: every error line it lets out is one line quoting little of the input."""

    def main(self, args=None, prog_name=None, standalone_mode=True, **extra):
        if standalone_mode:
            return super().main(args, prog_name, standalone_mode, **extra)
        # Not click's own main: on Ctrl-C it prints an empty line before the caller's one-line message.
        args = sys.argv[1:] if args is None else list(args)
        try:
            with self.make_context(prog_name or "slipadapt", args, **extra) as ctx:
                return self.invoke(ctx)
        except click.ClickException as e:
            e.message = one_line(e.message, args)
            if isinstance(e, click.BadParameter) and e.param_hint is not None:
                e.param_hint = one_line(str(e.param_hint), args)
            raise
        except SlipadaptError as e:
            e.args = (one_line(str(e), args),)
            raise


@click.group(cls=Commands, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(version=__version__, prog_name="slipadapt")
def cli() -> None:
    """slipadapt: a SLIP model that adapts attack angle and stiffness by trial and error."""


ALPHA = Number(limits.ALPHA)
STIFFNESS = Number(limits.STIFFNESS)


def _plan_first(n_starts: int, params) -> None:
    limits.check_first_episodes(n_starts, params.n_steps)


def _plan_lifetimes(grid, params, interp, pairs: int, in_flight: int, kept: int, extra_bytes: float = 0.0) -> None:
    """Refuse lifetimes of ``pairs`` rule pairs from every start of ``grid`` that are too big or start outside
    the learning range (after the grid's first episodes)."""
    limits.check_starts_in_learning_range((grid.alpha_min, grid.alpha_max), (interp.alpha_min, interp.alpha_max))
    _plan_first(grid.size, params)
    limits.check_lifetimes(pairs * grid.size, interp.max_episodes, params.n_steps, in_flight * grid.size,
                           kept * grid.size, extra_bytes)


@cli.command()
@click.option("--alpha", type=ALPHA, required=True, help=f"Attack angle α, degrees from the ground, {limits.ALPHA}.")
@click.option("--stiffness", type=STIFFNESS, required=True, help=f"Leg stiffness k, N/m, {limits.STIFFNESS}.")
@integrator_option
@click.option("--trajectory", type=Location(dir_okay=False, path_type=Path),
              help="Write the time series (t, x, y, vx, vy, phase) to this .csv or .parquet file.")
@model_options
@json_option
def episode(alpha, stiffness, integrator, trajectory, as_json, **kw):
    """Run one episode (§2.1) and report how far and how long it went."""
    from ..study import jobs

    params = params_from(kw)
    if trajectory is not None:
        limits.check_trajectory(params.n_steps)
    res = jobs.episode(alpha, stiffness, params, integrator, trajectory)
    text = (f"episode α = {res.alpha_deg:g}°, k = {res.stiffness:g} N/m ({res.integrator}): "
            f"{'stable' if res.stable else 'fell'} after {res.duration:.3f} s, "
            f"distance D = {res.distance:.4f} m, {res.stance_phases} stance phases, "
            f"relative energy change {res.energy_change:.3e}")
    emit(as_json, res.summary(), text)


@cli.command()
@integrator_option
@grid_options
@model_options
@click.option("--out", type=Location(file_okay=False, path_type=Path),
              help="Directory for baseline.parquet and baseline.png (Fig. 3).")
@json_option
def baseline(integrator, out, as_json, **kw):
    """Map the non-learning SLIP over the grid of starts (§3.1, Fig. 3)."""
    from ..study import jobs

    grid, params = grid_from(kw), params_from(kw)
    _plan_first(grid.size, params)
    bmap, seconds = jobs.baseline(grid, params, integrator, out)
    text = (f"baseline ({bmap.integrator}): {bmap.stable_count} of {bmap.grid.size} starts stable "
            f"= {bmap.success_rate:.2f}% (paper §3.1: 60 of 1600 = 3.75%) in {seconds:.3f} s"
            + (f"\nwrote {out / 'baseline.parquet'} and {out / 'baseline.png'}" if out else ""))
    emit(as_json, dict(bmap.summary(), seconds=seconds), text)


@cli.command()
@click.option("--alpha", type=ALPHA, required=True, help=f"Start attack angle α, degrees, {limits.ALPHA}.")
@click.option("--stiffness", type=STIFFNESS, required=True, help=f"Start stiffness k, N/m, {limits.STIFFNESS}.")
@rules_options
@click.option("--preset", default=None, callback=lambda c, p, v: _preset(c, p, v),
              help="A learner shipped with the package (docs/learners.md); see `slipadapt success --help`.")
@integrator_option
@interpretation_options
@model_options
@json_option
def lifetime(alpha, stiffness, integrator, as_json, preset, **kw):
    """Run one lifetime of up to 100 episodes, learning between them (§2.2)."""
    from ..simulation.lifetime import run_lifetime

    angle_rule, stiffness_rule, rule, interp = _learner_options(preset, kw)
    params = params_from(kw)
    params.environment.check_episodes(interp.max_episodes)
    limits.check_lifetimes(1, interp.max_episodes, params.n_steps, 1)
    res = run_lifetime(alpha, stiffness, angle_rule, stiffness_rule, interp, params, integrator, rule,
                       family=_preset_family(preset, interp))
    lines = [f"lifetime from α = {res.alpha0:g}°, k = {res.stiffness0:g} N/m ({res.integrator})"]
    if preset is not None:
        lines.append(f"  preset: {preset} ({presets.PRESETS[preset]['source']})")
    elif rule is not None:
        lines.append(f"  rule: {rule.name}")
    else:
        lines += [f"  angle rule: {res.angle_rule or 'none (fixed α)'}",
                  f"  stiffness rule: {res.stiffness_rule or 'none (fixed k)'}"]
    lines.append(f"  {'episode':>7} {'α (deg)':>10} {'k (N/m)':>11} {'D (m)':>10} {'ΔD (m)':>10}  stable")
    summary = res.summary()
    for e in summary["episode_log"]:
        delta = "—" if e["delta_distance"] is None else f"{e['delta_distance']:.4f}"
        lines.append(f"  {e['episode']:>7} {e['alpha_deg']:>10.4f} {e['stiffness']:>11.1f} "
                     f"{e['distance']:>10.4f} {delta:>10}  {'yes' if e['stable'] else 'no'}")
    lines.append(f"outcome: {res.end.label} after {res.episodes} episodes — {res.end.message}")
    if preset is not None:
        summary["preset"] = preset
    emit(as_json, summary, "\n".join(lines))


def _learner_options(preset, kw: dict):
    """(angle rule set, stiffness rule set, user rule, interpretation) of the options (removed from ``kw``),
    refusing a preset given with rule sets or a rule file, and ``--joint-update`` with a preset that sets
    its own."""
    if preset is not None and any(kw.get(k) is not None for k in ("angle_rule", "stiffness_rule", "rule_file")):
        raise InputError("give --preset, --angle-rule/--stiffness-rule or --rule-file, not two of them")
    angle_rule, stiffness_rule, rule = learner_from(kw)
    interp = interpretation_from(kw)
    if preset is not None:
        _own_joint_update(presets.PRESETS[preset]["family"], interp)
    return angle_rule, stiffness_rule, rule, interp


def _preset_family(preset, interp):
    """The preset's learner for the engines (:func:`~slipadapt.simulation.families.learner_for`), or None."""
    if preset is None:
        return None
    from ..simulation.families import learner_for

    name, values = presets.preset(preset)
    return learner_for(name, [values], interp)


def _own_joint_update(family_name: str | None, interp) -> None:
    """Refuse ``--joint-update`` where the learner sets its own: a ``paper``-family candidate (a preset or an
    optimised one) carries its joint update, so the option would be recorded and not used."""
    if family_name == "paper" and interp.joint_update != DEFAULT.joint_update:
        raise InputError("a paper-family learner sets its own joint update (the parameter joint_update); "
                         "leave out --joint-update")


def _preset(ctx, param, value):
    if value is None:
        return None
    try:
        presets.preset(value)
    except InputError as e:
        raise click.BadParameter(str(e), ctx, param) from None
    return value


def _starts(ctx, param, value):
    try:
        return StartSet.parse(value)
    except InputError as e:
        raise click.BadParameter(str(e), ctx, param) from None


@cli.command()
@rules_options
@click.option("--preset", default=None, callback=_preset,
              help=f"A learner shipped with the package: {', '.join(presets.PRESETS)} (docs/learners.md).")
@click.option("--starts", default="grid", show_default=True, callback=_starts,
              help="The starts: grid (the paper's 40 × 40), midpoints (the 39 × 39 midpoints of its cells) or "
                   "random:N:SEED (N uniform starts over the grid's rectangle).")
@integrator_option
@study_options
@click.option("--out", type=Location(file_okay=False, path_type=Path),
              help="Directory for the map of successful starts (PNG; grid starts only).")
@json_option
def success(integrator, out, as_json, preset, starts, **kw):
    """Success rate of one rule set, an angle/stiffness pair, a rule file or a preset over a set of starts (§2.2)."""
    from ..study import jobs

    grid, interp, params = study_from(kw)
    starts = StartSet(starts.kind, starts.n, starts.seed, grid)
    _plan_lifetimes(grid, params, interp, pairs=1, in_flight=1, kept=1)
    if preset is not None and any(kw.get(k) is not None for k in ("angle_rule", "stiffness_rule", "rule_file")):
        raise InputError("give --preset, --angle-rule/--stiffness-rule or --rule-file, not two of them")
    if preset is not None:
        _own_joint_update(presets.PRESETS[preset]["family"], interp)
    if starts.kind != "grid":
        if out is not None:
            raise InputError("--out draws the map of the grid's starts; use it with --starts grid")
        limits.check_first_episodes(starts.size, params.n_steps)
        limits.check_lifetimes(starts.size, interp.max_episodes, params.n_steps, starts.size, starts.size)
    angle_rule, stiffness_rule, rule = learner_from(kw)
    if preset is None and rule is None and angle_rule is None and stiffness_rule is None:
        raise InputError("give an angle rule set, a stiffness rule set, both, a rule file or --preset")
    if starts.kind != "grid":
        summary, seconds = jobs.success_on(angle_rule, stiffness_rule, starts, interp, params, integrator, rule,
                                           preset)
        names = (f"preset {preset}" if preset else rule.name if rule else
                 " + ".join(f"[{r}]" for r in (angle_rule, stiffness_rule) if r))
        emit(as_json, dict(summary, seconds=seconds, learner=names),
             f"{names} ({integrator}, {starts.label}): {summary['successes']} of {starts.size} starts succeed = "
             f"{summary['success_rate']:.2f}% ({summary['unsuitable']} unsuitable, {summary['exhausted']} "
             f"exhausted) in {seconds:.2f} s")
        return
    smap, seconds = jobs.success(angle_rule, stiffness_rule, grid, interp, params, integrator, rule, out, preset)
    summary = dict(smap.summary(), **starts.to_dict())
    names = smap.rule or " + ".join(f"[{r}]" for r in (smap.angle_rule, smap.stiffness_rule) if r)
    emit(as_json, dict(summary, seconds=seconds),
         f"{names} ({smap.integrator}): {smap.successes} of {smap.grid.size} starts succeed = "
         f"{smap.success_rate:.2f}% ({summary['unsuitable']} unsuitable, {summary['exhausted']} exhausted) "
         f"in {seconds:.2f} s")


@cli.command()
@click.argument("parameter", type=Choice(["angle", "stiffness"]))
@click.option("--out", type=Location(file_okay=False, path_type=Path), required=True,
              help="Result directory (resumed if it holds an unfinished sweep with the same settings).")
@integrator_option
@study_options
@json_option
def sweep(parameter, out, integrator, as_json, **kw):
    """All 800 rule sets of PARAMETER over the grid (§3.2–3.3, Figs. 4 and 6)."""
    from ..study import jobs

    grid, interp, params = study_from(kw)
    _plan_lifetimes(grid, params, interp, N_RULE_SETS, SWEEP_CHUNK, N_RULE_SETS)
    result, base = jobs.sweep(parameter, out, grid, interp, params, integrator, progress=True)
    summary = result.summary(base.success_rate)
    lines = [f"{parameter} sweep ({result.integrator}): {len(result.rules)} rule sets × {grid.size} starts in "
             f"{result.seconds:.1f} s (this run); {summary['beat_baseline']} of {len(result.rules)} beat the "
             f"baseline {summary['baseline_rate']:.2f}%", "top rule sets:"]
    lines += [f"  {n + 1:>2}. {t['rule']:<38} {t['success_rate']:6.2f}%" for n, t in enumerate(summary["top"][:5])]
    lines.append(f"wrote {out}")
    emit(as_json, summary, "\n".join(lines))


@cli.command()
@click.option("--out", type=Location(file_okay=False, path_type=Path), required=True,
              help="Result directory; the two sweeps go to OUT/sweep-angle and OUT/sweep-stiffness.")
@integrator_option
@study_options
@json_option
def combine(out, integrator, as_json, **kw):
    """Best angle + best stiffness rule set (Fig. 7) and the 25 top-5 combinations (Table 3)."""
    from ..study import jobs

    grid, interp, params = study_from(kw)
    _plan_lifetimes(grid, params, interp, 2 * N_RULE_SETS + 50, SWEEP_CHUNK, 2 * N_RULE_SETS)
    summary = jobs.combine(out, grid, interp, params, integrator, progress=True).summary()
    lines = []
    for source, title in (("paper", "the paper's top-5 lists"), ("ours", "our top-5 lists")):
        lines.append(f"Table 3 from {title} (best 5 of 25):")
        lines += [f"  angle #{c['angle_rank']} + stiffness #{c['stiffness_rank']}: {c['success_rate']:6.2f}%"
                  for c in summary["table3"][source][:5]]
    f7 = summary["fig7"]["paper"]
    lines.append(f"Fig. 7 pair [{f7['angle_rule']}] + [{f7['stiffness_rule']}]: {f7['success_rate']:.2f}% "
                 "(paper: 75.56%)")
    emit(as_json, summary, "\n".join(lines))


def _conditions(ctx, param, value):
    from ..model.conditions import parse_conditions

    try:
        return parse_conditions(value)
    except InputError as e:
        raise click.BadParameter(str(e)) from None


def _readings(ctx, param, value):
    from ..model.conditions import parse_readings

    try:
        return parse_readings(value)
    except InputError as e:
        raise click.BadParameter(str(e)) from None


def _example_rule() -> Path | None:
    """``examples/direction_rule.py`` of a source checkout, or of the working directory (None if neither)."""
    for root in (Path(__file__).resolve().parents[3], Path.cwd()):
        path = root / "examples" / "direction_rule.py"
        if path.is_file():
            return path
    return None


@cli.command()
@click.option("--out", type=Location(file_okay=False, path_type=Path), required=True,
              help="Result directory (runs/ per condition and seed; resumed if it holds an unfinished study).")
@click.option("--seeds", type=Number(limits.SEEDS), default=10, show_default=True,
              help=f"Ground seeds of each rough condition (0 … N−1), {limits.SEEDS}.")
@click.option("--rule-file", metavar="FILE.py[:FUNCTION]",
              help="The rule users write that the study runs beside the paper's (default: "
                   "examples/direction_rule.py, issue 5's direction-memory rule, where it is found).")
@study_options
@json_option
def environment(out, seeds, rule_file, as_json, **kw):
    """Run the learners on rough ground, steps, ageing legs and mid-life changes (§4; docs/environment.md)."""
    from ..simulation.userrule import load_rule_file
    from ..study import jobs

    grid, interp, params = study_from(kw)
    _plan_lifetimes(grid, params, interp, 12, 1, 12)
    if rule_file is None:
        example = _example_rule()
        rule_file = None if example is None else f"{example}:update"
    rule = None if rule_file is None else load_rule_file(rule_file)
    result = jobs.environment(out, grid, interp, params, seeds=seeds, rule=rule, progress=True)
    payload = {"conditions": result["conditions"], "recovery": result["recovery"]}
    names = [r["learner"] for r in result["conditions"][0]["results"]]
    lines = [f"{'condition':<22} {'seeds':>5} " + " ".join(f"{n[:14]:>14}" for n in names)]
    for c in result["conditions"]:
        lines.append(f"{c['name']:<22} {c['seeds']:>5} "
                     + " ".join(f"{r['success_rate']:>13.2f}%" for r in c["results"]))
    for r in result["recovery"]:
        share = "—" if r["recovered_share"] is None else f"{100 * r['recovered_share']:.1f}%"
        lines.append(f"recovery {r['change']}: {r['learner']}: {share} of {r['stable_before']} stable before, "
                     f"median {r['median_episodes']} episodes")
    lines.append(f"wrote {out / 'environment.json'}, {out / 'environment.md'} and its figures")
    emit(as_json, payload, "\n".join(lines))


@cli.command()
@click.option("--out", type=Location(file_okay=False, path_type=Path), required=True,
              help="Result directory (READING/CONDITION/ per run; resumed if it holds an unfinished study).")
@click.option("--conditions", default=",".join(ALL_CONDITIONS), show_default=True,
              callback=_conditions, help="Comma-separated conditions; other numbers in the same form too "
                                         "(euler-0.2ms, height-2cm, speed-0.25, sense-0.5m; docs/robustness.md).")
@click.option("--readings", default=DEFAULT_READINGS, show_default=True, callback=_readings,
              help="Comma-separated readings of the open choices: default, literal.")
@click.option("--seeds", type=Number(limits.SEEDS), default=10, show_default=True,
              help=f"Seeds of each noisy condition (0 … N−1), {limits.SEEDS}.")
@click.option("--workers", type=Number(limits.WORKERS), default=None,
              help=f"Run the conditions and seeds on a local Dask cluster of N worker processes, {limits.WORKERS}.")
@grid_options
@json_option
def robustness(out, conditions, readings, seeds, workers, as_json, **kw):
    """Rerun the core of the study under other integrators, noise and readings; check the paper's claims."""
    from ..model.conditions import READINGS
    from ..study import jobs

    grid = grid_from(kw)
    for reading in readings:
        for cond in conditions:
            _plan_lifetimes(grid, cond.params(), READINGS[reading], 2 * N_RULE_SETS + 50, SWEEP_CHUNK,
                            2 * N_RULE_SETS)
    if workers is not None:
        limits.check_workers(workers, SWEEP_CHUNK * grid.size)
    result = jobs.robustness(out, conditions, readings, grid, progress=True, seeds=seeds, workers=workers)
    payload = {"conditions": result["conditions"], "verdict": result["verdict"]["text"],
               "convergence": result["convergence"]}
    lines = [f"{'reading/condition':<24} {'baseline':>9} {'best angle':>11} {'best stiffness':>15} "
             f"{'Fig. 7':>7} {'ρ angle':>8} {'ρ stiff.':>8}"]
    for c in result["conditions"]:
        rho = [("—" if c[k] is None else f"{c[k]:.3f}") for k in ("spearman_angle", "spearman_stiffness")]
        lines.append(f"{c['reading'] + '/' + c['name']:<24} {c['baseline_stable']:>9g} "
                     f"{c['top_angle'][0]['success_rate']:>10.2f}% {c['top_stiffness'][0]['success_rate']:>14.2f}% "
                     f"{c['fig7_success_rate']:>6.2f}% {rho[0]:>8} {rho[1]:>8}")
    lines += ["", result["verdict"]["text"], f"wrote {out}"]
    emit(as_json, payload, "\n".join(lines))


@cli.command()
@click.option("--full", type=Number(limits.CALIBRATE_FULL), default=None,
              help="Also run both 800-rule sweeps for the best N readings and check the paper's claims "
                   f"(default 0, or 10 with --factorial), {limits.CALIBRATE_FULL}.")
@click.option("--factorial", is_flag=True,
              help="Score every reading of the open choices (1,920), on their numbers and the text's claims, "
                   "instead of the 32 candidates (docs/interpretation.md).")
@click.option("--out", type=Location(file_okay=False, path_type=Path),
              help="Write calibrate.json (factorial.json with --factorial) here.")
@integrator_option
@model_options
@json_option
def calibrate(full, factorial, out, integrator, as_json, **kw):
    """Score readings of the paper's open choices against its published numbers."""
    from ..model.grid import Grid
    from ..study import jobs

    params = params_from(kw)
    if factorial:
        _factorial(out, params, integrator, 10 if full is None else full, as_json)
        return
    full = 0 if full is None else full
    _plan_calibrate(Grid(), params, integrator, full)
    scores = jobs.calibrate_readings(out, params, Grid(), integrator, full=full, progress=True)
    lines = ["mean |gap| (points) over Tables 1–3 and Fig. 7, best first:"]
    lines += [f"  {s.errors()['all']:6.2f}  T1 {s.errors()['table1']:5.2f}  T2 {s.errors()['table2']:5.2f}  "
              f"T3 {s.errors()['table3']:5.2f}  {s.interpretation.label()}" for s in scores]
    emit(as_json, {"scores": [s.summary() for s in scores]}, "\n".join(lines))


def _factorial(out, params, integrator: str, full: int, as_json: bool) -> None:
    """``calibrate --factorial``: every reading scored, the best ``full`` swept; a table of the best."""
    from ..experiments.factorial import BATCH_READINGS, SMALL_CLAIMS, SWEEP_CLAIMS, all_readings
    from ..model.grid import Grid
    from ..study import jobs

    n = len(all_readings())
    # 15 rule sets and pairs per reading; the best readings' sweeps hold 800 rule sets per call
    _plan_lifetimes(Grid(), params, DEFAULT, n * 15 + full * (2 * N_RULE_SETS + 25),
                    max(BATCH_READINGS * 5, N_RULE_SETS), kept=0)
    result = jobs.factorial_readings(out, params, Grid(), integrator, full=full, progress=True)
    lines = [f"{result['n_readings']} readings; claims held (of {len(SMALL_CLAIMS)}) and mean |gap| (points) "
             "over Tables 1–3, best first:"]
    for row in result["readings"][:15]:
        mark = " (default)" if row["is_default"] else " (literal)" if row["is_literal"] else ""
        lines.append(f"  {row['rank']:>4}. {row['claims_held']}  {row['errors']['all']:6.2f}  {row['label']}{mark}")
    if result["default"] is not None:
        d = result["default"]
        lines.append(f"the default reading: rank {d['rank']}, {d['claims_held']} claims, {d['errors']['all']:.2f}")
    if result["full"]:
        texts = SMALL_CLAIMS | SWEEP_CLAIMS
        lines.append(f"under all {len(result['full'])} best readings (both sweeps):")
        lines += [f"  {'held  ' if ok else 'failed'} {texts[k]}" for k, ok in result["held_under_all_full"].items()]
    emit(as_json, {k: result[k] for k in ("best", "default", "full", "held_under_all_full", "n_readings")}
         | {"readings": result["readings"][:50]}, "\n".join(lines))


def _calibrate_pairs(integrator: str, full: int = 0) -> tuple[int, int]:
    """(rule pairs, most pairs of one kernel call) of ``slipadapt calibrate``: 15 + Fig. 5B's per reading."""
    from ..experiments.calibrate import candidates

    n = len(candidates(integrator=integrator))
    full = min(full, n)
    return n * 16 + full * 2 * N_RULE_SETS, (N_RULE_SETS if full else 5)


def _plan_calibrate(grid, params, integrator: str, full: int) -> None:
    pairs, in_flight = _calibrate_pairs(integrator, full)
    _plan_lifetimes(grid, params, DEFAULT, pairs, in_flight, kept=0)


@cli.command()
@click.option("--out", type=Location(file_okay=False, path_type=Path), required=True,
              help="Directory for every result, the figures and report.md / report.html.")
@click.option("--skip-calibrate", is_flag=True, help="Do not score the candidate readings (saves ~1 minute).")
@click.option("--search", "with_search", is_flag=True,
              help="Also run (or resume) the combined search over all 640,000 pairs (about an hour; "
                   "see docs/benchmarks.md).")
@click.option("--robustness", "with_robustness", is_flag=True,
              help="Also run (or resume) the default robustness study: other integrators, start-state and "
                   "sensing noise over 10 seeds, the default reading (docs/robustness.md).")
@click.option("--optimize", "with_optimize", is_flag=True,
              help="Also run (or resume) a short learner campaign: every family × every method, one seed of "
                   "60 candidates, judged on held-out starts (a few minutes; docs/learners.md).")
@click.option("--dynamics", "with_dynamics", is_flag=True,
              help="Also compute the apex return map's periodic gaits over (α, k), their overlay on Fig. 3 and "
                   "viability kernels (about a minute; docs/dynamics.md).")
@integrator_option
@study_options
@json_option
def reproduce(out, skip_calibrate, with_search, with_robustness, with_optimize, with_dynamics, integrator, as_json,
              **kw):
    """Reproduce the whole paper and write a report comparing every number (the main job)."""
    from ..model.conditions import READINGS, parse_readings
    from ..model.grid import Grid
    from ..model.params import SLIPParams
    from ..study.reproduce import reproduce as run

    grid, interp, params = study_from(kw)
    _plan_reproduce(grid, interp, params, integrator, not skip_calibrate, with_search)
    if with_robustness:
        if params != SLIPParams():
            raise InputError("--robustness runs the paper's model constants under each condition; "
                             "leave out --mass, --rest-length, --gravity, --dt, --duration, --speed and --height")
        for cond in CONDITIONS.values():
            for reading in parse_readings(DEFAULT_READINGS):
                _plan_lifetimes(grid, cond.params(), READINGS[reading], 2 * N_RULE_SETS + 50, SWEEP_CHUNK,
                                2 * N_RULE_SETS)
    if with_optimize and (params != SLIPParams() or interp != DEFAULT or grid != Grid()):
        raise InputError("--optimize trains on the paper's grid under the default reading and constants; "
                         "run `slipadapt learners` for others")
    if with_dynamics and not params.environment.is_default:
        raise InputError("--dynamics maps the return map on flat ground without wear or load; leave out --ground, "
                         "--wear and --load-after")
    timings = run(out, interp, params, grid, calibrate=not skip_calibrate, search=with_search, progress=True,
                  integrator=integrator, robustness=with_robustness, optimize=with_optimize, dynamics=with_dynamics)
    emit(as_json, {"out": str(out), "seconds": timings, "report": str(out / "report.md")},
         "\n".join([f"  {k:<16} {v:8.1f} s" for k, v in timings.items()]
                   + [f"report: {out / 'report.md'} and {out / 'report.html'}"]))


def _plan_reproduce(grid, interp, params, integrator: str, calibrate: bool, search: bool) -> None:
    """Refuse a ``reproduce`` run too big: both sweeps, Table 3, Fig. 5, calibration, the search if asked."""
    from ..experiments.landscape import LANDSCAPE_ANGLES

    _plan_first(grid.size + LANDSCAPE_ANGLES, params)
    pairs, in_flight = 2 * N_RULE_SETS + 50, SWEEP_CHUNK
    if calibrate:
        pairs += _calibrate_pairs(integrator)[0]
    if search:
        pairs, in_flight = pairs + limits.N_PAIRS, SEARCH_ROW
    _plan_lifetimes(grid, params, interp, pairs, in_flight, kept=2 * N_RULE_SETS,
                    extra_bytes=limits.N_PAIRS * 64 if search else 0.0)


@cli.command()
@click.option("--out", type=Location(file_okay=False, path_type=Path), required=True,
              help="A directory written by `slipadapt reproduce`.")
@json_option
def report(out, as_json):
    """Rewrite report.md / report.html from the results stored in a reproduce directory (no simulation)."""
    from ..study import jobs

    md, page = jobs.report(out)
    emit(as_json, {"report": str(md), "html": str(page)}, f"report: {md} and {page}")


@cli.command()
@click.option("--out", type=Location(file_okay=False, path_type=Path), required=True,
              help="A directory written by `slipadapt reproduce`; explorer.html is written into it.")
@click.option("--lifetimes", type=Number(limits.EXPLORER_LIFETIMES), default=10, show_default=True,
              help=f"The best rule sets of each sweep whose lifetimes the page holds episode by episode "
                   f"(with the paper's Tables 1-2, Table 3's pairs and the search's 10 best), "
                   f"{limits.EXPLORER_LIFETIMES}; each adds up to about 0.3 MB.")
@click.option("--search-maps", type=Number(limits.EXPLORER_SEARCH_MAPS), default=100, show_default=True,
              help=f"The search's best pairs whose maps the page holds, where the search ran, "
                   f"{limits.EXPLORER_SEARCH_MAPS}.")
@json_option
def explore(out, lifetimes, search_maps, as_json):
    """Write explorer.html, an interactive page of every stored result, into a reproduce directory (issue 16)."""
    from ..study.explore import explore as run

    page = run(out, lifetimes, search_maps)
    size = page.stat().st_size
    emit(as_json, {"explorer": str(page), "bytes": size}, f"wrote {page} ({size / 1e6:.1f} MB); open it in a browser")


@cli.group()
def search() -> None:
    """Searches beyond the paper."""


def _scheduler(ctx, param, value):
    """Click callback: refuse a ``--scheduler`` that is not an address, before anything runs."""
    if value is None:
        return None
    try:
        return check_scheduler_address(value)
    except InputError as e:
        raise click.BadParameter(str(e), ctx, param) from None


def _plan_search(grid, interp, params, sample, chunk_pairs: int, workers) -> None:
    """Refuse a combined search too big: ``sample`` (or all) pairs × the grid, chunks of ``chunk_pairs``."""
    pairs = limits.N_PAIRS if sample is None else sample
    in_flight = min(max(chunk_pairs, SEARCH_ROW), pairs)
    # a job joins the chunks of one angle rule's row (up to 800 pairs) or is one chunk; the results
    # of the top pairs are run again at the end
    _plan_lifetimes(grid, params, interp, pairs + 100, in_flight, kept=100, extra_bytes=pairs * 64)
    if workers is not None:
        limits.check_workers(workers, in_flight * grid.size)


@search.command()
@click.option("--out", type=Location(file_okay=False, path_type=Path), required=True,
              help="Result directory (resumed if it holds an unfinished search with the same settings).")
@click.option("--sample", type=Number(limits.SAMPLE), default=None,
              help=f"Search a uniform random sample of N pairs instead of all 640,000, {limits.SAMPLE}.")
@click.option("--seed", type=Number(limits.SEED), default=0, show_default=True,
              help=f"Seed of the sample, {limits.SEED}.")
@click.option("--chunk-pairs", type=Number(limits.CHUNK_PAIRS), default=200, show_default=True,
              help=f"Pairs per chunk (the unit of resuming and of a Dask task), {limits.CHUNK_PAIRS}.")
@click.option("--workers", type=Number(limits.WORKERS), default=None,
              help=f"Run the chunks on a local Dask cluster of N worker processes, {limits.WORKERS}.")
@click.option("--scheduler", default=None, callback=_scheduler,
              help="Run the chunks on an existing Dask cluster at tcp://HOST:PORT.")
@integrator_option
@study_options
@json_option
def combined(out, sample, seed, chunk_pairs, workers, scheduler, integrator, as_json, **kw):
    """Every angle rule set × every stiffness rule set (640,000 pairs, §3.4) over the grid."""
    from ..study import jobs

    grid, interp, params = study_from(kw)
    _plan_search(grid, interp, params, sample, chunk_pairs, workers)
    result = jobs.search_combined(out, grid, interp, params, integrator, sample, seed, chunk_pairs, workers,
                                  scheduler, progress=True)
    summary = result.summary(None if sample is not None else 100)
    lines = [f"combined search ({result.integrator}): {summary['completed']} of {summary['pairs']} pairs × "
             f"{grid.size} starts; {result.seconds:.1f} s in this run", "best pairs:"]
    lines += [f"  {n + 1:>2}. [{r['angle_rule']}] + [{r['stiffness_rule']}]  {r['success_rate']:6.2f}%"
              for n, r in enumerate(summary["results"][:10])]
    lines.append(f"wrote {out}")
    emit(as_json, summary, "\n".join(lines))


def _family(ctx, param, value):
    from ..model.families import family

    try:
        family(value)
    except InputError as e:
        raise click.BadParameter(str(e), ctx, param) from None
    return value


@cli.command()
@click.option("--family", "family_name", required=True, callback=_family,
              help="The rule family to optimise: paper | direction | adaptive | fall (docs/learners.md).")
@click.option("--method", required=True, type=Choice(list(OPTIMIZERS)),
              help="random (Optuna's random sampler, the control), ga (DEAP), cmaes (cma), tpe (Optuna).")
@click.option("--budget", type=Number(limits.BUDGET), required=True,
              help=f"Candidates to evaluate in all, {limits.BUDGET}; a larger budget extends a finished run.")
@click.option("--seed", type=Number(limits.SEED), default=0, show_default=True, help=f"Seed, {limits.SEED}.")
@click.option("--out", type=Location(file_okay=False, path_type=Path), required=True,
              help="Run directory: trials.db (an Optuna study in SQLite) and optimize.json; resumed if it "
                   "holds a run with the same settings.")
@click.option("--workers", type=Number(limits.WORKERS), default=None,
              help=f"Score each batch on a local Dask cluster of N worker processes, {limits.WORKERS}.")
@click.option("--scheduler", default=None, callback=_scheduler,
              help="Score each batch on an existing Dask cluster at tcp://HOST:PORT.")
@integrator_option
@study_options
@json_option
def optimize(family_name, method, budget, seed, out, workers, scheduler, integrator, as_json, **kw):
    """Optimise a rule family's parameters on the grid's starts (§4: "Genetic Algorithms could be used")."""
    from ..experiments.optimize import Settings
    from ..model.startset import StartSet
    from ..study import jobs

    grid, interp, params = study_from(kw)
    _plan_lifetimes(grid, params, interp, pairs=32, in_flight=32, kept=1)
    if workers is not None and scheduler is not None:
        raise InputError("give --workers or --scheduler, not both")
    _own_joint_update(family_name, interp)
    settings = Settings(family_name, method, seed, integrator, interp, params, StartSet("grid", grid=grid))
    result = jobs.optimize(settings, budget, out, workers, scheduler, progress=True)
    summary = result.summary()
    best = summary["best"]
    lines = [f"{family_name}/{method} seed {seed} ({settings.integrator}): {len(result.candidates)} candidates, "
             f"{result.evaluated} evaluated in this run in {result.seconds:.1f} s",
             f"best: {best['training_rate']:.2f}% on the {grid.size} training starts (candidate {best['index']})"]
    lines += [f"  {k} = {v:.6g}" if isinstance(v, float) else f"  {k} = {v}" for k, v in best["candidate"].items()]
    lines.append(f"wrote {out}")
    emit(as_json, summary, "\n".join(lines))


def _names(known):
    def check(ctx, param, value):
        if value is None:
            return None
        names = [v.strip() for v in value.split(",") if v.strip()]
        bad = [n for n in names if n not in known]
        if bad or not names:
            raise click.BadParameter(f"must be a comma-separated list of {', '.join(known)}, got "
                                     f"{limits.shown(value)}", ctx, param)
        return names
    return check


@cli.command()
@click.option("--out", type=Location(file_okay=False, path_type=Path), required=True,
              help="Campaign directory (resumed where it stopped).")
@click.option("--families", default=None, callback=_names(tuple(FAMILIES)),
              help="Families to optimise, comma-separated [default: all four].")
@click.option("--methods", default=None, callback=_names(OPTIMIZERS),
              help="Methods, comma-separated [default: all four].")
@click.option("--seeds", type=Number(limits.CAMPAIGN_SEEDS), default=5, show_default=True,
              help=f"Seeds (runs) of each family and method, {limits.CAMPAIGN_SEEDS}.")
@click.option("--budget", type=Number(limits.BUDGET), default=200, show_default=True,
              help=f"Candidates each run evaluates, {limits.BUDGET}.")
@click.option("--workers", type=Number(limits.WORKERS), default=None,
              help=f"Score each batch on a local Dask cluster of N worker processes, {limits.WORKERS}.")
@json_option
def learners(out, families, methods, seeds, budget, workers, as_json):
    """Optimise every family with every method and judge the best on held-out starts (issue 14)."""
    from ..study import jobs

    summary = jobs.learners(out, families, methods, seeds, budget, workers, progress=True)
    lines = [f"{'family':<10} {'method':<7} {'training':>9} {'held out Euler':>15} {'held out exact':>15}"]
    lines += [f"{r['family']:<10} {r['method']:<7} {r['training_rate']:>8.2f}% "
              f"{r['rates']['euler']['held_out']:>14.2f}% {r['rates']['exact']['held_out']:>14.2f}%"
              for r in summary["rows"]]
    lines += [f"{p['preset']:<18} {p['rates']['euler']['training']:>8.2f}% "
              f"{p['rates']['euler']['held_out']:>14.2f}% {p['rates']['exact']['held_out']:>14.2f}%"
              for p in summary["paper"]]
    met = summary["goal_met_by"]
    lines.append(f"goal {summary['goal']:.0f}% held out under both integrators: "
                 + (f"met by {', '.join(met)}" if met else
                    f"not met; best {summary['best_held_out_both']:.2f}%"))
    lines.append(f"wrote {out}")
    emit(as_json, summary, "\n".join(lines))


_energy_option = click.option(
    "--energy", type=Number(limits.ENERGY), default=None,
    help=f"Mechanical energy E = m·g·y + m·v²/2 at the apex, J, {limits.ENERGY} [default: the start state's, "
         "1784.8 J for the paper's].")
_exact_option = click.option(
    "--integrator", type=Choice(["exact", "euler"]), default="exact", show_default=True,
    help="exact: the continuous-time model, slopes from the variational equations; euler: the paper's 1-ms "
         "Forward Euler, for contrast (its map jumps at the step grid; slopes are secants).")


@cli.command()
@click.option("--alpha", type=ALPHA, required=True, help=f"Attack angle α, degrees from the ground, {limits.ALPHA}.")
@click.option("--stiffness", type=STIFFNESS, required=True, help=f"Leg stiffness k, N/m, {limits.STIFFNESS}.")
@click.option("--samples", type=Number(limits.APEX_SAMPLES), default=1000, show_default=True,
              help=f"Apex heights sampled, {limits.APEX_SAMPLES}.")
@_energy_option
@_exact_option
@click.option("--out", type=Location(dir_okay=False, path_type=Path),
              help="Draw the map to this .png, .pdf or .svg file.")
@constant_options
@json_option
def returnmap(alpha, stiffness, samples, energy, integrator, out, as_json, **kw):
    """The apex return map P(y) of one (α, k) and its periodic gaits, with their stability (issue 15)."""
    from ..study import dynamics

    rmap = dynamics.returnmap(alpha, stiffness, samples, energy, constants_from(kw), integrator, out)
    lines = [f"return map α = {rmap.alpha_deg:g}°, k = {rmap.stiffness:g} N/m, E = {rmap.energy:.2f} J "
             f"({rmap.integrator}): apex heights {rmap.touchdown_height:.4f}–{rmap.highest_apex:.4f} m, "
             f"{len(rmap.heights)} samples"]
    lines += [f"  {'stable' if f.stable else 'unstable' if f.slope == f.slope else 'unknown stability:'} gait "
              f"y* = {f.apex_height:.10f} m, P′(y*) = {f.slope:.6f}, |P(y*) − y*| = {f.residual:.1e} m"
              for f in rmap.fixed_points] or ["  no periodic gait"]
    lines += [f"  {n} samples fail: {label.replace('_', ' ')}" for label, n in rmap.failures().items()]
    if out is not None:
        lines.append(f"wrote {out}")
    emit(as_json, rmap.summary(), "\n".join(lines))


def _gait_grid_options(f):
    from ..study.dynamics import GAIT_GRID

    return grid_options(f, GAIT_GRID)


@cli.command()
@click.option("--out", type=Location(file_okay=False, path_type=Path), required=True,
              help="Directory for gaits.parquet, gaits.json, gaits.md and the figures.")
@click.option("--samples", type=Number(limits.APEX_SAMPLES), default=100, show_default=True,
              help=f"Apex heights sampled per (α, k), {limits.APEX_SAMPLES}.")
@_energy_option
@click.option("--no-overlay", is_flag=True,
              help="Leave out the overlay on the paper's 10-s maps and the learners' paths (about 10 s).")
@_gait_grid_options
@constant_options
@json_option
def gaits(out, samples, energy, no_overlay, as_json, **kw):
    """Periodic gaits over (α, k): how many, the stable one's height, |P′|, its basin; the overlay on Fig. 3."""
    from ..study import dynamics

    grid, params = grid_from(kw), constants_from(kw)
    record = dynamics.gaits(out, grid, samples, energy, params, progress=True, with_overlay=not no_overlay)
    g = record["gaits"]
    lines = [f"gaits over {grid.n_alpha} × {grid.n_stiffness} (α, k) at E = {g['energy']:.2f} J: "
             f"{g['with_fixed_point']} with a periodic gait, {g['with_stable_gait']} with a stable one, "
             f"the start in its basin at {g['start_in_basin']}"]
    for name, part in record.get("overlay", {}).get("integrators", {}).items():
        lines.append(f"  overlay on the 10-s map ({name}): {part['agree']} agree, {part['differ']} differ")
    lines.append(f"wrote {out}")
    emit(as_json, record, "\n".join(lines))


@cli.command()
@click.option("--stiffness", type=STIFFNESS, required=True, help=f"Leg stiffness k, N/m, {limits.STIFFNESS}.")
@click.option("--out", type=Location(file_okay=False, path_type=Path), required=True,
              help="Directory for viability.parquet, viability.json and viability.png.")
@_energy_option
@click.option("--states", type=Number(limits.APEX_SAMPLES), default=200, show_default=True,
              help=f"Apex-height cells of the state grid, {limits.APEX_SAMPLES}.")
@click.option("--actions", type=Number(limits.APEX_SAMPLES), default=200, show_default=True,
              help=f"Attack angles of the action grid, {limits.APEX_SAMPLES}.")
@click.option("--alpha-min", type=ALPHA, default=20.0, show_default=True,
              help=f"Smallest attack angle of the actions, deg, {limits.ALPHA}.")
@click.option("--alpha-max", type=ALPHA, default=90.0, show_default=True,
              help=f"Largest attack angle of the actions, deg, {limits.ALPHA}.")
@constant_options
@json_option
def viability(stiffness, out, energy, states, actions, alpha_min, alpha_max, as_json, **kw):
    """Viability over apex height × attack angle at one stiffness: transition map, kernel, measure (vibly)."""
    from ..study import dynamics

    s = dynamics.viability(out, stiffness, energy, constants_from(kw), states, actions, (alpha_min, alpha_max))
    kernel = ", ".join(f"{lo:.3f}–{hi:.3f} m" for lo, hi in s["kernel_intervals"]) or "empty"
    emit(as_json, s, f"viability k = {s['stiffness']:g} N/m, E = {s['energy']:.2f} J: kernel {kernel} "
                     f"({s['kernel_share']:.1%} of the states), mean measure in it {s['mean_measure_in_kernel']:.3f}"
                     f"\nwrote {out}")


@cli.command()
@click.option("--alpha", type=ALPHA, required=True, help=f"(Start) attack angle α, degrees, {limits.ALPHA}.")
@click.option("--stiffness", type=STIFFNESS, required=True, help=f"(Start) stiffness k, N/m, {limits.STIFFNESS}.")
@rules_options
@click.option("--preset", default=None, callback=lambda c, p, v: _preset(c, p, v),
              help="A learner shipped with the package (docs/learners.md).")
@integrator_option
@interpretation_options
@model_options
@click.option("--out", type=Location(dir_okay=False, path_type=Path), required=True,
              help="The video: FILE.gif (Pillow) or FILE.mp4 (H.264, imageio-ffmpeg).")
@click.option("--fps", type=Number(limits.FPS), default=25.0, show_default=True,
              help=f"Frames per second, {limits.FPS}.")
@click.option("--playback-speed", type=Number(limits.PLAYBACK), default=1.0, show_default=True,
              help=f"Real-time factor, {limits.PLAYBACK}.")
@json_option
def animate(alpha, stiffness, integrator, preset, out, fps, playback_speed, as_json, **kw):
    """Animate one episode, or with a learner its whole lifetime, as a GIF or MP4 (issue 16)."""
    from ..study.animate import animate as run
    from ..study.animation import check_output

    check_output(out, fps)
    angle_rule, stiffness_rule, rule, interp = _learner_options(preset, kw)
    params = params_from(kw)
    limits.check_trajectory(params.n_steps)
    learner = None
    if preset is not None:
        learner = {"family": _preset_family(preset, interp)}
    elif angle_rule is not None or stiffness_rule is not None or rule is not None:
        learner = {"angle_rule": angle_rule, "stiffness_rule": stiffness_rule, "rule": rule}
    if learner is not None:
        params.environment.check_episodes(interp.max_episodes)
    s = run(out, alpha, stiffness, params, integrator, learner, interp, fps, playback_speed, progress=True)
    emit(as_json, s, f"wrote {out}: {s['frames']} frames at {fps:g} fps ({s['video_seconds']:.1f} s of video, "
                     f"{s['simulated_seconds']:.1f} s simulated at {s['speed']:.3g}× real time), "
                     f"{s['episodes']} episode{'s' if s['episodes'] != 1 else ''}, {s['outcome']}")
