"""One stride of the SLIP, apex to apex: the kernel of the apex return map (issue 15).

From an apex (x = 0, height y, forward speed vx, vy = 0) the body flies to
touchdown at y = l0·sin α, runs one stance and flies to its next apex. The
next apex height is P(y); Seyfarth et al. (2002) call y ↦ P(y) at fixed
energy the apex return map.

* :func:`exact_stride` is the stride of :mod:`~slipadapt.kernels.exact`:
  the same closed-form flight, the same DOP853 stance steps (its step-size
  control sees the four state components only, so the steps are the
  episode's) and the same event location. Alongside the state it carries
  ξ = ∂z/∂y, the variational equations ξ̇ = Df(z)·ξ, started at touchdown
  from the apex's (0, 0, dvx/dy, dvy/dy) and corrected at lift-off for the
  moving event time (the saltation term f·dt_lo/dy), so the map's slope
  P′(y) comes out of one integration.
* :func:`euler_stride` is the paper's Forward Euler
  (:func:`~slipadapt.kernels.euler._step`) from the apex to the first flight
  step after lift-off with vy ≤ 0: the highest sample of that flight.
  Euler does not conserve energy, so its "next apex" carries a different
  energy; it has no slope (NaN).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..model.status import StrideEnd
from .euler import _setup, _step
from .exact import (
    _A,
    _B,
    _G_FALL,
    _G_LIFTOFF,
    _G_LIFTOFF_FIRST,
    _N_STAGES,
    DEG,
    H0_FRACTION,
    H_MIN_FRACTION,
    _descent_time,
    _error_norm,
    _grow,
    _locate,
    _shrink,
)
from .layout import (
    N_STRIDE,
    P_DURATION,
    P_GRAVITY,
    P_MASS,
    P_REST_LENGTH,
    S_ADVANCE,
    S_APEX_VX,
    S_APEX_Y,
    S_SLOPE,
    S_STEPS,
    S_TIME,
)

__all__ = ["exact_stride", "euler_stride", "stride_batch"]

_APEX = int(StrideEnd.APEX)
_FALL = int(StrideEnd.FALL)
_NO_TOUCHDOWN = int(StrideEnd.NO_TOUCHDOWN)
_LIFTOFF_DOWN = int(StrideEnd.LIFTOFF_DOWN)
_BACKWARDS = int(StrideEnd.BACKWARDS)
_NO_LIFTOFF = int(StrideEnd.NO_LIFTOFF)

_NZ = 8  # the state (x, y, vx, vy) and its derivative ξ along the apex height


@nb.njit(cache=True, inline="always")
def _deriv8(z, foot_x, l0, g, w, K, row):
    """Stance field at ``z`` into ``K[row]``: the state's (as :func:`exact._deriv`) and ξ̇ = Df·ξ."""
    dx = z[0] - foot_x
    y = z[1]
    leg = math.sqrt(dx * dx + y * y)
    s = w * (l0 - leg) / leg
    K[row, 0] = z[2]
    K[row, 1] = z[3]
    K[row, 2] = s * dx
    K[row, 3] = s * y - g
    c = w * l0 / (leg * leg * leg)
    jxx = s - c * dx * dx
    jxy = -c * dx * y
    jyy = s - c * y * y
    K[row, 4] = z[6]
    K[row, 5] = z[7]
    K[row, 6] = jxx * z[4] + jxy * z[5]
    K[row, 7] = jxy * z[4] + jyy * z[5]


@nb.njit(cache=True)
def _stages8(s, h, K, tmp, foot_x, l0, g, w, new):
    """DOP853 stages 2 … 12 of the augmented state (K[0] = f(s) on entry); the eighth-order state to ``new``.

    The state's components are computed with the operations of
    :func:`exact._stages`, so they are the episode's to the last bit.
    """
    for st in range(1, _N_STAGES):
        for i in range(_NZ):
            acc = 0.0
            for j in range(st):
                acc += _A[st, j] * K[j, i]
            tmp[i] = s[i] + h * acc
        _deriv8(tmp, foot_x, l0, g, w, K, st)
    for i in range(_NZ):
        acc = 0.0
        for j in range(_N_STAGES):
            acc += _B[j] * K[j, i]
        new[i] = s[i] + h * acc


@nb.njit(cache=True)
def _empty(out):
    for i in range(N_STRIDE):
        out[i] = np.nan


@nb.njit(cache=True)
def exact_stride(alpha_deg, stiffness, y, vx, dvx, p, out):
    """One exact stride from the apex (0, ``y``, ``vx``, 0); the record into ``out``, a :class:`StrideEnd` code back.

    Parameters: attack angle in degrees from the ground, stiffness in N/m,
    apex height in m, forward speed in m/s, ``dvx`` = dvx/dy along which the
    slope is taken (−g/vx at fixed energy; 0 at fixed speed), ``p`` the
    array of :meth:`SLIPParams.as_array` (l0, g, m; its duration caps the
    stance), ``out`` a float64 array of length ``N_STRIDE`` (slots ``S_*``).
    Slots not reached are NaN; ``S_TIME`` of a failed stride is the time of its failure (the fall, or
    the lift-off that ends it).
    """
    _empty(out)
    l0 = p[P_REST_LENGTH]
    g = p[P_GRAVITY]
    w = stiffness / p[P_MASS]
    a = alpha_deg * DEG
    y_td = l0 * math.sin(a)
    foot_dx = l0 * math.cos(a)
    tau_td = _descent_time(y - y_td, 0.0, g)
    if not tau_td < math.inf:
        out[S_TIME] = _descent_time(y, 0.0, g)  # the fall from the apex
        return _NO_TOUCHDOWN
    # Flight to touchdown (exact._fly from vy = 0), the foot put down at l0·cos α ahead.
    z = np.empty(_NZ)
    new = np.empty(_NZ)
    q = np.empty(_NZ)
    tmp = np.empty(_NZ)
    K = np.empty((_N_STAGES + 1, _NZ))
    Kp = np.empty((_N_STAGES + 1, _NZ))
    z[0] = vx * tau_td
    z[1] = y_td
    z[2] = vx
    z[3] = 0.0 - g * tau_td
    foot_x = z[0] + foot_dx
    # ξ in foot-relative position: the foot moves with the body, so ∂(x − foot)/∂y = 0;
    # vy_td = −g·τ_td with τ_td = sqrt(2(y − y_td)/g), so ∂vy_td/∂y = −1/τ_td.
    z[4] = 0.0
    z[5] = 0.0
    z[6] = dvx
    z[7] = -1.0 / tau_td
    ldot = ((z[0] - foot_x) * z[2] + z[1] * z[3]) / l0
    if ldot >= 0.0:
        out[S_TIME] = tau_td
        return _LIFTOFF_DOWN  # the leg would not compress: it leaves at once, still descending

    h0 = H0_FRACTION / math.sqrt(w)
    h_min = H_MIN_FRACTION * h0
    t_end = p[P_DURATION]
    _deriv8(z, foot_x, l0, g, w, K, 0)
    t = 0.0
    h = h0
    first = True
    rejected = False
    steps = 0
    while True:
        rem = t_end - t
        last = h >= rem
        if last:
            h = rem
        _stages8(z, h, K, tmp, foot_x, l0, g, w, new)
        _deriv8(new, foot_x, l0, g, w, K, _N_STAGES)
        err = _error_norm(z, new, h, K)
        if err >= 1.0 and h > h_min:
            h *= _shrink(err)
            rejected = True
            continue
        steps += 1
        dxn = new[0] - foot_x
        r_new = math.sqrt(dxn * dxn + new[1] * new[1]) - l0
        kind = -1
        tau = h
        if new[1] <= 0.0:
            tau = _locate(_G_FALL, z, h, z[1], new[1], K, Kp, tmp, foot_x, l0, g, w, q)
            kind = _FALL
        if r_new >= 0.0:
            if first:
                tau_lo = _locate(_G_LIFTOFF_FIRST, z, h, ldot, r_new / h, K, Kp, tmp, foot_x, l0, g, w, q)
            else:
                dxs = z[0] - foot_x
                r_old = math.sqrt(dxs * dxs + z[1] * z[1]) - l0
                tau_lo = _locate(_G_LIFTOFF, z, h, r_old, r_new, K, Kp, tmp, foot_x, l0, g, w, q)
            if kind == -1 or tau_lo < tau:
                tau = tau_lo
                kind = _APEX
        if kind == -1:
            for i in range(_NZ):
                z[i] = new[i]
            if last:
                out[S_STEPS] = steps
                return _NO_LIFTOFF
            t += h
            for i in range(_NZ):
                K[0, i] = K[_N_STAGES, i]
            first = False
            h *= _grow(err, rejected)
            rejected = False
            continue
        t += tau
        out[S_STEPS] = steps
        if kind == _FALL:
            out[S_TIME] = tau_td + t
            return _FALL
        for i in range(_NZ):
            Kp[0, i] = K[0, i]
        _stages8(z, tau, Kp, tmp, foot_x, l0, g, w, new)
        break

    x_lo, y_lo, vx_lo, vy_lo = new[0], new[1], new[2], new[3]
    out[S_TIME] = tau_td + t
    if vy_lo <= 0.0:
        return _LIFTOFF_DOWN
    if vx_lo <= 0.0:
        return _BACKWARDS
    # Saltation at lift-off (l = l0): the event time moves with y, dt_lo/dy = −∇l·ξ / (dl/dt),
    # and there the spring is slack, so the field is (vx, vy, 0, −g).
    dx = x_lo - foot_x
    dt_lo = -(dx * new[4] + y_lo * new[5]) / (dx * vx_lo + y_lo * vy_lo)
    dy_lo = new[5] + vy_lo * dt_lo
    dvy_lo = new[7] - g * dt_lo
    rise = vy_lo / g
    out[S_APEX_Y] = y_lo + 0.5 * vy_lo * rise
    out[S_APEX_VX] = vx_lo
    out[S_TIME] = tau_td + t + rise
    out[S_ADVANCE] = x_lo + vx_lo * rise
    out[S_SLOPE] = dy_lo + vy_lo * dvy_lo / g
    return _APEX


@nb.njit(cache=True)
def euler_stride(alpha_deg, stiffness, y, vx, p, out):
    """One Forward-Euler stride (the episode's :func:`~slipadapt.kernels.euler._step` at dt = p[P_DT]) from the
    apex (0, ``y``, ``vx``, 0) to the highest sample of the next flight; arguments as :func:`exact_stride`."""
    _empty(out)
    l0, g, dt, w, y_td, foot_dx = _setup(alpha_deg, stiffness, p)
    if not y > y_td:
        out[S_TIME] = _descent_time(y, 0.0, g)
        return _NO_TOUCHDOWN
    n_max = int(round(p[P_DURATION] / dt))
    x = 0.0
    vy = 0.0
    stance = False
    foot_x = np.nan
    leg = l0
    lifted = False
    for i in range(n_max):
        was_stance = stance
        x, y, vx, vy, stance, foot_x, leg, fell, touched = _step(
            x, y, vx, vy, stance, foot_x, leg, l0, g, dt, w, y_td, foot_dx)
        out[S_STEPS] = i + 1
        if fell:
            out[S_TIME] = (i + 1) * dt
            return _FALL
        if was_stance and not stance:
            out[S_TIME] = (i + 1) * dt
            if vy <= 0.0:
                return _LIFTOFF_DOWN
            if vx <= 0.0:
                return _BACKWARDS
            lifted = True
        elif lifted and vy <= 0.0:
            out[S_APEX_Y] = y
            out[S_APEX_VX] = vx
            out[S_TIME] = (i + 1) * dt
            out[S_ADVANCE] = x
            return _APEX
    return _NO_LIFTOFF


@nb.njit(cache=True, parallel=True)
def _stride_batch(exact, alpha_deg, stiffness, y, vx, dvx, p, codes, out):
    for i in nb.prange(y.shape[0]):
        if exact:
            codes[i] = exact_stride(alpha_deg[i], stiffness[i], y[i], vx[i], dvx[i], p, out[i])
        else:
            codes[i] = euler_stride(alpha_deg[i], stiffness[i], y[i], vx[i], p, out[i])


def stride_batch(exact, alpha_deg, stiffness, y, vx, dvx, p, codes, out):
    """Independent strides ``i`` (α, k, apex y, vx, dvx/dy per element) in parallel, exact or Euler.

    ``codes`` (int64) receives the :class:`StrideEnd` codes, ``out`` (float64,
    shape (n, N_STRIDE)) the records; each stride writes only its own row.
    """
    with nb.parallel_chunksize(16):
        _stride_batch(bool(exact), alpha_deg, stiffness, y, vx, dvx, p, codes, out)
