"""The compiled Euler kernel against the readable reference in naive.py."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from naive import naive_euler_episode

from slipadapt.kernels.euler import euler_batch, euler_episode, euler_trajectory
from slipadapt.kernels.layout import (
    N_OUT,
    N_TRAJ,
    O_DISTANCE,
    O_PATH,
    O_STANCE_PHASES,
    O_STEPS,
    O_VX,
    O_VY,
    O_X,
    O_Y,
    T_PHASE,
    T_VY,
    T_X,
    T_Y,
)
from slipadapt.model.params import SLIPParams
from slipadapt.model.status import EpisodeEnd

P = SLIPParams()


def kernel(alpha, k, params=P):
    out = np.full(N_OUT, np.nan)
    status = euler_episode(alpha, k, params.as_array(), params.n_steps, out)
    return status, out


def assert_same(alpha, k, params=P):
    status, out = kernel(alpha, k, params)
    ref = naive_euler_episode(alpha, k, m=params.mass, l0=params.rest_length, g=params.gravity,
                              dt=params.dt, n_steps=params.n_steps, x=params.x0, y=params.y0,
                              vx=params.vx0, vy=params.vy0)
    assert status == (EpisodeEnd.FALL if ref.fell else EpisodeEnd.TIME)
    assert out[O_STEPS] == ref.steps
    assert out[O_STANCE_PHASES] == ref.touchdowns
    # bit for bit: == on floats, not approx
    assert (out[O_X], out[O_Y], out[O_VX], out[O_VY]) == (ref.x, ref.y, ref.vx, ref.vy)
    assert out[O_DISTANCE] == ref.distance
    assert out[O_PATH] == ref.path


@settings(max_examples=60, deadline=None)
@given(alpha=st.floats(20.0, 90.0), k=st.floats(2000.0, 60000.0))
def test_kernel_matches_reference_bit_for_bit(alpha, k):
    assert_same(alpha, k)


@settings(max_examples=25, deadline=None)
@given(alpha=st.floats(1.0, 179.0), k=st.floats(100.0, 2e5),
       mass=st.floats(10.0, 200.0), speed=st.floats(-6.0, 8.0), height=st.floats(0.3, 1.5))
def test_kernel_matches_reference_for_other_constants(alpha, k, mass, speed, height):
    assert_same(alpha, k, SLIPParams(mass=mass, vx0=speed, y0=height, duration=3.0))


def test_known_stable_and_unstable_points():
    assert kernel(68.0, 20000.0)[0] == EpisodeEnd.TIME
    assert kernel(40.0, 10000.0)[0] == EpisodeEnd.FALL


def test_vertical_leg_never_touches_down_and_falls_freely():
    # y0 = l0 sin 90° = 1 exactly, so the body is never strictly above the
    # touchdown height: no crossing from above, free fall to y < 0.
    status, out = kernel(90.0, 20000.0)
    assert status == EpisodeEnd.FALL
    assert out[O_STANCE_PHASES] == 0
    t_fall = np.sqrt(2 * P.y0 / P.gravity)
    assert abs(out[O_STEPS] * P.dt - t_fall) < 3 * P.dt
    assert out[O_X] == pytest.approx(P.vx0 * out[O_STEPS] * P.dt)


def test_trajectory_agrees_with_episode_and_touches_down_near_rest_length():
    alpha, k = 68.0, 20000.0
    status, out = kernel(alpha, k)
    traj = np.empty((P.n_steps + 1, N_TRAJ))
    rows = euler_trajectory(alpha, k, P.as_array(), P.n_steps, traj)
    assert rows == out[O_STEPS] + 1
    assert traj[rows - 1, T_X] == out[O_X] and traj[rows - 1, T_Y] == out[O_Y]
    phase = traj[:rows, T_PHASE]
    touchdown_rows = np.flatnonzero(np.diff(phase) == 1) + 1
    assert len(touchdown_rows) == out[O_STANCE_PHASES]
    y_td = P.touchdown_height(alpha)
    # at touchdown the body has just crossed l0 sin α from above, by less than one step's drop,
    # so the leg meets the ground at rest length up to O(dt)
    for r in touchdown_rows:
        assert traj[r - 1, T_Y] > y_td >= traj[r, T_Y]
        assert y_td - traj[r, T_Y] <= abs(traj[r - 1, T_VY]) * P.dt


def test_flight_apex_matches_ballistic_height():
    # first flight from the apex: the body falls by g t^2 / 2 up to Euler's
    # O(dt) error; after 0.1 s it is at 0.951 m, still above l0 sin 60° = 0.866 m
    traj = np.empty((P.n_steps + 1, N_TRAJ))
    euler_trajectory(60.0, 20000.0, P.as_array(), P.n_steps, traj)
    i = 100
    t = i * P.dt
    assert traj[i, T_PHASE] == 0
    assert traj[i, T_Y] == pytest.approx(P.y0 - 0.5 * P.gravity * t * t, abs=P.gravity * t * P.dt)


@pytest.mark.parametrize("threads", [1, 2])
def test_batch_is_independent_of_thread_count(threads):
    import numba

    rng = np.random.default_rng(1)
    a = rng.uniform(20, 90, 300)
    k = rng.uniform(2000, 60000, 300)
    p = P.as_array()
    s_ref = np.empty(300, np.int64)
    o_ref = np.empty((300, N_OUT))
    for i in range(300):
        s_ref[i] = euler_episode(a[i], k[i], p, P.n_steps, o_ref[i])
    s = np.empty(300, np.int64)
    o = np.empty((300, N_OUT))
    old = numba.get_num_threads()
    numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
    try:
        euler_batch(a, k, p, P.n_steps, s, o)
    finally:
        numba.set_num_threads(old)
    np.testing.assert_array_equal(s, s_ref)
    np.testing.assert_array_equal(o, o_ref)
