"""Exact (continuous-time) SLIP episodes over a piecewise-constant ground h(x) (issue 13).

The events of :mod:`~slipadapt.kernels.exact` with the ground height put in,
as the Euler rules of :mod:`~slipadapt.kernels.ground` put it in
(``docs/conventions.md``):

* **Flight** is still a parabola. Between the instants at which the body or
  the leg's tip (x + l0·cos α, y − l0·sin α) crosses an edge of the profile,
  both stay over ground of constant height, and the touchdown (the tip
  descends through the ground under it) and the fall (the body descends
  through the ground under it) are the later roots of quadratics, as on flat
  ground. At an edge the ground under the tip or the body may jump up: the
  tip then touches down at the edge if it was strictly above the ground
  before it and is at or below the ground after it, and the body falls if it
  is below the ground after it. Each stretch's height is read at its
  midpoint, so rounding at an edge cannot give a stretch the wrong height.
* **Stance** is the flat-ground DOP853 stance with the foot at (x_f, h_f): it
  runs in y − h_f, where the equations are the flat ones. A fall is y < h(x);
  since h jumps at edges, its instant is located by bisection-safe regula
  falsi that returns the end of the bracket where the body is at or below
  the ground.
* A tip that meets a step's face touches down with the leg shorter than l0;
  its stance ends when the leg is back at l0.

The record is :func:`~slipadapt.kernels.exact.exact_record`'s. On flat ground
the engines use :mod:`~slipadapt.kernels.exact` itself; this kernel agrees
with it there to the integration tolerance (``tests/test_ground.py``).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..model.environment import GroundKind
from .euler import write_record
from .exact import (
    _EPS,
    _FALL,
    _G_FALL,
    _G_LIFTOFF,
    _G_LIFTOFF_FIRST,
    _N_STAGES,
    _TIME,
    DEG,
    EVENT_MAX_ITER,
    EVENT_TOL,
    H0_FRACTION,
    H_MIN_FRACTION,
    _bracket,
    _deriv,
    _descent_time,
    _error_norm,
    _grow,
    _locate,
    _partial,
    _secant,
    _shrink,
    _stages,
)
from .ground import ground_height
from .layout import (
    G_CELLS,
    G_KIND,
    G_LENGTH,
    G_X,
    P_DURATION,
    P_GRAVITY,
    P_MASS,
    P_REST_LENGTH,
    P_VX0,
    P_VY0,
    P_X0,
    P_Y0,
)

_STEP = float(GroundKind.STEP)
_ROUGH = float(GroundKind.ROUGH)
_NONE, _TOUCHDOWN, _LIFTOFF, _FALLS = -1, 0, 1, 2

_jit = nb.njit(cache=True, error_model="numpy")
_jit_inline = nb.njit(cache=True, error_model="numpy", inline="always")


@_jit_inline
def next_edge(grounds, q, x, right):
    """The nearest edge of ground row ``q`` strictly beyond ``x`` (m), to the right or to the left; ±inf if
    the ground is constant from ``x`` on in that direction."""
    kind = grounds[q, G_KIND]
    x0 = grounds[q, G_X]
    if kind == 0.0:
        return math.inf if right else -math.inf
    if kind == _STEP:
        if right:
            return x0 if x < x0 else math.inf
        return x0 if x > x0 else -math.inf
    length = grounds[q, G_LENGTH]
    last = math.inf
    if kind == _ROUGH:
        last = x0 + (grounds[q, G_CELLS] - 1.0) * length  # the last cell runs on for ever
    if right:
        if x < x0:
            return x0
        e = x0 + (math.floor((x - x0) / length) + 1.0) * length
        if not e > x:
            e += length
        return e if e <= last else math.inf
    if x <= x0:
        return -math.inf
    if x > last:
        return last
    e = x0 + (math.ceil((x - x0) / length) - 1.0) * length
    if not e < x:
        e -= length
    return max(e, x0)


@_jit_inline
def _edge_time(grounds, q, x, vx):
    """Time (s) until a point at ``x`` moving at ``vx`` reaches the next edge; inf if it never does."""
    if vx == 0.0:
        return math.inf
    e = next_edge(grounds, q, x, vx > 0.0)
    if not math.isfinite(e):
        return math.inf
    return (e - x) / vx


@_jit
def flight_event(s, y_td, foot_dx, g, rem, grounds, q):
    """The end of a flight from state ``s`` over ground ``q``: (τ in s, kind, height under the tip in m).

    ``kind`` is a touchdown, a fall, or none within ``rem`` (then τ = rem).
    """
    x_a, y_a, vx, vy_a = s[0], s[1], s[2], s[3]
    t0 = 0.0
    first = True
    tip_prev = 0.0
    while True:
        x = x_a + vx * t0
        y = y_a + vy_a * t0 - 0.5 * g * t0 * t0
        vy = vy_a - g * t0
        t1 = min(t0 + min(_edge_time(grounds, q, x, vx), _edge_time(grounds, q, x + foot_dx, vx)), rem)
        xm = x_a + vx * (0.5 * (t0 + t1))
        hb = ground_height(grounds, q, xm)
        ht = ground_height(grounds, q, xm + foot_dx)
        if not first:
            if y < hb:
                return t0, _FALLS, ht
            if y - y_td <= ht and y - y_td > tip_prev:
                return t0, _TOUCHDOWN, ht
        tau_fall = _descent_time(y - hb, vy, g)
        tau_td = _descent_time(y - y_td - ht, vy, g)
        if t0 + tau_fall <= t1 and tau_fall <= tau_td:
            return t0 + tau_fall, _FALLS, ht
        if t0 + tau_td <= t1:
            return t0 + tau_td, _TOUCHDOWN, ht
        if t1 >= rem:
            return rem, _NONE, ht
        tip_prev = ht
        first = False
        t0 = t1 if t1 > t0 else t0 + 4.0 * _EPS * max(t0, 1e-300)  # an edge closer than t0's ulp


@_jit_inline
def _clearance(state, foot_height, grounds, q):
    """Height (m) of the body above the ground under it, for a stance state in y − h_f."""
    return state[1] + foot_height - ground_height(grounds, q, state[0])


@_jit
def _locate_fall(s, h, fa, fb, K, Kp, tmp, foot_x, foot_height, l0, g, w, new, grounds, q):
    """Time τ in (0, h] at which the body meets the ground inside a stance step; ``new`` holds Φ(τ).

    The clearance is ``fa`` > 0 at τ = 0 and ``fb`` ≤ 0 at τ = h. Where the
    ground jumps, no iterate gets close to zero, and the end of the bracket
    at which the body is at or below the ground is returned.
    """
    a = 0.0
    b = h
    side = 0
    tol = EVENT_TOL * l0
    for _ in range(EVENT_MAX_ITER):
        c = _secant(a, b, fa, fb)
        _partial(s, c, K, Kp, tmp, foot_x, l0, g, w, new)
        fc = _clearance(new, foot_height, grounds, q)
        if abs(fc) <= tol and fc <= 0.0:
            return c
        a, b, fa, fb, side = _bracket(a, b, fa, fb, c, fc, side)
        if b - a <= 4.0 * _EPS * b:
            break
    _partial(s, b, K, Kp, tmp, foot_x, l0, g, w, new)
    return b


@_jit
def exact_ground_record(alpha_deg, stiffness, p, grounds, q, out):
    """One exact episode over ground row ``q`` of ``grounds``; writes the record ``out`` and returns its
    :class:`~slipadapt.model.status.EpisodeEnd` code."""
    l0 = p[P_REST_LENGTH]
    g = p[P_GRAVITY]
    t_end = p[P_DURATION]
    w = stiffness / p[P_MASS]
    a = alpha_deg * DEG
    y_td = l0 * math.sin(a)
    foot_dx = l0 * math.cos(a)
    h0 = H0_FRACTION / math.sqrt(w)
    h_min = H_MIN_FRACTION * h0

    s = np.empty(4)
    new = np.empty(4)
    q4 = np.empty(4)
    tmp = np.empty(4)
    K = np.empty((_N_STAGES + 1, 4))
    Kp = np.empty((_N_STAGES + 1, 4))
    s[0], s[1], s[2], s[3] = p[P_X0], p[P_Y0], p[P_VX0], p[P_VY0]
    t = 0.0
    stance = False
    foot_x = np.nan
    foot_height = 0.0
    steps = 0
    touchdowns = 0
    status = _TIME
    if s[1] <= ground_height(grounds, q, s[0]):  # a start at or below the ground, as exact.py
        status = _FALL

    while status == _TIME and t < t_end:
        # ---- flight, closed form between edges ----
        tau, kind, ht = flight_event(s, y_td, foot_dx, g, t_end - t, grounds, q)
        s[0] += s[2] * tau
        s[1] += s[3] * tau - 0.5 * g * tau * tau
        s[3] -= g * tau
        if kind == _NONE:
            t = t_end
            break
        t += tau
        if kind == _FALLS:
            status = _FALL
            break
        touchdowns += 1
        foot_x = s[0] + foot_dx
        foot_height = ht
        s[1] = s[1] - foot_height  # stance runs in y − h_f, where the foot is at height 0
        dx = s[0] - foot_x
        leg = math.sqrt(dx * dx + s[1] * s[1])
        at_rest = not leg < l0 * (1.0 - 1e-12)  # a touchdown on the ground, not against a step's face
        if at_rest:
            s[1] = y_td  # the flight's root, by construction
            leg = l0
        ldot = (dx * s[2] + s[1] * s[3]) / leg
        if at_rest and ldot >= 0.0:
            s[1] += foot_height
            continue  # the leg would extend at once: a stance of zero length

        # ---- stance, DOP853 in y − h_f ----
        stance = True
        K[0, 0], K[0, 1], K[0, 2], K[0, 3] = _deriv(s[0], s[1], s[2], s[3], foot_x, l0, g, w)
        h = h0
        first = True
        rejected = False
        while True:
            rem = t_end - t
            last = h >= rem
            if last:
                h = rem
            _stages(s, h, K, tmp, foot_x, l0, g, w, new)
            K[_N_STAGES, 0], K[_N_STAGES, 1], K[_N_STAGES, 2], K[_N_STAGES, 3] = _deriv(
                new[0], new[1], new[2], new[3], foot_x, l0, g, w)
            err = _error_norm(s, new, h, K)
            if err >= 1.0 and h > h_min:
                h *= _shrink(err)
                rejected = True
                continue
            steps += 1
            dxn = new[0] - foot_x
            r_new = math.sqrt(dxn * dxn + new[1] * new[1]) - l0
            clear_new = _clearance(new, foot_height, grounds, q)
            kind = _NONE
            tau = h
            if clear_new <= 0.0:
                lo, hi = min(s[0], new[0]), max(s[0], new[0])
                if next_edge(grounds, q, lo, True) > hi and ground_height(grounds, q, lo) == foot_height:
                    # no edge under the step and the ground at the foot's height: the clearance is y − h_f
                    # itself, and the flat kernel's fall event gives its root, operation for operation
                    tau = _locate(_G_FALL, s, h, s[1], new[1], K, Kp, tmp, foot_x, l0, g, w, new)
                else:
                    tau = _locate_fall(s, h, _clearance(s, foot_height, grounds, q), clear_new, K, Kp, tmp, foot_x,
                                       foot_height, l0, g, w, new, grounds, q)
                kind = _FALLS
            if r_new >= 0.0:
                if first and at_rest:
                    tau_lo = _locate(_G_LIFTOFF_FIRST, s, h, ldot, r_new / h, K, Kp, tmp, foot_x, l0, g, w, q4)
                else:
                    dxs = s[0] - foot_x
                    r_old = math.sqrt(dxs * dxs + s[1] * s[1]) - l0
                    tau_lo = _locate(_G_LIFTOFF, s, h, r_old, r_new, K, Kp, tmp, foot_x, l0, g, w, q4)
                if kind == _NONE or tau_lo < tau:
                    tau = tau_lo
                    kind = _LIFTOFF
                    new[:] = q4
            s[:] = new
            if kind == _NONE:
                t = t_end if last else t + h
                if last:
                    break
                for i in range(4):
                    K[0, i] = K[_N_STAGES, i]
                first = False
                h *= _grow(err, rejected)
                rejected = False
                continue
            t += tau
            if kind == _FALLS:
                status = _FALL
            else:
                stance = False
            break
        s[1] += foot_height  # back to y

    write_record(out, s[0], s[1], s[2], s[3], t, steps, touchdowns, stance, foot_x, np.nan)
    return status


@nb.njit(cache=True, parallel=True)
def _exact_ground_batch(alpha_deg, stiffness, ps, prow, grounds, q, status, out):
    for i in nb.prange(alpha_deg.shape[0]):
        status[i] = exact_ground_record(alpha_deg[i], stiffness[i], ps[prow[i]], grounds, q, out[i])


def exact_ground_batch(alpha_deg, stiffness, p, grounds, q, status, out, prow=None):
    """:func:`~slipadapt.kernels.exact.exact_batch` over ground row ``q`` of ``grounds``."""
    from .euler import BATCH_CHUNK
    from .starts import per_start

    ps, prow = per_start(p, alpha_deg.shape[0], prow)
    with nb.parallel_chunksize(BATCH_CHUNK):
        _exact_ground_batch(alpha_deg, stiffness, ps, prow, grounds, int(q), status, out)
