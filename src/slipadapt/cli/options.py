"""Options shared by the commands, and their conversion into the library's value types."""

from __future__ import annotations

import click

from ..errors import InputError
from ..model.grid import Grid
from ..model.integrators import DEFAULT_INTEGRATOR, INTEGRATORS
from ..model.params import SLIPParams


def emit(as_json: bool, payload: dict, text: str) -> None:
    """Print ``payload`` as JSON with sorted keys, or ``text``."""
    from ..results.store import dumps_json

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


def params_from(kw: dict) -> SLIPParams:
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


def grid_from(kw: dict) -> Grid:
    names = ("alpha_min", "alpha_max", "n_alpha", "stiffness_min", "stiffness_max", "n_stiffness")
    return Grid(**{k: kw.pop(k) for k in names})


_INTERP_DEST = {"alpha_min": "learn_alpha_min", "alpha_max": "learn_alpha_max"}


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
    return grid_from(kw), interpretation_from(kw), params_from(kw)


integrator_option = click.option(
    "--integrator", type=str, default=DEFAULT_INTEGRATOR, show_default=True,
    help=f"Integrator: {' | '.join(INTEGRATORS)} (euler integrates with --dt; exact uses --dt only to sample "
         "trajectories).")
json_option = click.option("--json", "as_json", is_flag=True, help="Print JSON with stable keys.")


