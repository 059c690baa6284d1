"""Which reading of the paper's open choices reproduces its published numbers? (§2.2–3.4)

Each candidate :class:`~slipadapt.interpretation.Interpretation` is scored
against every success rate the paper prints: Tables 1 and 2 (the top five
angle and stiffness rule sets), Fig. 7 and Table 3 (combinations of the two
lists). The full mode also runs both 800-rule sweeps per candidate and checks
the paper's qualitative claims (every rule set beats the baseline; the top
five share their first three rules).

Candidates are plausible readings only, enumerated from the options; nothing
here fits a number.
"""

from __future__ import annotations

import itertools
import time
from dataclasses import dataclass, field, replace

import numpy as np

from ..model import paper
from ..model.grid import Grid
from ..model.integrators import DEFAULT_INTEGRATOR, EULER
from ..model.interpretation import (
    PAPER_LITERAL,
    AngleUnit,
    Distance,
    Eq1Denominator,
    FirstDelta,
    Interpretation,
    JointUpdate,
    SuccessCriterion,
    ZeroDelta,
)
from ..model.params import SLIPParams
from ..model.rules import all_rule_sets, rules_array
from ..model.status import LifetimeEnd
from ..simulation.engine import FirstEpisodes, RulePairs, matching_first, run_lifetimes
from ..simulation.lifetime import run_lifetime


@dataclass(frozen=True)
class Score:
    """How one interpretation compares with the paper's printed success rates (percentage points)."""

    interpretation: Interpretation
    table1: tuple[float, ...]
    table2: tuple[float, ...]
    table3: tuple[float, ...]
    zigzag_right: bool
    seconds: float
    sweep: dict = field(default_factory=dict)

    @property
    def fig7(self) -> float:
        """Fig. 7's pair (angle rank 1, stiffness rank 1) is Table 3's last row."""
        return self.table3[-1]

    def errors(self) -> dict[str, float]:
        """Mean absolute error per published group, and over all 15 numbers (:func:`gaps`)."""
        return gaps(self.table1, self.table2, self.table3)

    def summary(self) -> dict:
        """JSON-ready form."""
        return {"interpretation": self.interpretation.to_dict(), "label": self.interpretation.label(),
                "table1": list(self.table1), "table2": list(self.table2), "table3": list(self.table3),
                "fig7": self.fig7, "zigzag_right": self.zigzag_right, "errors": self.errors(),
                "sweep": self.sweep, "seconds": self.seconds}


def gaps(table1, table2, table3) -> dict[str, float]:
    """Mean absolute gap (points) to the paper per group (the rates of Tables 1, 2 and 3, in the paper's
    order), Fig. 7's (Table 3's last row), and over all 15 numbers."""
    t1 = [abs(a - b) for a, (_, b) in zip(table1, paper.TABLE1)]
    t2 = [abs(a - b) for a, (_, b) in zip(table2, paper.TABLE2)]
    t3 = [abs(a - b) for a, (*_, b) in zip(table3, paper.TABLE3)]
    return {"table1": float(np.mean(t1)), "table2": float(np.mean(t2)), "table3": float(np.mean(t3)),
            "fig7": abs(table3[-1] - paper.FIG7_RATE), "all": float(np.mean(t1 + t2 + t3))}


def _rates(end: np.ndarray) -> tuple[float, ...]:
    return tuple(float(v) for v in 100.0 * (end == int(LifetimeEnd.SUCCESS)).mean(axis=1))


def zigzags_away(interp: Interpretation, params: SLIPParams, stiffness: float = 20000.0,
                 alpha0: float = 80.0, integrator: str = DEFAULT_INTEGRATOR) -> bool:
    """Fig. 5B: from a start right of the J (k = 20,000 N/m), does the best angle rule
    oscillate (at least 3 reversals) while drifting to larger angles, never reaching stability?"""
    res = run_lifetime(alpha0, stiffness, paper.TABLE1[0][0], None, interp, params, integrator)
    alpha = res.column("alpha_deg")
    if res.success or alpha.size < 4:
        return False
    steps = np.sign(np.diff(alpha))
    reversals = int((steps[1:] * steps[:-1] < 0).sum())
    end_alpha = res.alpha if res.end is LifetimeEnd.UNSUITABLE else alpha[-1]
    return bool(reversals >= 3 and end_alpha > alpha0)


def score(interp: Interpretation, params: SLIPParams | None = None, grid: Grid | None = None,
          first: FirstEpisodes | None = None, integrator: str = DEFAULT_INTEGRATOR) -> Score:
    """Score one interpretation on Tables 1–3 and Fig. 7 (15 published rates) and Fig. 5B."""
    grid = Grid() if grid is None else grid
    first = matching_first(first, grid, params, integrator)
    t0 = time.perf_counter()
    t1_rules = rules_array([r for r, _ in paper.TABLE1])
    t2_rules = rules_array([r for r, _ in paper.TABLE2])
    t1 = run_lifetimes(RulePairs.one_parameter("angle", t1_rules), first, interp).end
    t2 = run_lifetimes(RulePairs.one_parameter("stiffness", t2_rules), first, interp).end
    ai = [a - 1 for a, _, _ in paper.TABLE3]
    si = [s - 1 for _, s, _ in paper.TABLE3]
    t3 = run_lifetimes(RulePairs(t1_rules[ai], t2_rules[si], True, True), first, interp).end
    return Score(interp, _rates(t1), _rates(t2), _rates(t3),
                 zigzags_away(interp, first.params, integrator=first.integrator), time.perf_counter() - t0)


def sweep_check(interp: Interpretation, params: SLIPParams | None = None, grid: Grid | None = None,
                first: FirstEpisodes | None = None, integrator: str = DEFAULT_INTEGRATOR) -> dict:
    """Run both 800-rule sweeps in memory and test the paper's qualitative claims (§3.2–3.3)."""
    grid = Grid() if grid is None else grid
    first = matching_first(first, grid, params, integrator)
    base = first.baseline().success_rate
    rules = all_rule_sets()
    r = rules_array(rules)
    out = {}
    for name, published in (("angle", paper.TABLE1), ("stiffness", paper.TABLE2)):
        t0 = time.perf_counter()
        rates = np.array(_rates(run_lifetimes(RulePairs.one_parameter(name, r), first, interp).end))
        order = np.argsort(-rates, kind="stable")
        top = [rules[i] for i in order[:5]]
        paper_best = rules.index(published[0][0])
        out[name] = {
            "all_beat_baseline": bool((rates > base).all()),
            "beat_baseline": int((rates > base).sum()),
            "top": [{"rule": str(rules[i]), "success_rate": float(rates[i])} for i in order[:5]],
            "top5_share_paper_first_three": all(t.column == published[0][0].column for t in top),
            "paper_best_rank": int(np.flatnonzero(order == paper_best)[0]) + 1,
            "paper_best_rate": float(rates[paper_best]),
            "best_rate": float(rates[order[0]]),
            "seconds": time.perf_counter() - t0,
        }
    return out


def candidates(base: Interpretation | None = None, integrator: str = DEFAULT_INTEGRATOR) -> list[Interpretation]:
    """The default candidate set.

    All 20 combinations of the three choices that move the numbers most
    (angle unit × meaning of D × success criterion), then each remaining
    choice varied alone from the literal reading with radians and from the
    same with D = vx0·t. Readings of D that ``integrator`` cannot give
    (``path_length`` needs Euler's steps) are left out.
    """
    base = PAPER_LITERAL if base is None else base
    out = [base.replace(angle_unit=u, distance=d, success=s)
           for u, d, s in itertools.product(AngleUnit, Distance, SuccessCriterion)]
    singles = [dict(first_delta=FirstDelta.SKIP, zero_delta=ZeroDelta.WORSE),
               dict(first_delta=FirstDelta.SKIP, zero_delta=ZeroDelta.BETTER),
               dict(zero_delta=ZeroDelta.WORSE), dict(zero_delta=ZeroDelta.BETTER),
               dict(eq1_denominator=Eq1Denominator.ABS), dict(joint_update=JointUpdate.ALTERNATING)]
    for d in (Distance.BODY_X, Distance.NOMINAL):
        centre = base.replace(angle_unit=AngleUnit.RADIANS, distance=d)
        out += [centre.replace(**change) for change in singles]
    if integrator != EULER:
        out = [i for i in out if i.distance is not Distance.PATH_LENGTH]
    return list(dict.fromkeys(out))


def calibrate(interpretations: list[Interpretation], params: SLIPParams | None = None,
              grid: Grid | None = None, progress: bool = False, full: int = 0,
              integrator: str = DEFAULT_INTEGRATOR, first: FirstEpisodes | None = None) -> list[Score]:
    """Score every candidate; best first (smallest mean absolute error over the 15 rates).

    With ``full`` > 0 the best ``full`` candidates also get :func:`sweep_check`.
    """
    from tqdm import tqdm

    grid = Grid() if grid is None else grid
    first = matching_first(first, grid, params, integrator)
    params = first.params
    scores = [score(i, params, grid, first, first.integrator)
              for i in tqdm(interpretations, desc="calibrate", unit="reading", disable=None if progress else True)]
    scores = sorted(scores, key=lambda s: s.errors()["all"])
    for i in tqdm(range(min(full, len(scores))), desc="sweep checks", disable=None if progress and full else True):
        scores[i] = replace(scores[i], sweep=sweep_check(scores[i].interpretation, params, grid, first,
                                                         first.integrator))
    return scores
