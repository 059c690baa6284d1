"""Forward-Euler SLIP episode, exactly as the paper ran it (§2.1: Matlab, Δt = 1 ms).

One step updates positions and velocities from the *old* state, then checks
the phase guards on the new state:

* flight: ballistic, a = (0, -g); touchdown when the body descends through
  y = l0·sin α (old y above, new y at or below), the foot then fixed at
  x + l0·cos α;
* stance: spring force k·(l0 - l) along the leg (push only, because stance
  ends as soon as l ≥ l0); lift-off when l ≥ l0;
* a fall is y < 0, checked first.

The leg length computed for the lift-off guard is reused for the next step's
force, so each step evaluates one square root.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..model.status import PHASE_FLIGHT, PHASE_STANCE, EpisodeEnd
from .layout import (
    O_DISTANCE,
    O_DURATION,
    O_FOOT_X,
    O_PATH,
    O_STANCE,
    O_STANCE_PHASES,
    O_STEPS,
    O_VX,
    O_VY,
    O_X,
    O_Y,
    P_DT,
    P_GRAVITY,
    P_MASS,
    P_REST_LENGTH,
    P_VX0,
    P_VY0,
    P_X0,
    P_Y0,
    T_PHASE,
    T_TIME,
    T_VX,
    T_VY,
    T_X,
    T_Y,
)
from .starts import per_start

DEG = math.pi / 180.0
"""Degrees to radians, written as Python's math.radians does it."""

BATCH_CHUNK = 8
"""Episodes handed to a thread at a time by the parallel batch."""

_TIME = int(EpisodeEnd.TIME)
_FALL = int(EpisodeEnd.FALL)


@nb.njit(cache=True, inline="always")
def _setup(alpha_deg, stiffness, p):
    """Per-episode constants: l0, g, dt, w = k/m (1/s^2), touchdown height and foot offset (m)."""
    l0 = p[P_REST_LENGTH]
    a = alpha_deg * DEG
    return (l0, p[P_GRAVITY], p[P_DT], stiffness / p[P_MASS],
            l0 * math.sin(a), l0 * math.cos(a))


@nb.njit(cache=True, inline="always")
def _step(x, y, vx, vy, stance, foot_x, leg, l0, g, dt, w, y_td, foot_dx):
    """One Euler step and its phase guards.

    Returns the new (x, y, vx, vy, stance, foot_x, leg) and two flags:
    fell (y < 0) and touched (a touchdown happened in this step).
    """
    if stance:
        s = w * (l0 - leg) / leg
        ax = s * (x - foot_x)
        ay = s * y - g
    else:
        ax = 0.0
        ay = -g
    y_old = y
    x = x + dt * vx
    y = y + dt * vy
    vx = vx + dt * ax
    vy = vy + dt * ay
    if y < 0.0:
        return x, y, vx, vy, stance, foot_x, leg, True, False
    touched = False
    if stance:
        dx = x - foot_x
        leg = math.sqrt(dx * dx + y * y)
        if leg >= l0:
            stance = False
    elif y_old > y_td and y <= y_td:
        stance = True
        touched = True
        foot_x = x + foot_dx
        dx = x - foot_x
        leg = math.sqrt(dx * dx + y * y)
    return x, y, vx, vy, stance, foot_x, leg, False, touched


@nb.njit(cache=True, inline="always")
def write_record(out, x, y, vx, vy, duration, steps, touchdowns, stance, foot_x, path):
    """Fill an episode's record ``out`` (slots ``O_*`` of :mod:`~slipadapt.kernels.layout`): the end state
    (m, m/s), the time at the end (s), the steps and touchdowns, whether it ended in stance, the last foot's
    x (m) and the path length (m, NaN where not tracked). Every episode kernel writes its record here."""
    out[O_DISTANCE] = x
    out[O_DURATION] = duration
    out[O_STEPS] = steps
    out[O_STANCE_PHASES] = touchdowns
    out[O_X] = x
    out[O_Y] = y
    out[O_VX] = vx
    out[O_VY] = vy
    out[O_STANCE] = 1.0 if stance else 0.0
    out[O_FOOT_X] = foot_x
    out[O_PATH] = path


@nb.njit(cache=True)
def euler_episode(alpha_deg, stiffness, p, n_steps, out):
    """Run one Euler episode from the apex start in ``p``; write a record into ``out``.

    Parameters: attack angle in degrees from the ground, stiffness in N/m,
    ``p`` the parameter array of :meth:`SLIPParams.as_array`, ``n_steps`` the
    steps of a full episode, ``out`` a float64 array of length ``N_OUT``.
    Returns an :class:`EpisodeEnd` code.
    """
    l0, g, dt, w, y_td, foot_dx = _setup(alpha_deg, stiffness, p)
    x, y, vx, vy = p[P_X0], p[P_Y0], p[P_VX0], p[P_VY0]
    stance = False
    foot_x = np.nan
    leg = l0
    touchdowns = 0
    path = 0.0
    status = _TIME
    steps = n_steps
    for i in range(n_steps):
        path += abs(dt * vx)
        x, y, vx, vy, stance, foot_x, leg, fell, touched = _step(
            x, y, vx, vy, stance, foot_x, leg, l0, g, dt, w, y_td, foot_dx)
        if fell:
            status = _FALL
            steps = i + 1
            break
        if touched:
            touchdowns += 1
    write_record(out, x, y, vx, vy, steps * dt, steps, touchdowns, stance, foot_x, path)
    return status


@nb.njit(cache=True)
def euler_trajectory(alpha_deg, stiffness, p, n_steps, traj):
    """Same episode as :func:`euler_episode`, recording every state.

    ``traj`` has shape (n_steps + 1, N_TRAJ); row i holds (t, x, y, vx, vy,
    phase) after i steps. Returns the number of rows written.
    """
    l0, g, dt, w, y_td, foot_dx = _setup(alpha_deg, stiffness, p)
    x, y, vx, vy = p[P_X0], p[P_Y0], p[P_VX0], p[P_VY0]
    stance = False
    foot_x = np.nan
    leg = l0
    _record(traj, 0, 0.0, x, y, vx, vy, stance)
    for i in range(n_steps):
        x, y, vx, vy, stance, foot_x, leg, fell, touched = _step(
            x, y, vx, vy, stance, foot_x, leg, l0, g, dt, w, y_td, foot_dx)
        _record(traj, i + 1, (i + 1) * dt, x, y, vx, vy, stance)
        if fell:
            return i + 2
    return n_steps + 1


@nb.njit(cache=True, inline="always")
def _record(traj, row, t, x, y, vx, vy, stance):
    traj[row, T_TIME] = t
    traj[row, T_X] = x
    traj[row, T_Y] = y
    traj[row, T_VX] = vx
    traj[row, T_VY] = vy
    traj[row, T_PHASE] = PHASE_STANCE if stance else PHASE_FLIGHT


@nb.njit(cache=True, parallel=True)
def _euler_batch(alpha_deg, stiffness, ps, prow, n_steps, status, out):
    for i in nb.prange(alpha_deg.shape[0]):
        status[i] = euler_episode(alpha_deg[i], stiffness[i], ps[prow[i]], n_steps, out[i])


def euler_batch(alpha_deg, stiffness, p, n_steps, status, out, prow=None):
    """Run independent episodes ``alpha_deg[i], stiffness[i]`` in parallel.

    ``status`` (int64, length n) receives the :class:`EpisodeEnd` codes and
    ``out`` (float64, shape (n, N_OUT)) the records. ``p`` is one parameter
    array, or rows of them with ``prow`` giving each episode's
    (:func:`~slipadapt.kernels.starts.per_start`). Each episode writes only
    its own row, so the result does not depend on the number of threads.
    """
    ps, prow = per_start(p, alpha_deg.shape[0], prow)
    # Episode costs differ by 100x (a fall after 0.3 s vs. 10 s of running) and
    # the grid is α-major, so static halves would give one thread all the
    # stable starts: hand out small chunks instead (benchmarks/test_bench_episode.py).
    with nb.parallel_chunksize(BATCH_CHUNK):
        _euler_batch(alpha_deg, stiffness, ps, prow, n_steps, status, out)
