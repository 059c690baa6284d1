"""One lifetime of up to 100 episodes with a learning rule applied between them (§2.1–2.2).

The public, validating wrapper around :func:`slipadapt.kernels.learning.lifetime`,
for the paper's rule sets or a rule users write, under any integrator.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..kernels.layout import (
    L_ALPHA,
    L_DISTANCE,
    L_EPISODES,
    L_STIFFNESS,
    N_LIFE,
    N_LOG,
)
from ..kernels.learning import run_lifetime_kernel
from ..model.integrators import DEFAULT_INTEGRATOR, INTEGRATORS, check_integrator
from ..model.interpretation import Interpretation
from ..model.noise import Sensing
from ..model.params import SLIPParams, check_alpha, check_stiffness
from ..model.rules import RuleSet
from ..model.status import LifetimeEnd
from ..results.lifetime import LifetimeResult
from .engine import LOG_ORDER, RulePairs, check_reading
from .userrule import UserRule, run_guarded
from .world import kernel_env


def as_rule(rule: RuleSet | str | None) -> RuleSet | None:
    """Accept a :class:`RuleSet`, its text form, or None (no adaptation of that parameter)."""
    if rule is None or isinstance(rule, RuleSet):
        return rule
    return RuleSet.parse(rule)


def check_learner(angle_rule, stiffness_rule, rule: UserRule | None, required: bool = False):
    """(angle rule set, stiffness rule set) parsed, or refuse a user's rule given together with them."""
    angle_rule, stiffness_rule = as_rule(angle_rule), as_rule(stiffness_rule)
    if rule is not None and (angle_rule is not None or stiffness_rule is not None):
        raise InputError("give the paper's rule sets or a rule file, not both")
    if required and rule is None and angle_rule is None and stiffness_rule is None:
        raise InputError("give an angle rule set, a stiffness rule set, both, or a rule file")
    return angle_rule, stiffness_rule


def run_lifetime(alpha_deg: float, stiffness: float, angle_rule: RuleSet | str | None = None,
                 stiffness_rule: RuleSet | str | None = None,
                 interpretation: Interpretation | None = None,
                 params: SLIPParams | None = None, integrator: str = DEFAULT_INTEGRATOR,
                 rule: UserRule | None = None, sensing: Sensing | None = None, start: int = 0,
                 hold_stable: bool = False, family=None) -> LifetimeResult:
    """Run one lifetime from (α in degrees, k in N/m), adapting α and/or k (§2.2, §3.2–3.4).

    The learner is the paper's ``angle_rule`` and/or ``stiffness_rule``, or a
    user's ``rule`` (:func:`~slipadapt.simulation.userrule.load_rule_file`);
    with none of them it is the non-learning SLIP of §3.1 repeated.
    ``sensing`` puts noise on the D the learner sees, drawn as for start
    number ``start`` of a batch (:mod:`slipadapt.kernels.sensing`); the log
    then holds the D it saw. ``hold_stable``: after a stable episode that does
    not end the lifetime (``success = final_stable``), the learner keeps α and
    k instead of applying its rule, until the next fall. ``family`` is a
    candidate of a built-in family instead (a one-row
    :class:`~slipadapt.simulation.families.FamilyLearner` or
    :class:`~slipadapt.simulation.engine.RulePairs`, :func:`~slipadapt.simulation.families.learner_for`).
    """
    alpha_deg = check_alpha(alpha_deg)
    stiffness = check_stiffness(stiffness)
    integrator = check_integrator(integrator)
    if isinstance(start, bool) or not isinstance(start, (int, np.integer)) or not 0 <= start < 2**53:
        raise InputError(f"start must be a whole number from 0 to 2**53 - 1, got {str(start)[:40]}")
    angle_rule, stiffness_rule = check_learner(angle_rule, stiffness_rule, rule)
    if family is not None and (rule is not None or angle_rule is not None or stiffness_rule is not None):
        raise InputError("give one learner: rule sets, a rule file or a family's candidate")
    interp = Interpretation() if interpretation is None else interpretation
    if not interp.alpha_min <= alpha_deg <= interp.alpha_max:
        raise InputError(f"start angle {alpha_deg}° lies outside the learning range "
                         f"[{interp.alpha_min}, {interp.alpha_max}]°")
    params = SLIPParams() if params is None else params
    check_reading(interp, integrator)
    env = kernel_env(params, interp.max_episodes)
    if family is not None:
        interp_row = family.readings[0] if isinstance(family, RulePairs) and family.readings else interp
        learner = family.kernel_form()
    elif rule is not None:
        learner, interp_row = rule.dispatcher, interp
    else:
        learner, interp_row = RulePairs.of(angle_rule, stiffness_rule).kernel_form(), interp
    out = np.full(N_LIFE, np.nan)
    log = np.full((interp.max_episodes, N_LOG), np.nan)
    end = []

    def run():
        end.append(run_lifetime_kernel(learner, INTEGRATORS[integrator].code, alpha_deg, stiffness,
                                       interp_row.as_array(0.0 if sensing is None else sensing.sigma,
                                                       0 if sensing is None else sensing.seed, hold_stable),
                                       params.as_array(), params.n_steps, out, log, start, env))

    if rule is not None:
        run_guarded(rule, run)
    else:
        run()
    n = int(out[L_EPISODES])
    return LifetimeResult(
        alpha0=alpha_deg, stiffness0=stiffness, end=LifetimeEnd(int(end[0])), episodes=n,
        alpha=float(out[L_ALPHA]), stiffness=float(out[L_STIFFNESS]), distance=float(out[L_DISTANCE]),
        log=log[:n][:, list(LOG_ORDER)], angle_rule=angle_rule, stiffness_rule=stiffness_rule,
        interpretation=interp, rule=rule.name if rule is not None else None, integrator=integrator,
    )
