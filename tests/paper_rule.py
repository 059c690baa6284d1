"""The paper's rule sets written through the user-rule contract (docs/rules.md), as a rule file.

:func:`paper_rule_file` writes a file whose ``update`` re-implements one rule
pair of §2.2 under one interpretation, from the text of the paper, with the
pair and the options as module constants. The engines run it through the
same door as any user's rule; the tests check that it gives bit for bit the
built-in rule sets' results.
"""

from __future__ import annotations

import math
from pathlib import Path

TEMPLATE = '''\
import math

# rule pair: (R1 +1 Increase / -1 Decrease, R2 fixed?, R3 fixed?, R4, R5), used where adapted
ANGLE, ADAPT_ANGLE = {angle}, {adapt_angle}
STIFFNESS, ADAPT_STIFFNESS = {stiffness}, {adapt_stiffness}
ANGLE_SCALE = {angle_scale!r}       # degrees per unit of an angle amount
STIFFNESS_FIXED = {stiffness_fixed!r}   # the 10^4 factor on fixed stiffness amounts
STIFFNESS_UNFIXED = {stiffness_unfixed!r} # ... and on Eq. 1 (unfixed_scaling)
ZERO_DELTA = {zero_delta}           # 0 hold, -1 worse, +1 better
ABS_DENOMINATOR = {abs_denominator}
PAIR_BY_OUTCOME = {pair_by_outcome}  # R4 after an improvement, R5 after a worsening
ALTERNATING = {alternating}


def change(rule, sign, delta, fixed_scale, unfixed_scale):
    increase = (sign > 0) == (rule[0] > 0.0)
    fixed = rule[1] if increase else rule[2]
    if fixed != 0.0:
        if PAIR_BY_OUTCOME:
            amount = rule[3] if sign > 0 else rule[4]
        else:
            amount = rule[3] if increase else rule[4]
        amount = amount * fixed_scale
    else:
        d = abs(delta) if ABS_DENOMINATOR else delta
        amount = rule[3] / (2.0 + d) * unfixed_scale      # Eq. 1
    return amount if increase else -amount


def update(alpha, stiffness, distance, delta, stable, episode, memory):
    if delta != delta:                  # no ΔD after the first episode (first_delta = skip)
        return alpha, stiffness
    if delta > 0.0:
        sign = 1
    elif delta < 0.0:
        sign = -1
    else:
        sign = ZERO_DELTA
    if sign == 0:
        return alpha, stiffness
    both = ADAPT_ANGLE and ADAPT_STIFFNESS
    if ADAPT_ANGLE and not (ALTERNATING and both and episode % 2 == 1):
        alpha = alpha + change(ANGLE, sign, delta, ANGLE_SCALE, ANGLE_SCALE)
    if ADAPT_STIFFNESS and not (ALTERNATING and both and episode % 2 == 0):
        stiffness = stiffness + change(STIFFNESS, sign, delta, STIFFNESS_FIXED, STIFFNESS_UNFIXED)
    return alpha, stiffness
'''


def _rule(rule):
    if rule is None:
        return repr((0.0, 0.0, 0.0, 0.0, 0.0))
    return repr((1.0 if rule.increase else -1.0, float(rule.increase_fixed), float(rule.decrease_fixed),
                 rule.r4, rule.r5))


def paper_rule_file(path: Path, angle_rule, stiffness_rule, interp) -> Path:
    """Write the contract form of (angle_rule, stiffness_rule) under ``interp`` to ``path``; return it."""
    opt = interp.to_dict()
    path.write_text(TEMPLATE.format(
        angle=_rule(angle_rule), stiffness=_rule(stiffness_rule),
        adapt_angle=angle_rule is not None, adapt_stiffness=stiffness_rule is not None,
        angle_scale=180.0 / math.pi if opt["angle_unit"] == "radians" else 1.0,
        stiffness_fixed=interp.stiffness_factor,
        stiffness_unfixed=interp.stiffness_factor if opt["unfixed_scaling"] == "all" else 1.0,
        zero_delta={"hold": 0, "worse": -1, "better": 1}[opt["zero_delta"]],
        abs_denominator=opt["eq1_denominator"] == "abs",
        pair_by_outcome=opt["amount_pairing"] == "better_worse",
        alternating=opt["joint_update"] == "alternating"))
    return path
