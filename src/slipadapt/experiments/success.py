"""Success rate of one learner over the grid (§2.2, Figs. 4B, 6B, 7).

"The success rate is number of points out of all 1600 possible starting
points that lead to a stable solution (in percentage)." The learner is one
rule set, one angle/stiffness pair, or a rule a user wrote.
"""

from __future__ import annotations

from ..errors import InputError
from ..model import presets
from ..model.grid import Grid
from ..model.integrators import DEFAULT_INTEGRATOR
from ..model.interpretation import Interpretation
from ..model.params import SLIPParams
from ..model.rules import RuleSet
from ..results.provenance import provenance
from ..results.success import SuccessMap
from ..simulation.engine import FirstEpisodes, RulePairs, matching_first, run_lifetimes
from ..simulation.families import learner_for
from ..simulation.lifetime import check_learner
from ..simulation.userrule import UserRule


def success_map(angle_rule: RuleSet | str | None = None, stiffness_rule: RuleSet | str | None = None,
                grid: Grid | None = None, interpretation: Interpretation | None = None,
                params: SLIPParams | None = None, first: FirstEpisodes | None = None,
                integrator: str = DEFAULT_INTEGRATOR, rule: UserRule | None = None,
                engine: str = "lanes", preset: str | None = None) -> SuccessMap:
    """Run the lifetimes of one learner from every grid start.

    The learner is the paper's ``angle_rule`` and/or ``stiffness_rule``, a
    user's ``rule``, or a ``preset`` (:mod:`slipadapt.model.presets`).
    ``first`` (the grid's first episodes, with their constants and
    integrator) is computed if not given.
    """
    angle_rule, stiffness_rule = check_learner(angle_rule, stiffness_rule, rule, required=preset is None)
    if preset is not None and (rule is not None or angle_rule is not None or stiffness_rule is not None):
        raise InputError("give one learner: --preset, the paper's rule sets or a rule file")
    grid = Grid() if grid is None else grid
    interp = Interpretation() if interpretation is None else interpretation
    if grid.alpha_min < interp.alpha_min or grid.alpha_max > interp.alpha_max:
        raise InputError("grid angles must lie inside the learning range "
                         f"[{interp.alpha_min}, {interp.alpha_max}]°")
    first = matching_first(first, grid, params, integrator)
    if preset is not None:
        name, values = presets.preset(preset)
        learner = learner_for(name, [values], interp)
    else:
        learner = rule if rule is not None else RulePairs.of(angle_rule, stiffness_rule)
    outcomes = run_lifetimes(learner, first, interp, engine=engine)
    shape = grid.shape
    extra = {"rule": rule.describe()} if rule is not None else {}
    if preset is not None:
        extra = {"preset": {"name": preset, **presets.PRESETS[preset]}}
    return SuccessMap(
        grid=grid, angle_rule=angle_rule, stiffness_rule=stiffness_rule,
        end=outcomes.end[0].reshape(shape), episodes=outcomes.episodes[0].reshape(shape),
        alpha=outcomes.alpha[0].reshape(shape), stiffness=outcomes.stiffness[0].reshape(shape),
        interpretation=interp, params=first.params,
        metadata=provenance(params=first.params, grid=grid, interpretation=interp, integrator=first.integrator,
                            **extra),
        rule=rule.name if rule is not None else (f"preset {preset}" if preset else None),
        integrator=first.integrator,
    )
