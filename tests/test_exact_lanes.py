"""The exact integrator's lane engine gives bit for bit the results of the scalar exact kernel."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_learning import OPTION

from slipadapt.kernels import exact_lanes as xl
from slipadapt.kernels import learning
from slipadapt.kernels.exact import exact_record
from slipadapt.kernels.layout import N_OUT, P_DURATION, P_GRAVITY, P_REST_LENGTH
from slipadapt.kernels.learning import CACHE_ROWS, TASKS
from slipadapt.model.grid import Grid
from slipadapt.model.interpretation import DEFAULT, PAPER_LITERAL, Distance, Interpretation
from slipadapt.model.params import SLIPParams
from slipadapt.model.rules import all_rule_sets, rules_array
from slipadapt.simulation.engine import FirstEpisodes, RulePairs, run_lifetimes

RULES = rules_array(all_rule_sets())
FIELDS = ("end", "episodes", "alpha", "stiffness", "distance")


def lane_episodes(alphas, ks, params):
    """Exact episodes through the lanes' state machine and batched stages, as exact_lane_task runs them."""
    p = params.as_array()
    (E, X0, H, FOOT, W, KS, OUT), acc = xl.new_lanes()
    n = len(alphas)
    assert n <= xl.LANES
    busy = np.zeros(xl.LANES, np.bool_)
    for j in range(n):
        xl.begin(E, X0, H, FOOT, W, KS, j, alphas[j], ks[j], p)
        busy[j] = E[j, xl.E_PHASE] != xl.PH_DONE
    l0, g, t_end = p[P_REST_LENGTH], p[P_GRAVITY], p[P_DURATION]
    while busy.any():
        xl.evaluate(X0, H, FOOT, W, KS, acc, OUT, l0, g)
        for j in np.flatnonzero(busy):
            xl.resume(E, X0, H, FOOT, W, KS, OUT, j, l0, g, t_end)
            busy[j] = E[j, xl.E_PHASE] != xl.PH_DONE
    recs = np.empty((n, N_OUT))
    return [xl.finish(E, X0, H, FOOT, j, recs[j]) for j in range(n)], recs


@settings(max_examples=40, deadline=None)
@given(alphas=st.lists(st.floats(10.0, 95.0), min_size=1, max_size=16), k=st.floats(800.0, 90000.0),
       duration=st.sampled_from([0.05, 0.5, 3.0, 10.0]),
       start=st.sampled_from([{}, {"vy0": 1.2}, {"vy0": -0.5, "y0": 0.6}, {"gravity": 1.62}, {"vx0": -2.0},
                              {"y0": 0.0}, {"vx0": 0.0, "y0": 0.95}]))
def test_lane_episodes_match_the_scalar_exact_kernel(alphas, k, duration, start):
    params = SLIPParams(duration=duration, **start)
    ks = [k * (1 + 0.15 * j) for j in range(len(alphas))]
    status, recs = lane_episodes(alphas, ks, params)
    for j, (a, kj) in enumerate(zip(alphas, ks)):
        ref = np.empty(N_OUT)
        assert status[j] == exact_record(a, kj, params.as_array(), ref)
        np.testing.assert_array_equal(recs[j], ref)


def test_lane_episodes_on_the_grid_include_falls_in_stance_and_zero_length_stances():
    a, k = Grid(n_alpha=16, n_stiffness=16).pairs()
    params = SLIPParams(duration=4.0)
    for lo in range(0, a.size, 16):
        status, recs = lane_episodes(a[lo:lo + 16], k[lo:lo + 16], params)
        for j in range(len(status)):
            ref = np.empty(N_OUT)
            assert status[j] == exact_record(a[lo + j], k[lo + j], params.as_array(), ref)
            np.testing.assert_array_equal(recs[j], ref)


def both(learner, grid, interp, params, rows=CACHE_ROWS, tasks=None):
    first = FirstEpisodes.run(grid, params, "exact")
    ref = run_lifetimes(learner, first, interp, engine="scalar", cache_rows=rows)
    with pytest.MonkeyPatch.context() as mp:
        if tasks is not None:
            mp.setattr(learning, "TASKS", tasks)
        got = run_lifetimes(learner, first, interp, engine="lanes", cache_rows=rows)
    for name in FIELDS:
        np.testing.assert_array_equal(getattr(got, name), getattr(ref, name), err_msg=name)
    stats = got.stats
    assert stats["simulated_episodes"] + stats["memo_episodes"] == got.episodes.sum() - got.episodes.size
    return got


@settings(max_examples=15, deadline=None)
@given(opt=OPTION, n_alpha=st.integers(1, 10), n_stiffness=st.integers(1, 6),
       picks=st.lists(st.integers(0, 799), min_size=1, max_size=4),
       adapt=st.sampled_from([(True, False), (False, True), (True, True)]),
       rows=st.sampled_from([0, 5, CACHE_ROWS]), tasks=st.sampled_from([1, 2, TASKS]))
def test_exact_lanes_match_the_scalar_batch(opt, n_alpha, n_stiffness, picks, adapt, rows, tasks):
    opt = dict(opt, distance=Distance.NOMINAL if opt["distance"] is Distance.PATH_LENGTH else opt["distance"])
    interp = Interpretation(max_episodes=10, **opt)
    grid = Grid(alpha_min=30.0, alpha_max=85.0, n_alpha=n_alpha, stiffness_min=5000.0, n_stiffness=n_stiffness)
    picks = np.array(picks)
    both(RulePairs(RULES[picks], RULES[picks[::-1]], *adapt), grid, interp, SLIPParams(duration=2.0), rows, tasks)


@pytest.mark.parametrize("interp", [DEFAULT, PAPER_LITERAL], ids=["default", "literal"])
def test_exact_lanes_match_with_full_queues_and_drain(interp):
    grid = Grid(n_alpha=20, n_stiffness=15)
    assert grid.size > TASKS * xl.LANES
    got = both(RulePairs.one_parameter("angle", RULES[::97]), grid, interp, SLIPParams(duration=3.0))
    assert got.stats["simulated_episodes"] > 0 and len(np.unique(got.end)) > 1
