"""The ballistic descent from the apex start, which every episode shares (§2.1).

Every episode starts at the same apex state (x0, y0, vx0, vy0) of the
parameters, in flight, and flight does not depend on α or k: until the step
that touches down (the body descends through y = l0·sin α) or falls (y < 0),
all episodes follow one sequence of Euler states. :func:`descent_table`
computes that sequence once, with exactly the operations of a flight step of
:func:`~slipadapt.kernels.euler._step`, and :func:`descent_steps` finds, for a
touchdown height, how many of its steps an episode takes before the step
that ends its first flight. A simulator may start the episode from that row
instead of the apex and get the same bits.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .layout import P_DT, P_GRAVITY, P_VX0, P_VY0, P_X0, P_Y0

D_X, D_Y, D_VX, D_VY = range(4)
"""Columns of the descent table: the state (m, m/s) after the row's number of flight steps."""


@nb.njit(cache=True)
def descent_table(p, n_steps):
    """The flight from the apex start of ``p``: row i is the state after i steps.

    Rows run until the first step that falls (y < 0), which is the last row,
    or until ``n_steps`` steps. Returns (table, top, fell): ``top`` is the
    first row after which y decreases; y does not increase after it when
    gravity pulls down, and ``top`` is −1 where y is not unimodal (g ≤ 0).
    ``fell`` says whether the last row is a fall.
    """
    g, dt = p[P_GRAVITY], p[P_DT]
    ax = 0.0
    ay = -g
    x, y, vx, vy = p[P_X0], p[P_Y0], p[P_VX0], p[P_VY0]
    rows = [(x, y, vx, vy)]
    fell = False
    while len(rows) <= n_steps:
        x = x + dt * vx
        y = y + dt * vy
        vx = vx + dt * ax
        vy = vy + dt * ay
        rows.append((x, y, vx, vy))
        if y < 0.0:
            fell = True
            break
    m = len(rows)
    table = np.empty((m, 4))
    for i in range(m):
        table[i, D_X], table[i, D_Y], table[i, D_VX], table[i, D_VY] = rows[i]
    top = 0
    while top < m - 1 and table[top + 1, D_Y] >= table[top, D_Y]:
        top += 1
    for i in range(top + 1, m):
        if table[i, D_Y] > table[i - 1, D_Y]:
            top = -1
    return table, top, fell


@nb.njit(cache=True, inline="always")
def descent_steps(table, top, fell, y_td):
    """Flight steps from the apex before the step that touches down at ``y_td`` (m) or falls.

    A touchdown at step i needs y[i−1] > y_td ≥ y[i], so y decreases there and
    i > ``top``; past ``top`` y does not increase, so the first row at or
    below ``y_td`` is found by bisection (by a scan where ``top`` is −1).
    Returns i − 1 for the first step i that touches down or falls, or the
    table's last row (the episode's last step) where there is none.
    """
    m = table.shape[0]
    if top < 0:
        for i in range(1, m):
            if table[i - 1, D_Y] > y_td >= table[i, D_Y]:
                return i - 1
    else:
        lo, hi = top + 1, m
        while lo < hi:
            mid = (lo + hi) // 2
            if table[mid, D_Y] <= y_td:
                hi = mid
            else:
                lo = mid + 1
        if lo < m and table[lo - 1, D_Y] > y_td:
            return lo - 1
    return m - 2 if fell else m - 1
