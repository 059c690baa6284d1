"""Exact (continuous-time) SLIP episode (paper §2.1, after Seyfarth et al. 2003).

The same model as :mod:`slipadapt.kernels.euler`, solved without a fixed time
step:

* **Flight** is ballistic and solved in closed form. The touchdown time is the
  later root of y(t) = l0·sin α, the fall time the later root of y(t) = 0,
  both from the numerically stable form of the quadratic formula (no
  cancellation for either sign of vy). A root counts only if the body is
  strictly above that height just before it, so a body that leaves the
  ground below l0·sin α and never rises above it keeps falling.
* **Stance** is integrated in Cartesian coordinates with the explicit
  Dormand–Prince 8(5,3) method (DOP853, Hairer, Nørsett & Wanner), compiled
  with numba. Coefficients, error norm and step-size controller are those of
  :func:`scipy.integrate.solve_ivp` with ``method="DOP853"``, at
  rtol = :data:`RTOL` and atol = :data:`ATOL` (both 1e-12).
* **Events inside a stance step** (lift-off l = l0, fall y = 0) are located
  by bracketed root finding (Illinois regula falsi with bisection fallback)
  on τ ↦ g(Φ(τ)), where Φ(τ) is one DOP853 step of length τ from the start
  of the accepted step: an eighth-order accurate state anywhere inside the
  step, equal to the accepted step at its end. Φ also gives the trajectory
  rows on the dt grid.
* Lift-off counts only as a crossing l ↑ l0 after the leg compressed. In the
  first step of a stance (which starts at l = l0) the root is sought for
  (l − l0)/τ, whose limit at τ → 0 is dl/dt at touchdown (< 0), so the
  trivial root at the start of stance is never found. If the leg would not
  compress at touchdown (dl/dt ≥ 0, e.g. α > 90° at speed), it lifts off at
  once: touchdown and lift-off are recorded at the same instant.

An episode ends at a fall (y reaches 0 from above, in either phase) or at
t = duration. A start at or below ground (y0 ≤ 0) is a fall at t = 0.
"""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path
from typing import NamedTuple

import numba as nb
import numpy as np

from ..model.status import PHASE_FLIGHT, PHASE_STANCE, EpisodeEnd
from .euler import BATCH_CHUNK, write_record
from .layout import (
    N_TRAJ,
    P_DT,
    P_DURATION,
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

__all__ = ["ExactRun", "exact_episode", "exact_record", "exact_batch", "EVENT_KINDS", "RTOL", "ATOL"]

DEG = math.pi / 180.0
"""Degrees to radians, written as Python's math.radians does it."""

# Tolerances of the stance integration. rtol = atol = 1e-12 keeps the relative
# energy error of a 10 s episode at ~1e-11 (7e-12 worst over the 40 x 40
# (α, k) grid; tests/test_exact.py::test_energy_conserved_*,
# test_full_grid_fast_and_guarded), far inside the 1e-8 requirement.
RTOL = 1e-12
"""Relative tolerance of the DOP853 stance integration."""
ATOL = 1e-12
"""Absolute tolerance (m, m/s) of the DOP853 stance integration."""

# Event location stops once |g| ≤ EVENT_TOL·l0 (g = l − l0 or y), or the
# bracket has shrunk to a few ulps; the guards the tests check are 1e-9.
EVENT_TOL = 1e-14
EVENT_MAX_ITER = 100
_EPS = float(np.finfo(np.float64).eps)

# scipy's step-size controller (scipy.integrate._ivp.rk).
SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 10.0
ERROR_EXPONENT = -1.0 / 8.0  # error estimator order 7, plus one

# First stance step as a fraction of 1/ω = sqrt(m/k); the controller corrects
# it within a step or two, so only its order of magnitude matters.
H0_FRACTION = 0.02
H_MIN_FRACTION = 1e-10

# A grid row within GRID_TOL·dt before the end is left to the final-state row,
# so a 10 s episode at dt = 1 ms has rows t = 0 … 9.999 s plus t = 10 s.
GRID_TOL = 1e-6


def _dop853_coefficients():
    """scipy's table of the Dormand–Prince 8(5,3) coefficients (``scipy.integrate._ivp.dop853_coefficients``).

    The file holds numbers only and imports nothing but numpy; it is loaded
    on its own, because importing ``scipy.integrate`` for it took 0.3 s of
    every command's start.
    """
    spec = importlib.util.find_spec("scipy")
    path = Path(spec.origin).parent / "integrate" / "_ivp" / "dop853_coefficients.py"
    if not path.is_file():  # a scipy laid out otherwise: import it the ordinary way
        from scipy.integrate._ivp import dop853_coefficients

        return dop853_coefficients
    table = importlib.util.spec_from_file_location("_slipadapt_dop853_coefficients", path)
    module = importlib.util.module_from_spec(table)
    table.loader.exec_module(module)
    return module


_dop853 = _dop853_coefficients()
_N_STAGES = _dop853.N_STAGES
_A = np.ascontiguousarray(_dop853.A[:_N_STAGES, :_N_STAGES], dtype=np.float64)
_B = np.ascontiguousarray(_dop853.B, dtype=np.float64)
_E3 = np.ascontiguousarray(_dop853.E3, dtype=np.float64)
_E5 = np.ascontiguousarray(_dop853.E5, dtype=np.float64)

_TIME = int(EpisodeEnd.TIME)
_FALL = int(EpisodeEnd.FALL)

EV_TOUCHDOWN = 0
EV_LIFTOFF = 1
EV_FALL = 2
EVENT_KINDS = ("touchdown", "liftoff", "fall")
"""Names of the event codes, indexed by code."""

# Event functions for _locate.
_G_LIFTOFF = 0        # l − l0
_G_LIFTOFF_FIRST = 1  # (l − l0)/τ, first step of a stance
_G_FALL = 2           # y

_EVENT_CAPACITY = 512


class ExactRun(NamedTuple):
    """Result of :func:`exact_episode`.

    Attributes
    ----------
    status : int
        ``int(EpisodeEnd.TIME)`` (stable) or ``int(EpisodeEnd.FALL)``.
    events : list of (kind, t, x, y, vx, vy)
        Touchdowns, lift-offs and the fall in time order; kind is one of
        ``"touchdown"``, ``"liftoff"``, ``"fall"``; t in s, x, y in m,
        vx, vy in m/s.
    trajectory : numpy.ndarray or None
        Shape (rows, N_TRAJ), columns T_TIME … T_PHASE of ``layout``: rows at
        t = 0, dt, 2dt, … before the end, then the final state; None unless
        ``record=True``.
    """

    status: int
    events: list[tuple[str, float, float, float, float, float]]
    trajectory: np.ndarray | None


@nb.njit(cache=True, inline="always")
def _deriv(x, y, vx, vy, foot_x, l0, g, w):
    """Stance right-hand side: (ẋ, ẏ, v̇x, v̇y) with spring force k·(l0 − l) along the leg, w = k/m."""
    dx = x - foot_x
    leg = math.sqrt(dx * dx + y * y)
    # No clamp at l > l0: the smooth continuation keeps the step that holds
    # lift-off at full order; states past the root are never used.
    s = w * (l0 - leg) / leg
    return vx, vy, s * dx, s * y - g


@nb.njit(cache=True)
def _stages(s, h, K, tmp, foot_x, l0, g, w, new):
    """DOP853 stages 2 … 12 from ``s`` (K[0] = f(s) on entry) over step ``h``.

    Writes the eighth-order state to ``new``.
    """
    for st in range(1, _N_STAGES):
        for i in range(4):
            acc = 0.0
            for j in range(st):
                acc += _A[st, j] * K[j, i]
            tmp[i] = s[i] + h * acc
        K[st, 0], K[st, 1], K[st, 2], K[st, 3] = _deriv(
            tmp[0], tmp[1], tmp[2], tmp[3], foot_x, l0, g, w)
    for i in range(4):
        acc = 0.0
        for j in range(_N_STAGES):
            acc += _B[j] * K[j, i]
        new[i] = s[i] + h * acc


@nb.njit(cache=True)
def _error_norm(s, new, h, K):
    """scipy's DOP853 error norm of the step ``s`` → ``new`` (K[12] = f(new)); < 1 accepts."""
    e5 = 0.0
    e3 = 0.0
    for i in range(4):
        a5 = 0.0
        a3 = 0.0
        for j in range(_N_STAGES + 1):
            a5 += _E5[j] * K[j, i]
            a3 += _E3[j] * K[j, i]
        scale = ATOL + max(abs(s[i]), abs(new[i])) * RTOL
        e5 += (a5 / scale) ** 2
        e3 += (a3 / scale) ** 2
    if e5 == 0.0 and e3 == 0.0:
        return 0.0
    return abs(h) * e5 / math.sqrt((e5 + 0.01 * e3) * 4.0)


@nb.njit(cache=True)
def _partial(s, tau, K, Kp, tmp, foot_x, l0, g, w, new):
    """State Φ(τ): one DOP853 step of length ``tau`` from ``s`` (K[0] = f(s)), without touching ``K``."""
    for i in range(4):
        Kp[0, i] = K[0, i]
    _stages(s, tau, Kp, tmp, foot_x, l0, g, w, new)


@nb.njit(cache=True, inline="always")
def _event_g(kind, x, y, tau, foot_x, l0):
    """Event function ``kind`` at the body position (x, y) (m) reached τ (s) into the step, and the residual
    |g| of the stopping test."""
    if kind == _G_FALL:
        return y, abs(y)
    dx = x - foot_x
    r = math.sqrt(dx * dx + y * y) - l0
    if kind == _G_LIFTOFF_FIRST:
        return r / tau, abs(r)
    return r, abs(r)


@nb.njit(cache=True)
def _event_value(kind, s, tau, K, Kp, tmp, foot_x, l0, g, w, new):
    """Event function at Φ(τ) and the residual |g| used for the stopping test."""
    _partial(s, tau, K, Kp, tmp, foot_x, l0, g, w, new)
    return _event_g(kind, new[0], new[1], tau, foot_x, l0)


@nb.njit(cache=True, inline="always")
def _secant(a, b, fa, fb):
    """The next iterate inside the bracket (a, b): regula falsi, or the midpoint where it falls outside."""
    c = b - fb * (b - a) / (fb - fa)
    if not (a < c < b):
        c = 0.5 * (a + b)
    return c


@nb.njit(cache=True, inline="always")
def _bracket(a, b, fa, fb, c, fc, side):
    """The bracket (a, b, fa, fb, side) after the iterate c with event value fc (the Illinois rule)."""
    if (fc > 0.0) == (fb > 0.0):
        b, fb = c, fc
        if side == -1:
            fa *= 0.5
        side = -1
    else:
        a, fa = c, fc
        if side == 1:
            fb *= 0.5
        side = 1
    return a, b, fa, fb, side


@nb.njit(cache=True)
def _locate(kind, s, h, fa, fb, K, Kp, tmp, foot_x, l0, g, w, new):
    """Time τ in (0, h] of the sign change of event ``kind`` inside a step; ``new`` holds Φ(τ) on return.

    ``fa``, ``fb`` are the event function at τ = 0 and τ = h, of opposite
    signs (or fb = 0). Illinois regula falsi, bisecting whenever an iterate
    falls outside the bracket.
    """
    a = 0.0
    b = h
    best = h
    best_res = math.inf
    side = 0
    tol = EVENT_TOL * l0
    c = best
    for _ in range(EVENT_MAX_ITER):
        c = _secant(a, b, fa, fb)
        fc, res = _event_value(kind, s, c, K, Kp, tmp, foot_x, l0, g, w, new)
        if res < best_res:
            best, best_res = c, res
        if res <= tol:
            break
        a, b, fa, fb, side = _bracket(a, b, fa, fb, c, fc, side)
        if b - a <= 4.0 * _EPS * b:
            break
    if best != c:  # new holds Φ(c); where c is the best iterate that is already Φ(best), bit for bit
        _partial(s, best, K, Kp, tmp, foot_x, l0, g, w, new)
    return best


@nb.njit(cache=True, inline="always")
def _flight_event(s, y_td, g, rem):
    """The end of a ballistic flight from state ``s``: (τ in s, event kind), the first of touchdown at
    ``y_td``, a fall, or −1 for none within ``rem`` (then τ = rem)."""
    tau_td = _descent_time(s[1] - y_td, s[3], g)
    tau_fall = _descent_time(s[1], s[3], g)
    kind = -1
    tau = rem
    if tau_fall <= rem and tau_fall <= tau_td:
        tau = tau_fall
        kind = EV_FALL
    elif tau_td < rem:
        tau = tau_td
        kind = EV_TOUCHDOWN
    return tau, kind


@nb.njit(cache=True, inline="always")
def _fly(s, tau, g):
    """Move state ``s`` along its parabola for τ seconds (vx is constant)."""
    s[0] += s[2] * tau
    s[1] += s[3] * tau - 0.5 * g * tau * tau
    s[3] -= g * tau


@nb.njit(cache=True, inline="always")
def _touch_down(s, y_td, foot_dx, l0):
    """Put the body at the touchdown height (the flight's root, by construction: the leg has rest length
    exactly) and return (foot x, dl/dt at touchdown)."""
    s[1] = y_td
    foot_x = s[0] + foot_dx
    return foot_x, ((s[0] - foot_x) * s[2] + s[1] * s[3]) / l0


@nb.njit(cache=True, inline="always")
def _shrink(err):
    """Factor on a rejected step (scipy's controller)."""
    return max(MIN_FACTOR, SAFETY * err ** ERROR_EXPONENT)


@nb.njit(cache=True, inline="always")
def _grow(err, rejected):
    """Factor on the step after an accepted one (scipy's controller; at most 1 right after a rejection)."""
    if err == 0.0:
        factor = MAX_FACTOR
    else:
        factor = min(MAX_FACTOR, SAFETY * err ** ERROR_EXPONENT)
    if rejected:
        factor = min(1.0, factor)
    return factor


@nb.njit(cache=True, inline="always")
def _descent_time(d, v, g):
    """Time τ > 0 (s) at which a ballistic body descends through a level d (m) below it, vertical speed v (m/s).

    The later root of d + v·τ − g·τ²/2 = 0, with the body strictly above the
    level just before it; inf if there is none.
    """
    if d <= 0.0 and v <= 0.0:
        return math.inf
    disc = v * v + 2.0 * g * d
    if disc <= 0.0:
        return math.inf
    sq = math.sqrt(disc)
    # Stable quadratic formula: (v + sq)/g for v ≥ 0, else the equal 2d/(sq − v).
    if v >= 0.0:
        if g <= 0.0:
            return math.inf
        return (v + sq) / g
    return 2.0 * d / (sq - v)


@nb.njit(cache=True, inline="always")
def _row(traj, row, t, x, y, vx, vy, phase):
    traj[row, T_TIME] = t
    traj[row, T_X] = x
    traj[row, T_Y] = y
    traj[row, T_VX] = vx
    traj[row, T_VY] = vy
    traj[row, T_PHASE] = phase


@nb.njit(cache=True, inline="always")
def _event(ev, n_ev, kind, t, x, y, vx, vy):
    """Append an event row; returns the new count, or -1 when ``ev`` is full.

    An ``ev`` of 0 rows keeps no events and only counts them.
    """
    if ev.shape[0] == 0:
        return n_ev + 1
    if n_ev >= ev.shape[0]:
        return -1
    ev[n_ev, 0] = kind
    ev[n_ev, 1] = t
    ev[n_ev, 2] = x
    ev[n_ev, 3] = y
    ev[n_ev, 4] = vx
    ev[n_ev, 5] = vy
    return n_ev + 1


@nb.njit(cache=True)
def _exact_kernel(alpha_deg, stiffness, p, out, record, traj, ev):
    """One exact episode (§2.1), written to ``out``, ``traj`` (if ``record``) and ``ev``.

    Returns (status, trajectory rows, event rows); the event count is −1 if
    ``ev`` was too small, and then ``out`` is not filled.
    """
    l0 = p[P_REST_LENGTH]
    g = p[P_GRAVITY]
    dt = p[P_DT]
    t_end = p[P_DURATION]
    w = stiffness / p[P_MASS]
    a = alpha_deg * DEG
    y_td = l0 * math.sin(a)
    foot_dx = l0 * math.cos(a)
    h0 = H0_FRACTION / math.sqrt(w)
    h_min = H_MIN_FRACTION * h0
    t_grid_stop = t_end - GRID_TOL * dt

    s = np.empty(4)
    new = np.empty(4)
    q = np.empty(4)
    tmp = np.empty(4)
    K = np.empty((_N_STAGES + 1, 4))
    Kp = np.empty((_N_STAGES + 1, 4))
    s[0], s[1], s[2], s[3] = p[P_X0], p[P_Y0], p[P_VX0], p[P_VY0]

    t = 0.0
    stance = False
    foot_x = np.nan
    steps = 0
    touchdowns = 0
    n_ev = 0
    n_rows = 0
    gi = 1
    status = _TIME
    if record:
        _row(traj, 0, 0.0, s[0], s[1], s[2], s[3], PHASE_FLIGHT)
        n_rows = 1

    if s[1] <= 0.0:
        status = _FALL
        n_ev = _event(ev, n_ev, EV_FALL, t, s[0], s[1], s[2], s[3])

    while status == _TIME and t < t_end:
        # ---- flight, closed form ----
        tau, kind = _flight_event(s, y_td, g, t_end - t)
        if record:
            while gi * dt <= t + tau and gi * dt < t_grid_stop:
                u = gi * dt - t
                _row(traj, n_rows, gi * dt, s[0] + s[2] * u,
                     s[1] + s[3] * u - 0.5 * g * u * u, s[2], s[3] - g * u,
                     PHASE_FLIGHT)
                n_rows += 1
                gi += 1
        _fly(s, tau, g)
        if kind == -1:
            t = t_end
            break
        t += tau
        if kind == EV_FALL:
            s[1] = 0.0  # the root, by construction
            status = _FALL
            n_ev = _event(ev, n_ev, EV_FALL, t, s[0], s[1], s[2], s[3])
            break
        foot_x, ldot = _touch_down(s, y_td, foot_dx, l0)
        touchdowns += 1
        n_ev = _event(ev, n_ev, EV_TOUCHDOWN, t, s[0], s[1], s[2], s[3])
        if n_ev < 0:
            break
        if ldot >= 0.0:
            # The leg would extend at once: a stance of zero length.
            n_ev = _event(ev, n_ev, EV_LIFTOFF, t, s[0], s[1], s[2], s[3])
            if n_ev < 0:
                break
            continue

        # ---- stance, DOP853 ----
        stance = True
        K[0, 0], K[0, 1], K[0, 2], K[0, 3] = _deriv(
            s[0], s[1], s[2], s[3], foot_x, l0, g, w)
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
            # Steps below H_MIN_FRACTION·h0 are accepted whatever their error
            # (where scipy would stop with "step size too small"), so time always
            # advances; the error is ~h^8 for the smooth stance field, so this
            # only matters near the singular l = 0.
            if err >= 1.0 and h > h_min:
                h *= _shrink(err)
                rejected = True
                continue
            steps += 1
            dxn = new[0] - foot_x
            r_new = math.sqrt(dxn * dxn + new[1] * new[1]) - l0
            y_new = new[1]
            kind = -1
            tau = h
            if y_new <= 0.0:
                tau = _locate(_G_FALL, s, h, s[1], y_new, K, Kp, tmp,
                              foot_x, l0, g, w, new)
                kind = EV_FALL
            if r_new >= 0.0:
                if first:
                    tau_lo = _locate(_G_LIFTOFF_FIRST, s, h, ldot, r_new / h, K, Kp,
                                     tmp, foot_x, l0, g, w, q)
                else:
                    dxs = s[0] - foot_x
                    r_old = math.sqrt(dxs * dxs + s[1] * s[1]) - l0
                    tau_lo = _locate(_G_LIFTOFF, s, h, r_old, r_new, K, Kp,
                                     tmp, foot_x, l0, g, w, q)
                if kind == -1 or tau_lo < tau:
                    tau = tau_lo
                    kind = EV_LIFTOFF
                    new[:] = q
            if record:
                while gi * dt <= t + tau and gi * dt < t_grid_stop:
                    _partial(s, gi * dt - t, K, Kp, tmp, foot_x, l0, g, w, q)
                    _row(traj, n_rows, gi * dt, q[0], q[1], q[2], q[3], PHASE_STANCE)
                    n_rows += 1
                    gi += 1
            s[:] = new
            if kind == -1:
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
            if kind == EV_FALL:
                status = _FALL
                n_ev = _event(ev, n_ev, EV_FALL, t, s[0], s[1], s[2], s[3])
            else:
                stance = False
                n_ev = _event(ev, n_ev, EV_LIFTOFF, t, s[0], s[1], s[2], s[3])
            break
        if n_ev < 0:
            break

    if n_ev < 0:
        return status, n_rows, -1
    if record:
        _row(traj, n_rows, t, s[0], s[1], s[2], s[3],
             PHASE_STANCE if stance else PHASE_FLIGHT)
        n_rows += 1
    write_record(out, s[0], s[1], s[2], s[3], t, steps, touchdowns, stance, foot_x, np.nan)
    return status, n_rows, n_ev


@nb.njit(cache=True)
def exact_record(alpha_deg, stiffness, p, out):
    """One exact episode (§2.1) that writes only its record into ``out``; returns its :class:`EpisodeEnd` code.

    The same episode as :func:`exact_episode`, with no trajectory and no
    event list, for the lifetime engines. The path length (``O_PATH``) is not
    tracked and is NaN.
    """
    status, _, _ = _exact_kernel(alpha_deg, stiffness, p, out, False, np.empty((0, N_TRAJ)), np.empty((0, 6)))
    return status


@nb.njit(cache=True, parallel=True)
def _exact_batch(alpha_deg, stiffness, ps, prow, status, out):
    for i in nb.prange(alpha_deg.shape[0]):
        status[i] = exact_record(alpha_deg[i], stiffness[i], ps[prow[i]], out[i])


def exact_batch(alpha_deg, stiffness, p, status, out, prow=None):
    """Run independent exact episodes ``alpha_deg[i], stiffness[i]`` in parallel, as
    :func:`~slipadapt.kernels.euler.euler_batch` does for Euler (``p`` and ``prow`` likewise)."""
    ps, prow = per_start(p, alpha_deg.shape[0], prow)
    with nb.parallel_chunksize(BATCH_CHUNK):
        _exact_batch(alpha_deg, stiffness, ps, prow, status, out)


def exact_episode(alpha_deg: float, stiffness: float, p: np.ndarray, out: np.ndarray,
                  record: bool = False) -> ExactRun:
    """Run one exact SLIP episode (§2.1) from the start state in ``p``.

    Parameters
    ----------
    alpha_deg : float
        Attack angle α, degrees from the ground (90° = vertical leg), 0 < α < 180.
    stiffness : float
        Leg stiffness k, N/m, > 0.
    p : numpy.ndarray
        Parameter array of :meth:`slipadapt.params.SLIPParams.as_array`.
    out : numpy.ndarray
        float64 array of length ``N_OUT``; receives the record at the ``O_*``
        slots of :mod:`slipadapt.kernels.layout`: distance x (m), end time
        (s), accepted stance integration steps (flight counts 0), touchdowns,
        final x, y (m), vx, vy (m/s), 1.0 if it ended in stance, last foot x
        (m, NaN if it never touched down).
    record : bool
        Also return the trajectory sampled at t = 0, dt, 2dt, … (dt = p[P_DT])
        plus the final state.

    Returns
    -------
    ExactRun
        Status code (:class:`EpisodeEnd`), events and optional trajectory.
    """
    n_grid = int(math.floor(p[P_DURATION] / p[P_DT])) + 2 if record else 1
    traj = np.empty((n_grid, N_TRAJ))
    capacity = _EVENT_CAPACITY
    while True:
        ev = np.empty((capacity, 6))
        status, n_rows, n_ev = _exact_kernel(float(alpha_deg), float(stiffness), p, out,
                                             bool(record), traj, ev)
        if n_ev >= 0:
            break
        capacity *= 4
    events = [(EVENT_KINDS[int(e[0])], float(e[1]), float(e[2]), float(e[3]),
               float(e[4]), float(e[5])) for e in ev[:n_ev]]
    return ExactRun(int(status), events, traj[:n_rows].copy() if record else None)
