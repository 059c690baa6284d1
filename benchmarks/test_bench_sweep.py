"""Issue 3 speed target: each 800-rule sweep over the 1600 starts in at most 120 s on 2 cores.

One round each (a sweep is long); the default interpretation, in memory (no store).
Run: ``pytest benchmarks/test_bench_sweep.py --benchmark-only -p no:cacheprovider -o addopts="" -s``.
"""

import numba
import numpy as np
import pytest

from slipadapt.batch import FirstEpisodes, run_pairs
from slipadapt.grid import Grid
from slipadapt.interpretation import DEFAULT, PAPER_LITERAL
from slipadapt.params import SLIPParams
from slipadapt.rules import all_rule_sets, rules_array


@pytest.mark.parametrize("reading", ["default", "literal"])
@pytest.mark.parametrize("parameter", ["angle", "stiffness"])
def test_sweep_800_rule_sets(benchmark, parameter, reading):
    interp = DEFAULT if reading == "default" else PAPER_LITERAL
    params = SLIPParams()
    first = FirstEpisodes.run(Grid(), params)
    rules = rules_array(all_rule_sets())
    zero = np.zeros_like(rules)
    angle = parameter == "angle"
    run_pairs(rules[:2], zero[:2], angle, not angle, first, interp, params)  # compile outside the timing
    status, out = benchmark.pedantic(
        run_pairs, args=(rules if angle else zero, zero if angle else rules, angle, not angle, first, interp, params),
        rounds=1, iterations=1)
    episodes = int(out[:, :, 0].sum())
    benchmark.extra_info.update(episodes=episodes, threads=numba.get_num_threads())
    print(f"\n{parameter} sweep ({reading} reading): {benchmark.stats.stats.min:.1f} s, "
          f"{episodes:.3e} episodes in the lifetimes (target <= 120 s)")
