"""The shared apex descent gives each episode's first flight bit for bit (kernels/descent.py)."""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from slipadapt import SLIPParams
from slipadapt.kernels.descent import D_VX, D_VY, D_X, D_Y, descent_steps, descent_table
from slipadapt.kernels.euler import DEG, euler_trajectory
from slipadapt.kernels.layout import N_TRAJ, T_PHASE, T_VX, T_VY, T_X, T_Y
from slipadapt.model.status import PHASE_STANCE

PARAMS = st.builds(SLIPParams, y0=st.floats(0.2, 2.0), vy0=st.floats(-2.0, 2.0),
                   gravity=st.sampled_from([9.81, 1.62, 0.0, -1.0]), duration=st.sampled_from([0.05, 0.4, 3.0]))


def first_flight_end(alpha, params):
    """From the reference trajectory: the step that ends the first flight (touchdown or fall), or None."""
    traj = np.empty((params.n_steps + 1, N_TRAJ))
    rows = euler_trajectory(alpha, 20000.0, params.as_array(), params.n_steps, traj)
    stance = np.flatnonzero(traj[:rows, T_PHASE] == PHASE_STANCE)
    if stance.size:
        return int(stance[0]), traj
    if traj[rows - 1, T_Y] < 0.0:
        return rows - 1, traj
    return None, traj


@settings(max_examples=200, deadline=None)
@given(alpha=st.floats(-20.0, 110.0), params=PARAMS)
def test_descent_steps_are_the_reference_first_flight(alpha, params):
    table, top, fell = descent_table(params.as_array(), params.n_steps)
    i = descent_steps(table, top, fell, params.rest_length * math.sin(alpha * DEG))
    end, traj = first_flight_end(alpha, params)
    assert i == (params.n_steps if end is None else end - 1)
    # the row the lane starts from is the reference state after i steps, bit for bit
    assert (table[i, D_X], table[i, D_Y], table[i, D_VX], table[i, D_VY]) == \
        (traj[i, T_X], traj[i, T_Y], traj[i, T_VX], traj[i, T_VY])


def test_descent_table_shape_and_unimodality():
    params = SLIPParams()
    table, top, fell = descent_table(params.as_array(), params.n_steps)
    assert fell and table[-1, D_Y] < 0.0 <= table[-2, D_Y]
    assert top == 1  # vy0 = 0: the first step keeps y0, then the body only falls
    assert table[1, D_Y] == table[0, D_Y] and (np.diff(table[1:, D_Y]) < 0).all()
    up = SLIPParams(vy0=1.0)
    table, top, _ = descent_table(up.as_array(), up.n_steps)
    assert table[top, D_Y] == table[:, D_Y].max() and top > 0
    # upward gravity after a downward start: y falls, then rises; no bisection
    odd = SLIPParams(gravity=-1.0, vy0=-1.0, duration=3.0)
    table, top, fell = descent_table(odd.as_array(), odd.n_steps)
    assert top == -1 and not fell and table.shape[0] == odd.n_steps + 1


@settings(max_examples=100, deadline=None)
@given(params=PARAMS, row=st.integers(0, 10_000), nudge=st.sampled_from([-1, 0, 1]))
def test_descent_steps_at_touchdown_heights_on_the_table(params, row, nudge):
    # y_td exactly on a state of the descent (or one ulp off) decides ≤ against <
    table, top, fell = descent_table(params.as_array(), params.n_steps)
    y_td = table[row % table.shape[0], D_Y]
    y_td = np.nextafter(y_td, np.inf * nudge) if nudge else y_td
    expected = params.n_steps if not fell else table.shape[0] - 2
    for i in range(1, table.shape[0]):
        if table[i, D_Y] < 0.0 or table[i - 1, D_Y] > y_td >= table[i, D_Y]:
            expected = i - 1
            break
    assert descent_steps(table, top, fell, y_td) == expected
