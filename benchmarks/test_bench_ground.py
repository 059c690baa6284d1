"""Issue 13 speed target: an 800-rule sweep on rough ground (one ground seed) in under 3 minutes on 2
cores with Euler, for both parameters, the default reading and σ = 2 and 5 cm on 0.5 m segments.

Rough ground runs on the scalar engine (the lanes integrate flat ground only); the same sweep on flat
ground with the scalar engine is timed beside it, in the same run, for comparison.
Run: ``pytest benchmarks/test_bench_ground.py --benchmark-only -p no:cacheprovider -o addopts="" -s``.
"""

import numba
import pytest

from slipadapt.model.environment import Environment, Ground
from slipadapt.model.grid import Grid
from slipadapt.model.interpretation import DEFAULT
from slipadapt.model.params import SLIPParams
from slipadapt.model.rules import all_rule_sets, rules_array
from slipadapt.simulation.engine import FirstEpisodes, RulePairs, run_lifetimes


@pytest.mark.parametrize("ground", ["flat", "rough-2cm", "rough-5cm"])
@pytest.mark.parametrize("parameter", ["angle", "stiffness"])
def test_sweep_800_rule_sets_on_rough_ground(benchmark, parameter, ground):
    env = (Environment() if ground == "flat" else
           Environment(Ground("rough", roughness=float(ground[6:-2]) / 100.0, segment=0.5, seed=0)))
    first = FirstEpisodes.run(Grid(), SLIPParams(environment=env))
    learner = RulePairs.one_parameter(parameter, rules_array(all_rule_sets()))
    small = RulePairs.one_parameter(parameter, rules_array(all_rule_sets()[:2]))
    run_lifetimes(small, first, DEFAULT, engine="scalar")  # compile outside the timing
    outcomes = benchmark.pedantic(run_lifetimes, args=(learner, first, DEFAULT), kwargs={"engine": "scalar"},
                                  rounds=1, iterations=1)
    t = benchmark.stats.stats.min
    best = float(outcomes.successes.max()) / 16.0
    benchmark.extra_info.update(seconds=t, best_rate=best)
    print(f"\n{parameter} sweep on {ground} ground (default reading, scalar engine, {numba.get_num_threads()} "
          f"threads): {t:.1f} s, best rule set {best:.2f}% (target: < 180 s)")
