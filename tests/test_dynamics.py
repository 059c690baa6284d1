"""Issue 15: the apex return map, its periodic gaits and their stability, gait maps, the overlay on Fig. 3
and viability, against independent references (tests/naive.py) and the episode kernels."""

import math

import numpy as np
import pytest
from hypothesis import assume, example, given, settings
from hypothesis import strategies as st
from naive import naive_stride, naive_viability_kernel

from slipadapt.errors import InputError
from slipadapt.experiments import gaits
from slipadapt.experiments.gaits import REASONS, gait_map, overlay
from slipadapt.experiments.returnmap import TARGET_TOL, orbits, return_map
from slipadapt.experiments.viability import viability
from slipadapt.kernels.euler import euler_trajectory
from slipadapt.kernels.exact import exact_episode
from slipadapt.kernels.layout import N_OUT, T_PHASE, T_Y
from slipadapt.model.grid import Grid
from slipadapt.model.params import SLIPParams
from slipadapt.model.status import StrideEnd
from slipadapt.results.gaits import load_gaits, save_gaits
from slipadapt.results.viability import load_viability, save_viability
from slipadapt.simulation.engine import FirstEpisodes
from slipadapt.simulation.episode import run_episode
from slipadapt.simulation.stride import apex_range, paper_energy, strides

P = SLIPParams()
E = paper_energy(P)
Y_MAX = E / (P.mass * P.gravity)


def _height(alpha, u):
    y_td = math.sin(math.radians(alpha))
    return y_td + (Y_MAX - y_td) * u


def test_the_paper_energy_and_the_domain():
    assert E == pytest.approx(80 * (9.81 * 1.0 + 12.5))
    lo, hi = apex_range(68.0, E, P)
    assert lo == pytest.approx(math.sin(math.radians(68))) and hi == pytest.approx(Y_MAX)
    with pytest.raises(InputError, match="too low to reach touchdown"):
        apex_range(68.0, 500.0, P)


@settings(max_examples=60, deadline=None)
@given(alpha=st.floats(20.0, 90.0), k=st.floats(2000.0, 60000.0), u=st.floats(0.001, 0.999))
@example(alpha=68.0, k=20000.0, u=(1.0 - math.sin(math.radians(68))) / (Y_MAX - math.sin(math.radians(68))))
def test_exact_stride_matches_an_independent_solve_ivp_stride(alpha, k, u):
    y = _height(alpha, u)
    ref = naive_stride(alpha, k, y, E)
    # a lift-off within 1e-7 m/s of vy = 0 or vx = 0 may fall either side in either solver
    if ref.end in ("apex", "liftoff_down", "backwards") and min(abs(ref.liftoff_vx), abs(ref.liftoff_vy)) < 1e-7:
        return
    got = strides(alpha, k, y, E)
    assert StrideEnd(int(got.end)).label == ref.end
    if ref.end == "apex":
        assert abs(float(got.next_height) - ref.next_height) <= 1e-9
        assert abs(float(got.next_speed) - ref.next_speed) <= 1e-9
        assert abs(float(got.time) - ref.time) <= 1e-9
        # the next apex carries the same energy
        assert abs(0.5 * P.mass * float(got.next_speed) ** 2 + P.mass * P.gravity * float(got.next_height) - E) \
            <= 1e-9 * E
    elif ref.end == "fall":
        assert abs(float(got.time) - ref.time) <= 1e-8


@settings(max_examples=60, deadline=None)
@given(alpha=st.floats(20.0, 90.0), k=st.floats(2000.0, 60000.0), u=st.floats(0.001, 0.999))
def test_the_variational_slope_matches_a_centred_difference(alpha, k, u):
    y = _height(alpha, u)
    # P grows like sqrt(y − l0·sin α) just above touchdown: a step relative to that distance, and to the
    # distance from the highest apex; Richardson's extrapolation of two centred differences (error ~h⁴)
    h = min(1e-5, 1e-4 * (y - math.sin(math.radians(alpha))), 1e-4 * (Y_MAX - y))
    run = strides(alpha, k, np.array([y - h, y - h / 2, y, y + h / 2, y + h]), E)
    assume((run.end == 0).all())
    wide = (run.next_height[4] - run.next_height[0]) / (2 * h)
    narrow = (run.next_height[3] - run.next_height[1]) / h
    fd = (4 * narrow - wide) / 3
    assert abs(run.slope[2] - fd) <= 1e-6 * max(1.0, abs(run.slope[2]))


def test_the_stride_is_the_exact_episodes_first_stride():
    """From the paper's start (an apex) the stride reaches the apex the exact episode reaches after its first
    lift-off, and its lift-off state is the episode's to the last bit."""
    for alpha, k in ((68.0, 20000.0), (55.0, 9000.0), (75.0, 45000.0)):
        run = exact_episode(alpha, k, P.as_array(), np.empty(N_OUT))
        kind, t, x, y, vx, vy = next(e for e in run.events if e[0] == "liftoff")
        s = strides(alpha, k, P.y0, E)
        assert int(s.end) == StrideEnd.APEX
        assert float(s.next_height) == y + 0.5 * vy * (vy / P.gravity)
        assert float(s.next_speed) == vx
        assert float(s.time) == pytest.approx(t + vy / P.gravity, abs=1e-12)


def test_the_euler_stride_is_the_euler_episodes_first_stride():
    """Euler's stride reaches the highest sample of the Euler episode's second flight, bit for bit."""
    for alpha, k in ((68.0, 20000.0), (60.0, 12000.0)):
        traj = np.empty((P.n_steps + 1, 6))
        rows = euler_trajectory(alpha, k, P.as_array(), P.n_steps, traj)
        phase, ys = traj[:rows, T_PHASE], traj[:rows, T_Y]
        lift = np.nonzero(np.diff(phase) < 0)[0][0] + 1
        second_touch = lift + np.nonzero(np.diff(phase[lift:]) > 0)[0][0]
        s = strides(alpha, k, P.y0, E, integrator="euler")
        assert float(s.next_height) == ys[lift:second_touch + 1].max()


def test_failures_carry_their_reason():
    below = strides(68.0, 20000.0, 0.9, E)
    assert int(below.end) == StrideEnd.NO_TOUCHDOWN and math.isnan(float(below.next_height))
    assert float(below.time) == pytest.approx(math.sqrt(2 * 0.9 / 9.81))
    assert int(strides(68.0, 20000.0, 2.1, E).end) == StrideEnd.BACKWARDS
    assert int(strides(30.0, 3000.0, 1.0, E).end) == StrideEnd.FALL
    ends = {StrideEnd(int(c)) for c in return_map(85.0, 50000.0, 200).ends}
    assert StrideEnd.LIFTOFF_DOWN in ends


@pytest.mark.parametrize("alpha, k", [(68.0, 20000.0), (60.0, 12000.0), (74.0, 40000.0), (50.0, 6000.0)])
def test_fixed_points_are_fixed_and_their_slopes_check_out(alpha, k):
    rmap = return_map(alpha, k, 1000)
    assert rmap.fixed_points
    for f in rmap.fixed_points:
        assert f.residual <= 1e-10
        assert abs(float(strides(alpha, k, f.apex_height, E).next_height) - f.apex_height) <= 1e-10
        h = 1e-6
        pm = strides(alpha, k, np.array([f.apex_height - h, f.apex_height + h]), E).next_height
        assert abs((pm[1] - pm[0]) / (2 * h) - f.slope) <= 1e-6 * max(1.0, abs(f.slope))


def test_the_gait_at_68_degrees_and_20000():
    rmap = return_map(68.0, 20000.0, 1000)
    stable = rmap.stable_points
    assert len(stable) == 1 and len(rmap.fixed_points) == 2
    y_star = stable[0].apex_height
    assert 0.93 < y_star < 0.95 and abs(stable[0].slope) < 1.0
    unstable = [f for f in rmap.fixed_points if not f.stable][0]
    assert unstable.apex_height > 1.0 > y_star and unstable.slope > 1.0
    # the paper's start converges to it, as its 10-s episode stays up
    o = orbits(68.0, 20000.0, 1.0, E, P, target=y_star)
    assert o.converged[0] and o.strides[0] < 30
    gm = gait_map(Grid(68.0, 68.0, 1, 20000.0, 20000.0, 1), samples=200)
    assert gm.stable_height[0, 0] == pytest.approx(y_star, abs=1e-12) and gm.start_in_basin[0, 0]
    # for this monotone map the basin runs from the touchdown height up to the unstable gait
    assert gm.basin[0, 0] == pytest.approx(unstable.apex_height - rmap.touchdown_height, abs=0.01)


def test_the_basin_is_what_the_orbits_reach():
    g = Grid(60.0, 72.0, 3, 12000.0, 30000.0, 3)
    gm = gait_map(g, samples=50)
    for i, a in enumerate(g.alpha_deg):
        for j, k in enumerate(g.stiffness):
            if not gm.has_stable[i, j]:
                assert gm.basin[i, j] == 0 and not gm.start_in_basin[i, j]
                continue
            lo, hi = apex_range(a, E, P)
            u = np.sqrt(hi - lo) * (np.arange(50) + 0.5) / 50
            starts = lo + u * u
            o = orbits(a, k, starts, E, P, target=gm.stable_height[i, j])
            edges = lo + (np.sqrt(hi - lo) * np.arange(51) / 50) ** 2
            assert gm.basin[i, j] == pytest.approx(np.diff(edges)[o.converged].sum())
            assert np.all(np.abs(o.height[o.converged] - gm.stable_height[i, j]) <= TARGET_TOL)


@pytest.fixture(scope="module")
def paper_overlay():
    grid = Grid()
    gm = gait_map(grid)
    maps = {name: FirstEpisodes.run(grid, P, name).baseline() for name in ("euler", "exact")}
    return gm, maps, overlay(gm, maps)


def test_inside_the_basin_the_10s_simulation_agrees(paper_overlay):
    """Wherever the start lies in a stable gait's basin, its 10-s episode is stable, under both integrators
    but for Euler's drift; and the counts are pinned."""
    gm, maps, ov = paper_overlay
    assert not np.any(gm.start_in_basin & ~maps["exact"].stable)
    exact, euler = ov["integrators"]["exact"], ov["integrators"]["euler"]
    assert exact["counts"][gaits.UNEXPLAINED] == 0 and euler["counts"][gaits.UNEXPLAINED] == 0
    assert (exact["stable_10s"], exact["stable_gait"], exact["start_in_basin"]) == (58, 49, 48)
    assert [exact["counts"][r] for r in REASONS] == [48, 0, 1541, 1, 7, 3, 0, 0, 0, 0]
    assert [euler["counts"][r] for r in REASONS] == [47, 0, 1538, 1, 7, 3, 0, 0, 4, 0]
    # the late falls come after the episode's end, the lost apexes before it
    code = np.array(exact["code"]).ravel()
    fail_t = np.array(ov["orbit"]["failure_time"]).ravel()
    assert np.all(fail_t[code == REASONS.index(gaits.LATE_FALL)] > P.duration)
    assert np.all(fail_t[code == REASONS.index(gaits.NO_APEX)] <= P.duration)
    # Euler's drift cells: Euler changes its energy by percent there, the exact model by ~1e-11
    drift = np.nonzero(np.array(euler["code"]).ravel() == REASONS.index(gaits.EULER_DRIFT))[0]
    a, k = Grid().pairs()
    assert all(abs(e) > 0.01 for e in euler["energy_change_of_drift_cells"])
    assert all(abs(run_episode(a[i], k[i], P, "exact").energy_change) < 1e-9 for i in drift)


def test_gait_maps_are_stored_and_read_back(tmp_path):
    gm = gait_map(Grid(60.0, 72.0, 3, 12000.0, 30000.0, 4), samples=30)
    save_gaits(gm, tmp_path)
    back = load_gaits(tmp_path)
    for name in ("n_fixed", "n_stable", "stable_height", "stable_slope", "basin", "basin_fraction",
                 "start_in_basin"):
        np.testing.assert_array_equal(getattr(back, name), getattr(gm, name))
    assert back.grid == gm.grid and back.energy == gm.energy and back.samples == 30


def test_the_viability_kernel_matches_its_definition(tmp_path):
    v = viability(20000.0, states=40, actions=30)
    width = v.heights[1] - v.heights[0]
    ok = v.ends == int(StrideEnd.APEX)
    cell = np.where(ok, np.floor(np.nan_to_num(v.next_heights) / width), 0).astype(int)
    ok &= cell < 40
    kernel = naive_viability_kernel(ok, np.minimum(cell, 39))
    np.testing.assert_array_equal(v.kernel, kernel)
    np.testing.assert_array_equal(v.viable_set, ok & kernel[np.minimum(cell, 39)])
    assert np.all((v.measure > 0) == v.kernel) and v.measure.max() <= 1.0
    # the paper's start (1 m) is viable at k = 20,000 N/m: α = 68° keeps it running
    assert v.kernel[int(1.0 / width)]
    save_viability(v, tmp_path)
    back = load_viability(tmp_path)
    np.testing.assert_array_equal(back.viable_set, v.viable_set)
    np.testing.assert_array_equal(back.next_heights, v.next_heights)


def test_bad_input_is_refused():
    with pytest.raises(InputError, match="too low"):
        return_map(68.0, 20000.0, energy=600.0)
    with pytest.raises(InputError):
        return_map(float("nan"), 20000.0)
    with pytest.raises(InputError):
        return_map(68.0, 20000.0, samples=1)
    with pytest.raises(InputError, match="energy E"):
        return_map(68.0, 20000.0, energy=float("inf"))
    with pytest.raises(InputError, match="anywhere on the grid"):
        gait_map(Grid(80.0, 90.0, 2, 10000.0, 20000.0, 2), energy=700.0)
    with pytest.raises(InputError, match="too low"):
        viability(20000.0, energy=100.0)
    tiny = SLIPParams(mass=1e-3, gravity=1e-3, rest_length=1e-3, y0=1e-3)
    with pytest.raises(InputError, match="over m·g·l0"):
        return_map(68.0, 20000.0, energy=1e9, params=tiny)
