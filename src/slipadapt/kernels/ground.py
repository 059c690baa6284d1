"""Euler episodes over a ground profile h(x) (issue 13; the flat-ground rules of §2.1 with h put in).

The step is :func:`~slipadapt.kernels.euler._step` with the ground height
in each guard (``docs/conventions.md``):

* touchdown: in flight the leg's tip is at (x + l0·cos α, y − l0·sin α); it
  touches down on the step where the tip's height goes from strictly above
  the ground under it, h(x + l0·cos α), before the step to at or below it
  after the step; the foot is then fixed at (x + l0·cos α, h(x + l0·cos α))
  of the new state;
* stance: the leg runs from the foot to the body, the spring pushes along it
  with k·(l0 − l), and lift-off is l ≥ l0;
* a fall is y < h(x), checked first.

On flat ground (h ≡ 0) each guard is the flat one: for finite floats
y − c > 0 exactly when y > c, and y − 0 = y. So this kernel computes the
same bits as :func:`~slipadapt.kernels.euler.euler_episode` there
(``tests/test_ground.py``), but the engines keep the flat kernel for flat
ground, which needs no height lookups.

A ground is a row of ``grounds`` (:meth:`slipadapt.model.environment.Ground.row`,
slots ``G_*`` of :mod:`~slipadapt.kernels.layout`) and its index ``q``.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..model.environment import GroundKind
from ..model.status import EpisodeEnd
from .euler import BATCH_CHUNK, _record, _setup, write_record
from .flight import clear_steps, coast
from .layout import (
    G_CELL0,
    G_CELLS,
    G_HEIGHT,
    G_KIND,
    G_LENGTH,
    G_TOP,
    G_X,
    P_VX0,
    P_VY0,
    P_X0,
    P_Y0,
)
from .starts import per_start

_TIME = int(EpisodeEnd.TIME)
_FALL = int(EpisodeEnd.FALL)
_STEP = float(GroundKind.STEP)
_STAIRS = float(GroundKind.STAIRS)
_ROUGH = float(GroundKind.ROUGH)


@nb.njit(cache=True, inline="always")
def ground_height(grounds, q, x):
    """h(x) of ground row ``q``, m. Left of X (and at a NaN x) every profile is at 0."""
    kind = grounds[q, G_KIND]
    x0 = grounds[q, G_X]
    if kind == 0.0 or not x >= x0:
        return 0.0
    if kind == _STEP:
        return grounds[q, G_HEIGHT]
    if kind == _STAIRS:
        return grounds[q, G_HEIGHT] * (math.floor((x - x0) / grounds[q, G_LENGTH]) + 1.0)
    last = grounds[q, G_CELLS] - 1.0
    i = (x - x0) / grounds[q, G_LENGTH]
    if not i < last:
        i = last
    return grounds[q, G_CELL0 + int(i)]


@nb.njit(cache=True, inline="always")
def _step_on(x, y, vx, vy, stance, foot_x, foot_y, leg, l0, g, dt, w, y_td, foot_dx, grounds, q, top):
    """One Euler step over ground ``q`` and its phase guards.

    Returns the new (x, y, vx, vy, stance, foot_x, foot_y, leg) and two
    flags: fell (y < h(x)) and touched (a touchdown happened in this step).
    ``top`` is the ground's highest height: a body or tip above it cannot
    meet the ground, so the guards look the height up only below it, and
    decide exactly as if they had.
    """
    if stance:
        s = w * (l0 - leg) / leg
        ax = s * (x - foot_x)
        ay = s * (y - foot_y) - g
    else:
        ax = 0.0
        ay = -g
    x_old = x
    y_old = y
    x = x + dt * vx
    y = y + dt * vy
    vx = vx + dt * ax
    vy = vy + dt * ay
    if y < top and y < ground_height(grounds, q, x):
        return x, y, vx, vy, stance, foot_x, foot_y, leg, True, False
    touched = False
    if stance:
        dx = x - foot_x
        dy = y - foot_y
        leg = math.sqrt(dx * dx + dy * dy)
        if leg >= l0:
            stance = False
    elif (y - y_td <= top and y_old - y_td > ground_height(grounds, q, x_old + foot_dx)
          and y - y_td <= ground_height(grounds, q, x + foot_dx)):
        stance = True
        touched = True
        foot_x = x + foot_dx
        foot_y = ground_height(grounds, q, foot_x)
        dx = x - foot_x
        dy = y - foot_y
        leg = math.sqrt(dx * dx + dy * dy)
    return x, y, vx, vy, stance, foot_x, foot_y, leg, False, touched


CLEARANCE = 0.01
"""How far (m) the leg's tip must be above the ground's highest point for a flight to coast."""


@nb.njit(cache=True, inline="always")
def _clear(y, vy, y_td, top, g, dt, n_max):
    """Flight steps from (y, vy), the tip above ``top`` by :data:`CLEARANCE`, that certainly keep the tip
    above ``top`` (m), and so the body too: :func:`~slipadapt.kernels.flight.clear_steps` with the
    touchdown height raised by ``top``. Its count also stays above that height past the apex only where
    the apex is above it, which is checked here with a margin; else 0, and the guarded steps decide.
    Rising steps keep the tip above where it started."""
    if not (g > 0.0 and dt > 0.0):
        return 0
    if not y + vy * vy / (2.0 * g) - abs(dt * vy) - CLEARANCE > y_td + top:
        return 0
    return clear_steps(y, vy, y_td + top, g, dt, n_max)


@nb.njit(cache=True)
def ground_episode(alpha_deg, stiffness, p, grounds, q, n_steps, out, track_path=True):
    """:func:`~slipadapt.kernels.euler.euler_episode` over ground row ``q`` of ``grounds``.

    The record is the flat kernel's (``O_FOOT_X`` is the last foot's x; its
    height is h there). Returns an :class:`EpisodeEnd` code.

    The steps are :func:`_step_on`'s operations in the same order, written as
    one loop per phase: a loop over both phases keeps more numbers live than
    the registers hold, and ran at half the speed (this VM, 2026-12-17).
    Without ``track_path`` (``O_PATH`` is then NaN) the flight steps that
    :func:`_clear` proves clear of the ground are taken without their guards
    (:func:`~slipadapt.kernels.flight.coast`, the same operations), as the
    lane engine takes them on flat ground.
    """
    l0, g, dt, w, y_td, foot_dx = _setup(alpha_deg, stiffness, p)
    x, y, vx, vy = p[P_X0], p[P_Y0], p[P_VX0], p[P_VY0]
    top = grounds[q, G_TOP]
    stance = False
    foot_x = np.nan
    foot_y = np.nan
    leg = l0
    touchdowns = 0
    path = 0.0
    status = _TIME
    i = 0
    while i < n_steps:
        if not stance:
            while i < n_steps:
                if not track_path and y - y_td > top + CLEARANCE:
                    n = _clear(y, vy, y_td, top, g, dt, n_steps - i)
                    x, y, vx, vy = coast(x, y, vx, vy, n, g, dt)
                    i += n
                    if i >= n_steps:
                        break
                path += abs(dt * vx)
                x_old = x
                y_old = y
                x = x + dt * vx
                y = y + dt * vy
                vx = vx + dt * 0.0
                vy = vy + dt * -g
                i += 1
                if y < top and y < ground_height(grounds, q, x):
                    status = _FALL
                    break
                if (y - y_td <= top and y_old - y_td > ground_height(grounds, q, x_old + foot_dx)
                        and y - y_td <= ground_height(grounds, q, x + foot_dx)):
                    stance = True
                    touchdowns += 1
                    foot_x = x + foot_dx
                    foot_y = ground_height(grounds, q, foot_x)
                    dx = x - foot_x
                    dy = y - foot_y
                    leg = math.sqrt(dx * dx + dy * dy)
                    break
        else:
            while i < n_steps:
                path += abs(dt * vx)
                s = w * (l0 - leg) / leg
                ax = s * (x - foot_x)
                ay = s * (y - foot_y) - g
                x = x + dt * vx
                y = y + dt * vy
                vx = vx + dt * ax
                vy = vy + dt * ay
                i += 1
                if y < top and y < ground_height(grounds, q, x):
                    status = _FALL
                    break
                dx = x - foot_x
                dy = y - foot_y
                leg = math.sqrt(dx * dx + dy * dy)
                if leg >= l0:
                    stance = False
                    break
        if status == _FALL:
            break
    write_record(out, x, y, vx, vy, i * dt, i, touchdowns, stance, foot_x, path if track_path else np.nan)
    return status


@nb.njit(cache=True)
def ground_trajectory(alpha_deg, stiffness, p, grounds, q, n_steps, traj):
    """The episode of :func:`ground_episode`, recording every state as
    :func:`~slipadapt.kernels.euler.euler_trajectory` does; returns the rows written."""
    l0, g, dt, w, y_td, foot_dx = _setup(alpha_deg, stiffness, p)
    x, y, vx, vy = p[P_X0], p[P_Y0], p[P_VX0], p[P_VY0]
    stance = False
    foot_x = np.nan
    foot_y = np.nan
    leg = l0
    top = grounds[q, G_TOP]
    _record(traj, 0, 0.0, x, y, vx, vy, stance)
    for i in range(n_steps):
        x, y, vx, vy, stance, foot_x, foot_y, leg, fell, touched = _step_on(
            x, y, vx, vy, stance, foot_x, foot_y, leg, l0, g, dt, w, y_td, foot_dx, grounds, q, top)
        _record(traj, i + 1, (i + 1) * dt, x, y, vx, vy, stance)
        if fell:
            return i + 2
    return n_steps + 1


@nb.njit(cache=True, parallel=True)
def _ground_batch(alpha_deg, stiffness, ps, prow, grounds, q, n_steps, status, out):
    for i in nb.prange(alpha_deg.shape[0]):
        status[i] = ground_episode(alpha_deg[i], stiffness[i], ps[prow[i]], grounds, q, n_steps, out[i])


def ground_batch(alpha_deg, stiffness, p, grounds, q, n_steps, status, out, prow=None):
    """:func:`~slipadapt.kernels.euler.euler_batch` over ground row ``q`` of ``grounds``."""
    ps, prow = per_start(p, alpha_deg.shape[0], prow)
    with nb.parallel_chunksize(BATCH_CHUNK):
        _ground_batch(alpha_deg, stiffness, ps, prow, grounds, int(q), n_steps, status, out)
