"""Issue 3 and 4 speed targets: each 800-rule sweep over the 1600 starts in at most
120 s (issue 3) and 45 s (issue 4) on 2 cores, and Euler steps per second on the
real mix of a sweep (issue 4: at least 1e9 over both cores).

One round each (a sweep is long), in memory (no store), for both engines of
:func:`slipadapt.simulation.engine.run_lifetimes`. For the lane engine the kernel's own count
of the work gives three rates: Euler steps of the simulated episodes per
second; of those, the steps integrated one by one, in lanes or the drain (the rest come
from the shared apex descent, computed once per batch); and the "effective"
rate that also counts the episodes the memo served (the steps a simulator
without the memo would have run).
Run: ``pytest benchmarks/test_bench_sweep.py --benchmark-only -p no:cacheprovider -o addopts="" -s``.
"""

import numba
import numpy as np
import pytest

from slipadapt.kernels.lanes import lanes_batch
from slipadapt.kernels.layout import N_LIFE
from slipadapt.model.grid import Grid
from slipadapt.model.interpretation import DEFAULT, PAPER_LITERAL
from slipadapt.model.params import SLIPParams
from slipadapt.model.rules import all_rule_sets, rules_array
from slipadapt.simulation.engine import FirstEpisodes, RulePairs, run_lifetimes


def _lanes(ar, sr, angle, first, interp, params):
    n = ar.shape[0]
    status, out = np.empty((n, first.alpha0.size), np.int64), np.empty((n, first.alpha0.size, N_LIFE))
    stats = lanes_batch((ar, sr, angle, not angle), first.alpha0, first.stiffness0, first.status,
                        first.distances(interp), interp.as_array(), params.as_array(), params.n_steps, status, out)
    return stats


@pytest.mark.parametrize("engine", ["lanes", "scalar"])
@pytest.mark.parametrize("reading", ["default", "literal"])
@pytest.mark.parametrize("parameter", ["angle", "stiffness"])
def test_sweep_800_rule_sets(benchmark, parameter, reading, engine):
    interp = DEFAULT if reading == "default" else PAPER_LITERAL
    params = SLIPParams()
    first = FirstEpisodes.run(Grid(), params)
    rules = rules_array(all_rule_sets())
    zero = np.zeros_like(rules)
    angle = parameter == "angle"
    ar, sr = (rules, zero) if angle else (zero, rules)
    line = f"\n{parameter} sweep ({reading} reading, {engine} engine, {numba.get_num_threads()} threads): "
    if engine == "lanes":
        _lanes(ar[:2], sr[:2], angle, first, interp, params)  # compile outside the timing
        stats = benchmark.pedantic(_lanes, args=(ar, sr, angle, first, interp, params), rounds=1, iterations=1)
        t = benchmark.stats.stats.min
        simulated, effective = stats["simulated_steps"] / t, (stats["simulated_steps"] + stats["memo_steps"]) / t
        integrated = (stats["simulated_steps"] - stats["descent_steps"]) / t
        benchmark.extra_info.update(stats, simulated_steps_per_s=simulated, integrated_steps_per_s=integrated,
                                    effective_steps_per_s=effective)
        line += (f"{t:.1f} s; {stats['simulated_episodes']:.3e} episodes simulated ({simulated:.2e} steps/s, "
                 f"{integrated:.2e} integrated one by one), {stats['memo_episodes']:.3e} from the memo "
                 f"(effective {effective:.2e} steps/s)")
    else:
        run_lifetimes(RulePairs(ar[:2], sr[:2], angle, not angle), first, interp, engine="scalar")
        benchmark.pedantic(run_lifetimes, args=(RulePairs(ar, sr, angle, not angle), first, interp),
                           kwargs={"engine": "scalar"}, rounds=1, iterations=1)
        line += f"{benchmark.stats.stats.min:.1f} s"
    print(line + " (targets: <= 120 s, issue 4 <= 45 s)")


@pytest.mark.parametrize("reading", ["default", "literal"])
@pytest.mark.parametrize("parameter", ["angle", "stiffness"])
def test_sweep_800_rule_sets_exact(benchmark, parameter, reading):
    """Issue 5: each 800-rule sweep under the continuous-time integrator, in at most 120 s on 2 cores."""
    interp = DEFAULT if reading == "default" else PAPER_LITERAL
    first = FirstEpisodes.run(Grid(), SLIPParams(), "exact")
    learner = RulePairs.one_parameter(parameter, rules_array(all_rule_sets()))
    small = RulePairs.one_parameter(parameter, rules_array(all_rule_sets()[:2]))
    run_lifetimes(small, first, interp)  # compile outside the timing
    outcomes = benchmark.pedantic(run_lifetimes, args=(learner, first, interp), rounds=1, iterations=1)
    t = benchmark.stats.stats.min
    best = float(outcomes.successes.max()) / 16.0
    benchmark.extra_info.update(seconds=t, best_rate=best)
    print(f"\n{parameter} sweep, exact ({reading} reading, {numba.get_num_threads()} threads): {t:.1f} s, "
          f"best rule set {best:.2f}% (target <= 120 s)")
