"""Adapting attack angle and stiffness together (paper §3.4, Fig. 7, Table 3).

"we tested all combinations of our top 5 rules (i.e. 25 combinations)". The
25 pairs are run twice: for the top fives of our own sweeps, and for the
paper's Tables 1 and 2, so that Table 3 can be compared on both footings.
"""

from __future__ import annotations

import itertools
import time

import numpy as np

from ..model import paper
from ..model.grid import Grid
from ..model.integrators import DEFAULT_INTEGRATOR
from ..model.interpretation import Interpretation
from ..model.noise import Sensing
from ..model.params import SLIPParams
from ..model.rules import RuleSet, rules_array
from ..results.combine import Combination, CombineResult
from ..results.provenance import provenance
from ..simulation.engine import FirstEpisodes, RulePairs, matching_first, run_lifetimes


def run_combinations(angle_top: list[RuleSet], stiffness_top: list[RuleSet],
                     interpretation: Interpretation | None = None, params: SLIPParams | None = None,
                     grid: Grid | None = None, integrator: str = DEFAULT_INTEGRATOR,
                     first: FirstEpisodes | None = None, sensing: Sensing | None = None) -> CombineResult:
    """All pairs of ``angle_top`` × ``stiffness_top`` ("ours") and of the paper's Tables 1 × 2.

    ``first`` (the grid's first episodes, with their start states) is computed if not given;
    ``sensing`` is the learner's measurement noise, if any.
    """
    interp = Interpretation() if interpretation is None else interpretation
    params = SLIPParams() if params is None else params
    grid = Grid() if grid is None else grid
    t0 = time.perf_counter()
    first = matching_first(first, grid, params, integrator)
    sources = {"ours": (list(angle_top), list(stiffness_top)),
               "paper": ([r for r, _ in paper.TABLE1], [r for r, _ in paper.TABLE2])}
    combos, ends = [], []
    for source, (atop, stop) in sources.items():
        pairs = list(itertools.product(range(len(atop)), range(len(stop))))
        outcomes = run_lifetimes(RulePairs(rules_array([atop[i] for i, _ in pairs]),
                                           rules_array([stop[j] for _, j in pairs]), True, True),
                                 first, interp, sensing=sensing)
        ok = outcomes.successes
        for (i, j), n in zip(pairs, ok):
            combos.append(Combination(source, i + 1, j + 1, atop[i], stop[j], int(n), 100.0 * n / grid.size))
        ends.append(outcomes.end)
    return CombineResult(combos, np.concatenate(ends).astype(np.int8), grid, interp, params,
                         time.perf_counter() - t0,
                         provenance(params=params, grid=grid, interpretation=interp, integrator=first.integrator))


def combine_from_sweeps(angle_sweep, stiffness_sweep, first: FirstEpisodes | None = None,
                        sensing: Sensing | None = None) -> CombineResult:
    """Table 3 / Fig. 7 from the top five of two sweeps, with their interpretation, constants and grid."""
    return run_combinations([r for r, _ in angle_sweep.top(5)], [r for r, _ in stiffness_sweep.top(5)],
                            angle_sweep.interpretation, angle_sweep.params, angle_sweep.grid,
                            angle_sweep.integrator, first, sensing)
