"""Ground profiles, leg wear and load (issue 13): the kernels against tests/naive.py, bit for bit."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st
from naive import (
    naive_euler_episode,
    naive_ground_episode,
    naive_height,
    naive_lifetime,
    reference_ground_events,
)

from slipadapt.errors import InputError
from slipadapt.kernels.euler import euler_episode, euler_trajectory
from slipadapt.kernels.exact_ground import next_edge
from slipadapt.kernels.ground import ground_episode, ground_height, ground_trajectory
from slipadapt.kernels.layout import G_CELL0, G_CELLS, N_OUT, N_TRAJ, O_DISTANCE, O_FOOT_X, O_STEPS, T_X
from slipadapt.model.environment import FLAT, Environment, Ground
from slipadapt.model.grid import Grid
from slipadapt.model.interpretation import DEFAULT, PAPER_LITERAL, SuccessCriterion
from slipadapt.model.params import SLIPParams
from slipadapt.model.rules import RuleSet, all_rule_sets, rules_array
from slipadapt.simulation.engine import FirstEpisodes, RulePairs, run_lifetimes
from slipadapt.simulation.episode import run_episode
from slipadapt.simulation.lifetime import run_lifetime
from slipadapt.simulation.world import ground_rows, kernel_env

ANGLE = RuleSet.parse("Increase, Unfixed, Fixed, 0.67, 0.23")
STIFFNESS = RuleSet.parse("Increase, Fixed, Fixed, 0.89, 1.00")


def cells_of(params):
    grounds, _ = ground_rows(params, 1)
    return grounds[0, G_CELL0:G_CELL0 + int(grounds[0, G_CELLS])]


def record(ep):
    return (ep.fell, ep.distance, ep.steps, ep.touchdowns, ep.x, ep.y, ep.vx, ep.vy, ep.path,
            np.nan if ep.foot is None else ep.foot)


def kernel_record(status, out):
    return (status == 1, out[O_DISTANCE], int(out[O_STEPS]), int(out[3]), out[4], out[5], out[6], out[7], out[10],
            out[O_FOOT_X])


def same(a, b):
    return all((x == y) or (isinstance(x, float) and math.isnan(x) and math.isnan(y)) for x, y in zip(a, b))


grounds = st.one_of(
    st.builds(lambda x, h: Ground("step", step_x=x, step_height=h),
              st.floats(-1.0, 15.0), st.floats(-0.2, 0.2)),
    st.builds(lambda x, L, h: Ground("stairs", step_x=x, step_length=L, step_height=h),
              st.floats(-1.0, 10.0), st.floats(0.05, 3.0), st.floats(-0.1, 0.1)),
    st.builds(lambda s, L, seed: Ground("rough", roughness=s, segment=L, seed=seed),
              st.floats(0.0, 0.1), st.floats(0.05, 2.0), st.integers(0, 2**32 - 1)),
)


@settings(max_examples=200, deadline=None)
@given(ground=grounds, x=st.one_of(st.floats(-5.0, 200.0), st.sampled_from([0.0, -0.0, 1.0, 10.0, 1e9])))
def test_height_matches_reference(ground, x):
    params = SLIPParams(environment=Environment(ground))
    g, _ = ground_rows(params, 1)
    assert ground_height(g, 0, x) == naive_height(ground, cells_of(params), x)


@settings(max_examples=40, deadline=None)
@given(ground=grounds, alpha=st.floats(45.0, 85.0), k=st.floats(5000.0, 60000.0),
       y0=st.floats(0.9, 1.2), vx0=st.floats(3.0, 6.0))
def test_ground_episode_matches_reference(ground, alpha, k, y0, vx0):
    params = SLIPParams(duration=2.0, y0=y0, vx0=vx0, environment=Environment(ground))
    g, _ = ground_rows(params, 1)
    out = np.empty(N_OUT)
    status = ground_episode(alpha, k, params.as_array(), g, 0, params.n_steps, out)
    cells = cells_of(params)
    ref = naive_ground_episode(alpha, k, lambda x: naive_height(ground, cells, x), n_steps=params.n_steps,
                               y=y0, vx=vx0)
    assert same(kernel_record(status, out), record(ref))


@settings(max_examples=60, deadline=None)
@given(alpha=st.floats(20.0, 90.0), k=st.floats(2000.0, 60000.0), y0=st.floats(0.3, 1.5), vx0=st.floats(0.5, 8.0))
def test_flat_ground_kernel_is_the_flat_kernel(alpha, k, y0, vx0):
    # the ground kernel with h = 0 computes exactly the flat kernel's operations' results
    params = SLIPParams(duration=3.0, y0=y0, vx0=vx0)
    flat = np.zeros((1, G_CELL0))
    a, b = np.empty(N_OUT), np.empty(N_OUT)
    sa = euler_episode(alpha, k, params.as_array(), params.n_steps, a)
    sb = ground_episode(alpha, k, params.as_array(), flat, 0, params.n_steps, b)
    assert sa == sb
    np.testing.assert_array_equal(a, b)


def _touchdown_edges(alpha, k):
    """x of the foot at the flat episode's first touchdown, and of the tip one step before it."""
    params = SLIPParams(duration=2.0)
    traj = np.empty((params.n_steps + 1, N_TRAJ))
    rows = euler_trajectory(alpha, k, params.as_array(), params.n_steps, traj)
    i = int(np.argmax(traj[:rows, 5] == 1.0))  # first row in stance: the touchdown step's new state
    foot_dx = params.rest_length * math.cos(alpha * math.pi / 180.0)
    return traj[i, T_X] + foot_dx, traj[i - 1, T_X] + foot_dx


@pytest.mark.parametrize("alpha,k", [(68.0, 20000.0), (60.0, 12000.0), (80.0, 40000.0)])
@pytest.mark.parametrize("which", [0, 1])
@pytest.mark.parametrize("height", [0.04, -0.04, 0.0])
@pytest.mark.parametrize("kind", ["step", "stairs"])
def test_touchdown_exactly_at_a_step_edge(alpha, k, which, height, kind):
    edge = _touchdown_edges(alpha, k)[which]
    ground = (Ground("step", step_x=edge, step_height=height) if kind == "step"
              else Ground("stairs", step_x=edge, step_length=0.7, step_height=height))
    params = SLIPParams(duration=2.0, environment=Environment(ground))
    g, _ = ground_rows(params, 1)
    out = np.empty(N_OUT)
    status = ground_episode(alpha, k, params.as_array(), g, 0, params.n_steps, out)
    ref = naive_ground_episode(alpha, k, lambda x: naive_height(ground, [], x), n_steps=params.n_steps)
    assert same(kernel_record(status, out), record(ref))
    if which == 0 and height == 0.0:  # a step of height 0 is flat ground
        flat = naive_euler_episode(alpha, k, n_steps=params.n_steps)
        assert same(kernel_record(status, out), record(flat))


def test_step_up_at_the_foot_moves_the_foot_up():
    # the foot lands exactly on the edge: it stands at H, so the stance differs from flat ground's
    edge, _ = _touchdown_edges(68.0, 20000.0)
    flat = SLIPParams(duration=2.0)
    up = SLIPParams(duration=2.0, environment=Environment(Ground("step", step_x=edge, step_height=0.05)))
    a, b = np.empty(N_OUT), np.empty(N_OUT)
    euler_episode(68.0, 20000.0, flat.as_array(), flat.n_steps, a)
    g, _ = ground_rows(up, 1)
    ground_episode(68.0, 20000.0, up.as_array(), g, 0, up.n_steps, b)
    assert a[O_FOOT_X] != b[O_FOOT_X] or a[O_DISTANCE] != b[O_DISTANCE]


def test_trajectory_is_the_episode():
    params = SLIPParams(duration=3.0, environment=Environment(Ground("rough", roughness=0.02, segment=0.5)))
    g, _ = ground_rows(params, 1)
    out = np.empty(N_OUT)
    ground_episode(66.0, 18000.0, params.as_array(), g, 0, params.n_steps, out)
    traj = np.empty((params.n_steps + 1, N_TRAJ))
    rows = ground_trajectory(66.0, 18000.0, params.as_array(), g, 0, params.n_steps, traj)
    assert rows == out[O_STEPS] + 1
    assert traj[rows - 1, T_X] == out[O_DISTANCE]


def _world(params, max_episodes):
    """The naive lifetime's world(i): episode i's height function, stiffness factor and added mass."""
    env = params.environment
    rows, index = env.grounds(params.reach(), max_episodes), env.ground_index(max_episodes)

    def world(i):
        row = rows[int(index[i])]
        ground = FLAT if row[0] == 0.0 else env.ground
        cells = row[G_CELL0:G_CELL0 + int(row[G_CELLS])]
        added = env.load if env.load_after is not None and i >= env.load_after else 0.0
        return (lambda x: naive_height(ground, cells, x)), (1.0 - env.wear) ** i, added
    return world


environments = st.one_of(
    st.builds(lambda s, seed, per: Environment(Ground("rough", roughness=s, segment=0.5, seed=seed), per_episode=per),
              st.floats(0.0, 0.05), st.integers(0, 1000), st.booleans()),
    st.builds(lambda h, n: Environment(Ground("step", step_x=6.0, step_height=h), change_after=n),
              st.floats(-0.1, 0.1), st.integers(1, 8)),
    st.builds(lambda w, n, m: Environment(wear=w, load_after=n, load=m),
              st.floats(0.0, 0.1), st.integers(1, 8), st.floats(0.0, 40.0)),
    st.builds(lambda w: Environment(Ground("stairs", step_x=3.0, step_length=1.0, step_height=0.02), wear=w),
              st.floats(0.0, 0.05)),
)


@settings(max_examples=40, deadline=None)
@given(env=environments, alpha=st.floats(40.0, 85.0), k=st.floats(5000.0, 50000.0),
       literal=st.booleans(), which=st.sampled_from(["angle", "stiffness", "both"]), hold=st.booleans())
def test_lifetime_matches_reference(env, alpha, k, literal, which, hold):
    interp = (PAPER_LITERAL if literal else DEFAULT).replace(max_episodes=12)
    if hold:
        interp = interp.replace(success=SuccessCriterion.FINAL_STABLE)
    params = SLIPParams(duration=1.5, environment=env)
    a = ANGLE if which in ("angle", "both") else None
    s = STIFFNESS if which in ("stiffness", "both") else None
    res = run_lifetime(alpha, k, a, s, interp, params, hold_stable=hold)
    end, log = naive_lifetime(alpha, k, a, s, interp, params, world=_world(params, interp.max_episodes),
                              hold_stable=hold)
    assert res.end.label.lower() == end
    np.testing.assert_array_equal(res.log, np.array(log))


@pytest.mark.parametrize("hold", [False, True])
def test_batch_engine_matches_single_lifetimes(hold):
    # the memo per (ground, mass) must give what a lifetime without a memo gives, start by start
    grid = Grid(n_alpha=6, n_stiffness=5)
    interp = DEFAULT.replace(max_episodes=15)
    if hold:
        interp = interp.replace(success=SuccessCriterion.FINAL_STABLE)
    env = Environment(Ground("rough", roughness=0.02, segment=0.5, seed=7), per_episode=True, wear=0.01,
                      load_after=5, load=20.0)
    params = SLIPParams(duration=2.0, environment=env)
    rules = rules_array([all_rule_sets()[i] for i in (0, 77, 301, 555)])
    learner = RulePairs.one_parameter("angle", rules)
    first = FirstEpisodes.run(grid, params)
    got = run_lifetimes(learner, first, interp, logs=True, hold_stable=hold)
    for r, rule in enumerate([all_rule_sets()[i] for i in (0, 77, 301, 555)]):
        for s, (a0, k0) in enumerate(zip(*grid.pairs())):
            one = run_lifetime(a0, k0, rule, None, interp, params, hold_stable=hold)
            assert got.end[r, s] == int(one.end)
            assert got.episodes[r, s] == one.episodes
            assert got.distance[r, s] == one.distance
            np.testing.assert_array_equal(got.log[r, s, :one.episodes], one.log)
            assert np.isnan(got.log[r, s, one.episodes:]).all()


def test_an_environment_that_changes_nothing_gives_todays_results():
    # flat ground, W = 0 and a load of 0 kg run on the scalar engine with the environment's memos;
    # the paper's world runs on the lanes: the same bits
    grid = Grid(n_alpha=8, n_stiffness=8)
    interp = DEFAULT.replace(max_episodes=20)
    rules = rules_array(all_rule_sets()[::97])
    learner = RulePairs.one_parameter("stiffness", rules)
    paper = run_lifetimes(learner, FirstEpisodes.run(grid, SLIPParams(duration=2.0)), interp)
    idle = SLIPParams(duration=2.0, environment=Environment(wear=0.0, load_after=3, load=0.0))
    assert not idle.environment.is_default
    other = run_lifetimes(learner, FirstEpisodes.run(grid, idle), interp)
    for name in ("end", "episodes", "alpha", "stiffness", "distance"):
        np.testing.assert_array_equal(getattr(paper, name), getattr(other, name))


def test_default_environment_is_todays_params():
    assert SLIPParams().to_dict() == {"mass": 80.0, "rest_length": 1.0, "gravity": 9.81, "dt": 0.001,
                                      "duration": 10.0, "x0": 0.0, "y0": 1.0, "vx0": 5.0, "vy0": 0.0}
    np.testing.assert_array_equal(SLIPParams().as_array(), [80.0, 1.0, 9.81, 0.001, 10.0, 0.0, 1.0, 5.0, 0.0])
    env = Environment(Ground("rough", roughness=0.02, segment=0.5, seed=3), wear=0.01)
    params = SLIPParams(environment=env)
    assert SLIPParams(**params.to_dict()) == params


def test_memos_follow_ground_and_mass():
    params = SLIPParams(environment=Environment(Ground("step", step_x=5.0, step_height=0.05), change_after=4,
                                                load_after=6, load=10.0))
    _, ground_of, decay, memo_of, load_from, load = kernel_env(params, 10)
    assert ground_of.tolist() == [0] * 4 + [1] * 6
    assert memo_of.tolist() == [0] * 4 + [1, 1] + [2] * 4
    assert load_from == 6 and load == 10.0
    assert decay.tolist() == [1.0] * 10


def test_per_episode_ground_differs_by_episode_and_repeats_by_seed():
    env = Environment(Ground("rough", roughness=0.05, segment=0.5, seed=11), per_episode=True)
    a = env.grounds(50.0, 3)
    b = env.grounds(50.0, 3)
    assert all(np.array_equal(x, y) for x, y in zip(a, b))
    assert not np.array_equal(a[0], a[1])
    one = Environment(Ground("rough", roughness=0.05, segment=0.5, seed=11)).grounds(50.0, 3)
    assert len(one) == 1 and np.array_equal(one[0][G_CELL0:], np.random.default_rng(11).normal(0, 0.05, a[0].size
                                                                                                  - G_CELL0))


@pytest.mark.parametrize("make,match", [
    (lambda: Ground("rough", roughness=-0.01, segment=0.5), "roughness"),
    (lambda: Ground("rough", roughness=0.01, segment=0.0), "segment"),
    (lambda: Ground("rough", roughness=0.01), "--segment"),
    (lambda: Ground("step", step_x=1.0), "--step-height"),
    (lambda: Ground("stairs", step_x=1.0, step_height=0.1), "--step-length"),
    (lambda: Ground("flat", step_x=1.0), "--step-x"),
    (lambda: Ground("hills"), "ground must be one of"),
    (lambda: Environment(wear=1.0), "wear"),
    (lambda: Environment(wear=-0.1), "wear"),
    (lambda: Environment(load_after=3, load=-1.0), "load"),
    (lambda: Environment(load=5.0), "--load-after"),
    (lambda: Environment(per_episode=True), "--ground rough"),
    (lambda: Environment(change_after=3), "to change to"),
    (lambda: SLIPParams(environment=Environment(Ground("step", step_x=1.0, step_height=1.0))), "below the start"),
    (lambda: SLIPParams(environment=Environment(Ground("step", step_x=1.0, step_height=-1.5))), "below the start"),
    (lambda: kernel_env(SLIPParams(environment=Environment(load_after=100, load=1.0)), 100), "no episode after"),
])
def test_bad_environments_are_refused(make, match):
    with pytest.raises(InputError, match=match):
        make()


def test_exact_trajectory_over_ground_is_refused():
    params = SLIPParams(environment=Environment(Ground("step", step_x=5.0, step_height=0.05)))
    with pytest.raises(InputError, match="does not record trajectories"):
        run_episode(68.0, 20000.0, params, "exact", trajectory=True)


@pytest.mark.parametrize("height", [0.05, -0.05, 0.1, -0.1, 0.2])
@pytest.mark.parametrize("alpha,k", [(68.0, 20000.0), (60.0, 15000.0), (70.0, 30000.0), (75.0, 40000.0),
                                     (72.0, 25000.0)])
def test_exact_on_a_step_matches_solve_ivp(height, alpha, k):
    ground = Ground("step", step_x=10.0, step_height=height)
    params = SLIPParams(duration=4.0, environment=Environment(ground))
    res = run_episode(alpha, k, params, "exact")
    events = reference_ground_events(alpha, k, params, lambda x: naive_height(ground, [], x), params.duration)
    fell = bool(events) and events[-1][0] == "fall"
    assert (res.end.name == "FALL") == fell
    assert res.stance_phases == sum(e[0] == "touchdown" for e in events)
    if fell:
        assert res.distance == pytest.approx(events[-1][2], abs=1e-8)
        assert res.duration == pytest.approx(events[-1][1], abs=1e-8)


def test_exact_over_a_face_touches_down_on_the_step():
    # 68°, 20,000 N/m meets the face of a 5 cm step at x = 10 m with its tip while rising: it lands on the
    # step with a compressed leg, and runs on (the reference agrees, test above); on flat ground the same
    # stance would start from the ground
    ground = Ground("step", step_x=10.0, step_height=0.05)
    up = run_episode(68.0, 20000.0, SLIPParams(duration=4.0, environment=Environment(ground)), "exact")
    flat = run_episode(68.0, 20000.0, SLIPParams(duration=4.0), "exact")
    assert up.stable and up.distance != flat.distance


@settings(max_examples=40, deadline=None)
@given(alpha=st.floats(50.0, 80.0), k=st.floats(8000.0, 50000.0))
@example(alpha=50.0, k=8068.0)  # a fall in stance, which once took another root finder than the flat kernel's
def test_exact_ground_kernel_on_a_distant_step_is_the_flat_kernel(alpha, k):
    # a step beyond the episode's reach changes nothing: the flight's closed form and the stance are the
    # flat kernel's, operation for operation
    far = SLIPParams(duration=3.0, environment=Environment(Ground("step", step_x=1000.0, step_height=0.05)))
    a = run_episode(alpha, k, far, "exact")
    b = run_episode(alpha, k, SLIPParams(duration=3.0), "exact")
    assert (a.end, a.distance, a.stance_phases, a.steps) == (b.end, b.distance, b.stance_phases, b.steps)


@settings(max_examples=200, deadline=None)
@given(ground=grounds, x=st.floats(-5.0, 150.0), right=st.booleans())
def test_next_edge_is_beyond_and_the_ground_is_level_before_it(ground, x, right):
    params = SLIPParams(environment=Environment(ground))
    g, _ = ground_rows(params, 1)
    e = next_edge(g, 0, x, right)
    if right:
        assert e > x
    else:
        assert e < x
    if math.isfinite(e):
        a, b = (x, e) if right else (e, x)
        inside = np.linspace(a, b, 9)[1:-1]
        heights = {ground_height(g, 0, float(v)) for v in inside if a < v < b}
        assert len(heights) <= 1
    else:  # level from x on, in that direction
        sign = 1.0 if right else -1.0
        heights = {ground_height(g, 0, x + sign * d) for d in (1e-6, 0.3, 2.0, 17.0, 50.0)}
        assert len(heights) == 1


def test_exact_lifetimes_over_ground_match_single_lifetimes():
    grid = Grid(n_alpha=4, n_stiffness=4)
    interp = DEFAULT.replace(max_episodes=10)
    params = SLIPParams(duration=2.0, environment=Environment(Ground("step", step_x=6.0, step_height=0.05)))
    learner = RulePairs.of(ANGLE, None)
    got = run_lifetimes(learner, FirstEpisodes.run(grid, params, "exact"), interp)
    for s, (a0, k0) in enumerate(zip(*grid.pairs())):
        one = run_lifetime(a0, k0, ANGLE, None, interp, params, "exact")
        assert (got.end[0, s], got.episodes[0, s], got.distance[0, s]) == (int(one.end), one.episodes,
                                                                            one.distance)


@settings(max_examples=60, deadline=None)
@given(ground=grounds, alpha=st.floats(45.0, 85.0), k=st.floats(5000.0, 60000.0),
       y0=st.floats(0.9, 1.3), vx0=st.floats(3.0, 6.0))
def test_coasting_flights_change_no_bit(ground, alpha, k, y0, vx0):
    # without the path length the flights coast where they are proven clear of the ground: same record
    params = SLIPParams(duration=3.0, y0=y0, vx0=vx0, environment=Environment(ground))
    g, _ = ground_rows(params, 1)
    a, b = np.empty(N_OUT), np.empty(N_OUT)
    sa = ground_episode(alpha, k, params.as_array(), g, 0, params.n_steps, a, True)
    sb = ground_episode(alpha, k, params.as_array(), g, 0, params.n_steps, b, False)
    assert sa == sb
    assert np.isnan(b[10])
    np.testing.assert_array_equal(np.delete(a, 10), np.delete(b, 10))


TODAY = "1937cce68c1cbf91277800f8c22f2a5997c236a2395fe1c69be6686547c54698"
"""sha256 of the results below computed by the commit before the environment (912789e), 2026-12-17."""


@pytest.mark.parametrize("engine", ["lanes", "scalar"])
def test_flat_ground_without_wear_or_load_gives_the_results_of_before(engine):
    import hashlib

    h = hashlib.sha256()
    grid = Grid(n_alpha=10, n_stiffness=10)
    for integrator in ("euler", "exact"):
        first = FirstEpisodes.run(grid, SLIPParams(environment=Environment()), integrator)
        h.update(first.status.tobytes())
        h.update(first.record.tobytes())
        for interp in (DEFAULT, PAPER_LITERAL):
            for parameter in ("angle", "stiffness"):
                learner = RulePairs.one_parameter(parameter, rules_array(all_rule_sets()[::40]))
                out = run_lifetimes(learner, first, interp, engine=engine)
                for a in (out.end, out.episodes, out.alpha, out.stiffness, out.distance):
                    h.update(np.ascontiguousarray(a).tobytes())
    assert h.hexdigest() == TODAY
