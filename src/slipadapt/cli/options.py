"""Options shared by the commands, and their conversion into the library's value types.

Every numeric option has the range of :mod:`slipadapt.model.limits` (listed in
``docs/limits.md``), checked while the command line is parsed, before any work.
"""

from __future__ import annotations

import os
from pathlib import Path

import click

from ..errors import InputError
from ..model import limits
from ..model.grid import Grid
from ..model.integrators import DEFAULT_INTEGRATOR, INTEGRATORS
from ..model.params import SLIPParams


class Number(click.ParamType):
    """A number in ASCII digits (no nan, inf, ``_`` or other scripts' digits) within a :class:`limits.Range`."""

    def __init__(self, rng: limits.Range):
        self.rng = rng
        self.name = "integer" if rng.integer else "number"

    def convert(self, value, param, ctx):
        if isinstance(value, str):
            v = limits.parse_number(value, self.rng.integer)
        elif isinstance(value, bool):
            v = None
        elif self.rng.integer:
            v = value if isinstance(value, int) else None
        else:
            v = float(value) if isinstance(value, (int, float)) else None
        if v is None:
            kind = "an integer" if self.rng.integer else "a number"
            self.fail(f"must be {kind} in ASCII digits, got {limits.shown(value)}", param, ctx)
        if not self.rng.contains(v):
            self.fail(self.rng.complaint(value), param, ctx)
        return v


class Choice(click.Choice):
    """:class:`click.Choice` whose error line quotes at most about 80 characters of the value."""

    def convert(self, value, param, ctx):
        try:
            return super().convert(value, param, ctx)
        except click.BadParameter:
            self.fail(f"{limits.shown(value)} is not one of {', '.join(map(str, self.choices))}", param, ctx)


PATH_BYTES = 4096
"""Longest path accepted, in bytes (Linux's PATH_MAX); each part may have 255 (NAME_MAX)."""


class Location(click.Path):
    """:class:`click.Path` that refuses paths no file system can hold (a NUL, an over-long name) and
    paths that are not UTF-8 text, which the table writers (pyarrow) cannot open."""

    def convert(self, value, param, ctx):
        text = os.fspath(value)
        try:
            raw = text.encode("utf-8")
        except UnicodeError:
            self.fail(f"must be UTF-8 text, got {limits.shown(text)}", param, ctx)
        if b"\0" in raw or not raw:
            self.fail(f"must be a non-empty path without NUL characters, got {limits.shown(text)}", param, ctx)
        if len(raw) > PATH_BYTES or any(len(part) > 255 for part in raw.split(b"/")):
            self.fail(f"is longer than a path may be ({PATH_BYTES} bytes, 255 per name): "
                      f"{limits.shown(text)}", param, ctx)
        return super().convert(value, param, ctx)


def out_option(required: bool = False, help: str = "", file_okay: bool = False):
    """``--out DIR`` (or a file, with ``file_okay``): a :class:`Location`."""
    return click.option("--out", type=Location(file_okay=file_okay, dir_okay=not file_okay, path_type=Path),
                        required=required, help=help)


def emit(as_json: bool, payload: dict, text: str) -> None:
    """Print ``payload`` as JSON with sorted keys, or ``text``."""
    from ..results.store import dumps_json

    click.echo(dumps_json(payload) if as_json else text)


def _constant_options() -> list:
    d = SLIPParams()
    return [
        click.option("--mass", type=Number(limits.MASS), default=d.mass, show_default=True,
                     help=f"Body mass m, kg, {limits.MASS}."),
        click.option("--rest-length", type=Number(limits.REST_LENGTH), default=d.rest_length, show_default=True,
                     help=f"Leg rest length l0, m, {limits.REST_LENGTH}."),
        click.option("--gravity", type=Number(limits.GRAVITY), default=d.gravity, show_default=True,
                     help=f"g, m/s^2, {limits.GRAVITY}."),
        click.option("--dt", type=Number(limits.DT), default=d.dt, show_default=True,
                     help=f"Euler time step, s, {limits.DT}; duration / dt at most {limits.N_STEPS.hi:.0e}."),
        click.option("--duration", type=Number(limits.DURATION), default=d.duration, show_default=True,
                     help=f"Episode length counted as stable, s, {limits.DURATION}."),
        click.option("--speed", "vx0", type=Number(limits.SPEED), default=d.vx0, show_default=True,
                     help=f"Start (apex) horizontal speed, m/s, {limits.SPEED}."),
        click.option("--height", "y0", type=Number(limits.HEIGHT), default=d.y0, show_default=True,
                     help=f"Start (apex) height, m, {limits.HEIGHT}."),
    ]


def model_options(f):
    """Options for the SLIPParams constants (defaults: the paper's, §2.1) and the environment."""
    for opt in reversed(_constant_options() + environment_options):
        f = opt(f)
    return f


def constant_options(f):
    """Options for the SLIPParams constants alone (flat ground, no wear or load), for the dynamics commands."""
    for opt in reversed(_constant_options()):
        f = opt(f)
    return f


_CONSTANTS = ("mass", "rest_length", "gravity", "dt", "duration", "vx0", "y0")


def params_from(kw: dict) -> SLIPParams:
    environment = environment_from(kw)
    return SLIPParams(**{k: kw.pop(k) for k in _CONSTANTS}, environment=environment)


def constants_from(kw: dict) -> SLIPParams:
    """The :class:`SLIPParams` of :func:`constant_options` (removed from ``kw``)."""
    return SLIPParams(**{k: kw.pop(k) for k in _CONSTANTS})


environment_options = [
    click.option("--ground", type=Choice(["flat", "step", "stairs", "rough"]), default="flat", show_default=True,
                 help="Ground profile h(x) (docs/conventions.md): flat; step (--step-x, --step-height); stairs "
                      "(--step-x, --step-length, --step-height); rough (--roughness, --segment, --ground-seed)."),
    click.option("--step-x", type=Number(limits.STEP_X),
                 help=f"Where the step or the stairs begin, m, {limits.STEP_X}."),
    click.option("--step-height", type=Number(limits.STEP_HEIGHT),
                 help=f"Height H of the step or of each stair, m, {limits.STEP_HEIGHT}, negative for down; "
                      "|H| below --height."),
    click.option("--step-length", type=Number(limits.STEP_LENGTH),
                 help=f"One stair every L metres, {limits.STEP_LENGTH}."),
    click.option("--roughness", type=Number(limits.ROUGHNESS),
                 help=f"σ of the rough ground's segment heights, m, {limits.ROUGHNESS}."),
    click.option("--segment", type=Number(limits.SEGMENT), help=f"Length of each rough segment, m, {limits.SEGMENT}."),
    click.option("--ground-seed", type=Number(limits.SEED), help=f"Seed of the rough ground (numpy default_rng), "
                                                                  f"{limits.SEED}; default 0."),
    click.option("--ground-per-episode", is_flag=True,
                 help="Every episode meets new rough ground, drawn from the seed and the episode's index."),
    click.option("--ground-change-after", type=Number(limits.CHANGE_EPISODE), metavar="N",
                 help=f"Flat ground for the first N episodes of a lifetime, then the --ground profile, "
                      f"{limits.CHANGE_EPISODE}."),
    click.option("--wear", type=Number(limits.WEAR), default=0.0, show_default=True,
                 help=f"The leg keeps k·(1 − W)^i of the commanded stiffness in episode i (0-based), W {limits.WEAR}."),
    click.option("--load-after", type=Number(limits.CHANGE_EPISODE), metavar="N",
                 help=f"From episode N (0-based) on, the body carries --load, {limits.CHANGE_EPISODE}."),
    click.option("--load", type=Number(limits.LOAD), help=f"Mass added from --load-after on, kg, {limits.LOAD}."),
]
"""The environment (issue 13, :mod:`slipadapt.model.environment`): every command that runs episodes has them."""


def environment_from(kw: dict):
    """The :class:`~slipadapt.model.environment.Environment` of the options (removed from ``kw``)."""
    from ..model.environment import Environment, Ground

    names = ("step_x", "step_height", "step_length", "roughness", "segment")
    profile = {k: kw.pop(k) for k in names}
    kind, seed = kw.pop("ground"), kw.pop("ground_seed")
    if seed is not None and kind != "rough":
        raise InputError(f"--ground-seed applies to --ground rough, not {kind}")
    if kw["load_after"] is not None and kw["load"] is None:
        raise InputError("--load-after needs --load M, the mass in kg the body carries")
    ground = Ground(kind, seed=0 if seed is None else seed, **profile)
    return Environment(ground, per_episode=kw.pop("ground_per_episode"), change_after=kw.pop("ground_change_after"),
                       wear=kw.pop("wear"), load_after=kw.pop("load_after"), load=kw.pop("load") or 0.0)


def grid_options(f, d: Grid | None = None):
    """Options for the grid of starts (defaults: ``d``, else the paper's 40 × 40, §2.2)."""
    d = Grid() if d is None else d
    alpha, k, side = Number(limits.ALPHA), Number(limits.STIFFNESS), Number(limits.GRID_SIDE)
    opts = [
        click.option("--alpha-min", type=alpha, default=d.alpha_min, show_default=True,
                     help=f"Smallest attack angle, deg, {limits.ALPHA}."),
        click.option("--alpha-max", type=alpha, default=d.alpha_max, show_default=True,
                     help=f"Largest attack angle, deg, {limits.ALPHA}."),
        click.option("--n-alpha", type=side, default=d.n_alpha, show_default=True,
                     help=f"Number of attack angles, {limits.GRID_SIDE}."),
        click.option("--stiffness-min", type=k, default=d.stiffness_min, show_default=True,
                     help=f"Smallest stiffness, N/m, {limits.STIFFNESS}."),
        click.option("--stiffness-max", type=k, default=d.stiffness_max, show_default=True,
                     help=f"Largest stiffness, N/m, {limits.STIFFNESS}."),
        click.option("--n-stiffness", type=side, default=d.n_stiffness, show_default=True,
                     help=f"Number of stiffnesses, {limits.GRID_SIDE}."),
    ]
    for opt in reversed(opts):
        f = opt(f)
    return f


def grid_from(kw: dict) -> Grid:
    names = ("alpha_min", "alpha_max", "n_alpha", "stiffness_min", "stiffness_max", "n_stiffness")
    return Grid(**{k: kw.pop(k) for k in names})


_INTERP_DEST = {"alpha_min": "learn_alpha_min", "alpha_max": "learn_alpha_max"}
_INTERP_RANGES = {"stiffness_factor": limits.STIFFNESS_FACTOR, "max_episodes": limits.MAX_EPISODES,
                  "alpha_min": limits.ALPHA, "alpha_max": limits.ALPHA}


def interpretation_options(f):
    """One option per open choice of the paper (defaults: :data:`slipadapt.model.interpretation.DEFAULT`)."""
    from enum import IntEnum

    from ..model.interpretation import DEFAULT, INTERPRETATION_FIELDS

    d = DEFAULT.to_dict()
    opts = []
    for name in INTERPRETATION_FIELDS:
        value = getattr(DEFAULT, name)
        dest = _INTERP_DEST.get(name, name)
        flag = "--" + dest.replace("_", "-")
        if isinstance(value, IntEnum):
            choices = [m.name.lower() for m in type(value)]
            opts.append(click.option(flag, dest, type=Choice(choices), default=d[name], show_default=True,
                                     help=(type(value).__doc__ or "").strip().splitlines()[0]))
        else:
            rng = _INTERP_RANGES[name]
            opts.append(click.option(flag, dest, type=Number(rng), default=value, show_default=True,
                                     help={"stiffness_factor": "Factor on stiffness amounts (footnote 1)",
                                           "max_episodes": "Episodes in a lifetime (§2.1)",
                                           "alpha_min": "Smallest allowed attack angle, deg (§2.2)",
                                           "alpha_max": "Largest allowed attack angle, deg (§2.2)"}[name]
                                     + f", {rng}."))
    opts.append(click.option("--literal", is_flag=True,
                             help="Start from the straightforward reading instead of the calibrated default "
                                  "(options given explicitly still apply)."))
    for opt in reversed(opts):
        f = opt(f)
    return f


def interpretation_from(kw: dict):
    from ..model.interpretation import DEFAULT, INTERPRETATION_FIELDS, PAPER_LITERAL

    ctx = click.get_current_context()
    literal = kw.pop("literal")
    base = PAPER_LITERAL if literal else DEFAULT
    dest = {k: _INTERP_DEST.get(k, k) for k in INTERPRETATION_FIELDS}
    values = {k: kw.pop(dest[k]) for k in INTERPRETATION_FIELDS}
    given = {k: v for k, v in values.items()
             if ctx.get_parameter_source(dest[k]) is not click.core.ParameterSource.DEFAULT}
    return base.replace(**given)


def _rule(text):
    from ..model.rules import RuleSet

    return None if text is None else RuleSet.parse(text)


rule_options = [
    click.option("--angle-rule", help='Angle rule set A1–A5, e.g. "Increase, Unfixed, Fixed, 0.67, 0.23".'),
    click.option("--stiffness-rule", help='Stiffness rule set S1–S5, e.g. "Increase, Fixed, Fixed, 0.89, 1.00".'),
    click.option("--rule-file", metavar="FILE.py[:FUNCTION]",
                 help="A learning rule you wrote: FUNCTION (default: update) in FILE.py, compiled with numba "
                      "(docs/rules.md). Instead of --angle-rule/--stiffness-rule."),
]


def rules_options(f):
    """The learner: the paper's rule sets (--angle-rule, --stiffness-rule) or a rule file (--rule-file)."""
    for opt in reversed(rule_options):
        f = opt(f)
    return f


def learner_from(kw: dict):
    """(angle rule set, stiffness rule set, user rule) from the options; the user rule is loaded and compiled."""
    angle, stiffness, path = kw.pop("angle_rule"), kw.pop("stiffness_rule"), kw.pop("rule_file")
    if path is not None and (angle is not None or stiffness is not None):
        raise InputError("give --angle-rule/--stiffness-rule or --rule-file, not both")
    if path is None:
        return _rule(angle), _rule(stiffness), None
    from ..simulation.userrule import load_rule_file

    return None, None, load_rule_file(path)


def study_options(f):
    """Grid, interpretation and model options together: what every learning result depends on."""
    return grid_options(interpretation_options(model_options(f)))


def study_from(kw: dict):
    grid, interp, params = grid_from(kw), interpretation_from(kw), params_from(kw)
    params.environment.check_episodes(interp.max_episodes)
    return grid, interp, params


integrator_option = click.option(
    "--integrator", type=str, default=DEFAULT_INTEGRATOR, show_default=True,
    help=f"Integrator: {' | '.join(INTEGRATORS)} (euler integrates with --dt; exact uses --dt only to sample "
         "trajectories).")
json_option = click.option("--json", "as_json", is_flag=True, help="Print JSON with stable keys.")


