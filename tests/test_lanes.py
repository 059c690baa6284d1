"""The SIMD-lane engine gives bit for bit the results of the scalar reference kernels."""

import numpy as np
import pytest
from helpers import run_pairs
from hypothesis import given, settings
from hypothesis import strategies as st
from test_learning import OPTION

from slipadapt import SLIPParams
from slipadapt.errors import InputError
from slipadapt.kernels import learning
from slipadapt.kernels.descent import descent_table
from slipadapt.kernels.euler import _step, euler_episode
from slipadapt.kernels.lanes import (
    LANES,
    N_STATE,
    S_FELL,
    S_RUN,
    S_STEPS,
    S_VX,
    S_VY,
    S_X,
    S_Y,
    S_YTD,
    advance,
    finish_episode,
    fly,
    fly_all,
    fly_pair,
    lanes_batch,
    skip_descent,
    start_episode,
)
from slipadapt.kernels.layout import N_LIFE, N_OUT, O_PATH, P_DT, P_GRAVITY, P_REST_LENGTH
from slipadapt.kernels.learning import CACHE_ROWS, TASKS, first_distances, lifetime_batch
from slipadapt.model.grid import Grid
from slipadapt.model.interpretation import DEFAULT, PAPER_LITERAL, Distance, Interpretation, SuccessCriterion
from slipadapt.model.rules import all_rule_sets, rules_array
from slipadapt.simulation.engine import ENGINES, FirstEpisodes

RULES = rules_array(all_rule_sets())


def lane_episodes(alphas, ks, params, descent=False, flights=False):
    """Run one episode per lane as lane_task does: start_episode, skip_descent if ``descent``,
    bursts of advance with (if ``flights``) fly_all after each, finish_episode."""
    p = params.as_array()
    S = np.zeros((N_STATE, len(alphas)))
    table = descent_table(p, params.n_steps)
    for j, (a, k) in enumerate(zip(alphas, ks)):
        start_episode(S, j, a, k, p)
        if descent:
            skip_descent(S, j, *table, params.n_steps)
    while (S[S_RUN] > 0).any():
        advance(S, 7, p[P_REST_LENGTH], p[P_GRAVITY], p[P_DT], float(params.n_steps))
        if flights:
            fly_all(S, np.ones(len(alphas), np.bool_), p[P_GRAVITY], p[P_DT], float(params.n_steps))
    recs = np.empty((len(alphas), N_OUT))
    status = [finish_episode(S, j, p[P_DT], recs[j]) for j in range(len(alphas))]
    return status, recs


@settings(max_examples=40, deadline=None)
@given(alphas=st.lists(st.floats(15.0, 89.0), min_size=1, max_size=20),
       k=st.floats(1000.0, 80000.0), duration=st.sampled_from([0.05, 0.5, 3.0, 10.0]),
       start=st.sampled_from([{}, {"vy0": 1.2}, {"vy0": -0.5, "y0": 0.6}, {"gravity": 1.62}]),
       descent=st.booleans(), flights=st.booleans())
def test_lane_episodes_match_the_scalar_kernel(alphas, k, duration, start, descent, flights):
    params = SLIPParams(duration=duration, **start)
    ks = [k * (1 + 0.1 * j) for j in range(len(alphas))]
    status, recs = lane_episodes(alphas, ks, params, descent, flights)
    for j, (a, kj) in enumerate(zip(alphas, ks)):
        ref = np.empty(N_OUT)
        assert status[j] == euler_episode(a, kj, params.as_array(), params.n_steps, ref)
        keep = np.arange(N_OUT) != O_PATH  # lanes do not track the path length
        np.testing.assert_array_equal(recs[j][keep], ref[keep])


def both_engines(angle_rules, stiffness_rules, adapt_angle, adapt_stiffness, grid, interp, params, rows, tasks=None):
    first = FirstEpisodes.run(grid, params)
    learner = (angle_rules, stiffness_rules, adapt_angle, adapt_stiffness)
    first_d = first_distances(first.status, first.record, interp.as_array(), params.as_array())
    args = (first.alpha0, first.stiffness0, first.status, first_d, interp.as_array(), params.as_array(),
            params.n_steps)
    shape = (angle_rules.shape[0], grid.size)
    s1, o1 = np.empty(shape, np.int64), np.empty(shape + (N_LIFE,))
    s2, o2 = np.empty(shape, np.int64), np.empty(shape + (N_LIFE,))
    lifetime_batch(learner, 0, *args, s1, o1, cache_rows=rows)
    with pytest.MonkeyPatch.context() as mp:
        if tasks is not None:  # few tasks: lanes fill up and take starts from the queue even on small grids
            mp.setattr(learning, "TASKS", tasks)
        stats = lanes_batch(learner, *args, s2, o2, cache_rows=rows)
    # every episode after the stored first one was either simulated or served by the memo
    assert stats["simulated_episodes"] + stats["memo_episodes"] == o2[:, :, 0].sum() - o2[:, :, 0].size
    assert stats["simulated_steps"] >= stats["simulated_episodes"]
    assert 0 <= stats["descent_steps"] <= stats["simulated_steps"]
    return (s1, o1), (s2, o2), stats


@settings(max_examples=25, deadline=None)
@given(opt=OPTION, n_alpha=st.integers(1, 12), n_stiffness=st.integers(1, 8),
       picks=st.lists(st.integers(0, 799), min_size=1, max_size=5),
       adapt=st.sampled_from([(True, False), (False, True), (True, True)]),
       rows=st.sampled_from([0, 1, 5, CACHE_ROWS]), tasks=st.sampled_from([1, 2, TASKS]))
def test_lanes_match_the_scalar_batch(opt, n_alpha, n_stiffness, picks, adapt, rows, tasks):
    opt = dict(opt, distance=Distance.NOMINAL if opt["distance"] is Distance.PATH_LENGTH else opt["distance"])
    interp = Interpretation(max_episodes=12, **opt)
    grid = Grid(alpha_min=30.0, alpha_max=85.0, n_alpha=n_alpha, stiffness_min=5000.0, n_stiffness=n_stiffness)
    picks = np.array(picks)
    ref, got, _ = both_engines(RULES[picks], RULES[picks[::-1]], *adapt, grid, interp, SLIPParams(duration=2.0),
                               rows, tasks)
    np.testing.assert_array_equal(got[0], ref[0])
    np.testing.assert_array_equal(got[1], ref[1])


@pytest.mark.parametrize("interp", [DEFAULT, PAPER_LITERAL], ids=["default", "literal"])
def test_lanes_match_with_full_queues_and_drain(interp):
    # more starts than TASKS × LANES, so lanes take new starts from the queue
    grid = Grid(n_alpha=20, n_stiffness=15)
    assert grid.size > TASKS * LANES
    picks = np.array([3, 150, 420, 611, 799])
    ref, got, stats = both_engines(RULES[picks], RULES[picks[::-1]], True, True, grid, interp,
                                   SLIPParams(duration=3.0), CACHE_ROWS)
    assert stats["simulated_episodes"] > 0
    if interp is DEFAULT:  # its radian-sized steps revisit (α, k): the lanes' memos serve those
        assert stats["memo_episodes"] > 0
    np.testing.assert_array_equal(got[0], ref[0])
    np.testing.assert_array_equal(got[1], ref[1])
    assert len(np.unique(ref[0])) > 1  # the case is not trivially all one outcome
    assert stats["descent_steps"] > 0
    # each start's work is fixed by its own memo, so the counts do not depend on how starts are dealt out
    # (how many steps the shared descent supplies does: episodes drained to the scalar kernel do not use it)
    _, again, stats_one_task = both_engines(RULES[picks], RULES[picks[::-1]], True, True, grid, interp,
                                            SLIPParams(duration=3.0), CACHE_ROWS, tasks=1)
    np.testing.assert_array_equal(again[1], ref[1])
    memo_work = [name for name in stats if name != "descent_steps"]
    assert [stats_one_task[n] for n in memo_work] == [stats[n] for n in memo_work]


@pytest.mark.parametrize("start", [{"vy0": 1.2}, {"vy0": -0.5, "y0": 0.6}, {"gravity": 1.62},
                                   {"y0": 2.0, "duration": 0.3}], ids=["rising", "low", "moon", "short"])
def test_lanes_match_from_other_start_states(start):
    # the shared descent differs: it rises first, starts below most touchdown heights, or (short) is
    # the whole episode; every episode of a lifetime runs (FINAL_STABLE), so the lanes simulate some
    grid = Grid(alpha_min=30.0, alpha_max=85.0, n_alpha=6, stiffness_min=5000.0, n_stiffness=4)
    picks = np.array([10, 250, 480, 700])
    params = SLIPParams(**dict({"duration": 2.0}, **start))
    interp = Interpretation(max_episodes=15, success=SuccessCriterion.FINAL_STABLE)
    ref, got, stats = both_engines(RULES[picks], RULES[picks[::-1]], True, True, grid, interp, params,
                                   CACHE_ROWS, tasks=1)
    np.testing.assert_array_equal(got[0], ref[0])
    np.testing.assert_array_equal(got[1], ref[1])
    assert stats["descent_steps"] > 0


def test_lanes_without_pairs_or_stored_first_episodes():
    grid = Grid(n_alpha=20, n_stiffness=15)
    params = SLIPParams(duration=1.0)
    first = FirstEpisodes.run(grid, params)
    status = np.full((0, grid.size), 7, np.int64)
    first_d = first.distances(DEFAULT)
    args = (first.alpha0, first.stiffness0, first.status, first_d, DEFAULT.as_array(), params.as_array(),
            params.n_steps)
    stats = lanes_batch((RULES[:0], RULES[:0], True, True), *args, status, np.empty((0, grid.size, N_LIFE)))
    assert stats["simulated_episodes"] == 0 and stats["memo_episodes"] == 0
    with pytest.raises(ValueError, match="stored first episode"):
        lanes_batch((RULES[:1], RULES[:1], True, True), first.alpha0, first.stiffness0, np.full(grid.size, -1),
                    first_d, DEFAULT.as_array(), params.as_array(), params.n_steps,
                    np.empty((1, grid.size), np.int64), np.empty((1, grid.size, N_LIFE)))


def test_run_pairs_engines_agree_and_path_length_uses_the_scalar_kernel():
    grid = Grid(n_alpha=5, n_stiffness=4)
    params = SLIPParams(duration=2.0)
    first = FirstEpisodes.run(grid, params)
    rules = RULES[::160]
    for interp in (DEFAULT, DEFAULT.replace(distance=Distance.PATH_LENGTH)):
        lanes = run_pairs(rules, rules, True, True, first, interp, engine="lanes")
        scalar = run_pairs(rules, rules, True, True, first, interp, engine="scalar")
        np.testing.assert_array_equal(lanes[0], scalar[0])
        np.testing.assert_array_equal(lanes[1], scalar[1])
    assert ENGINES == ("lanes", "scalar")
    with pytest.raises(InputError, match="engine must be one of"):
        run_pairs(rules, rules, True, True, first, DEFAULT, engine="gpu")


def reference_flight(x, y, vx, vy, y_td, steps, n_steps, params):
    """Flight by euler._step, step after step, up to the step that touches down or through the step
    that falls. Returns the state, whether the episode ended and whether it fell."""
    p = params.as_array()
    l0, g, dt = p[P_REST_LENGTH], p[P_GRAVITY], p[P_DT]
    fell = False
    while steps < n_steps:
        xn, yn, vxn, vyn, _, _, _, fell, touched = _step(x, y, vx, vy, False, np.nan, l0, l0, g, dt, 1.0, y_td, 0.5)
        if touched:
            break
        x, y, vx, vy, steps = xn, yn, vxn, vyn, steps + 1
        if fell:
            break
    return (x, y, vx, vy, float(steps)), fell or steps >= n_steps, fell


# y = vy = 0 makes a step land exactly on y = 0, which is not yet a fall
FLIGHT = st.tuples(st.floats(-1.0, 5.0), st.just(0.0) | st.floats(0.05, 2.0), st.floats(-3.0, 6.0),
                   st.just(0.0) | st.floats(-3.0, 4.0),
                   st.integers(0, 900), st.integers(0, 600), st.sampled_from([-1, 0, 1]))


def flight_lane(S, j, flight, params):
    """Put a flight into lane j with its touchdown height exactly on its path (or one ulp beside it)."""
    x, y, vx, vy, steps, on_path, nudge = flight
    p = params.as_array()
    dt, g = p[P_DT], p[P_GRAVITY]
    steps = min(steps, params.n_steps - 1)
    yi, vyi = y, vy
    for _ in range(on_path):  # the heights the flight passes through, as the Euler steps compute them
        yi, vyi = yi + dt * vyi, vyi + dt * -g
    y_td = yi if nudge == 0 else np.nextafter(yi, nudge * np.inf)
    S[:, j] = 0.0
    S[S_X, j], S[S_Y, j], S[S_VX, j], S[S_VY, j], S[S_STEPS, j] = x, y, vx, vy, float(steps)
    S[S_YTD, j], S[S_RUN, j] = y_td, 1.0
    return reference_flight(x, y, vx, vy, y_td, steps, params.n_steps, params)


@settings(max_examples=150, deadline=None)
@given(first=FLIGHT, second=FLIGHT, duration=st.sampled_from([0.3, 1.0]))
def test_fly_and_fly_pair_match_the_reference_step(first, second, duration):
    params = SLIPParams(duration=duration)
    p = params.as_array()
    S = np.zeros((N_STATE, 2))
    expected = [flight_lane(S, 0, first, params), flight_lane(S, 1, second, params)]
    alone = S.copy()
    fly_pair(S, 0, 1, p[P_GRAVITY], p[P_DT], float(params.n_steps))
    for j in range(2):
        fly(alone, j, p[P_GRAVITY], p[P_DT], float(params.n_steps))
    for S_ in (S, alone):
        for j, (state, ended, fell) in enumerate(expected):
            assert (S_[S_X, j], S_[S_Y, j], S_[S_VX, j], S_[S_VY, j], S_[S_STEPS, j]) == state
            assert (S_[S_RUN, j] == 0.0) == ended
            assert (S_[S_FELL, j] == 1.0) == fell
