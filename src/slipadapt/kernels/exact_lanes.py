"""Exact lifetimes in lanes: :data:`LANES` exact episodes advance together, their stance stages in SIMD.

An exact episode (:mod:`~slipadapt.kernels.exact`) spends its time in the
stages of its DOP853 stance steps and event searches: eleven evaluations of
the spring force, each waiting on the last, so one episode keeps a core's
arithmetic units mostly idle. Here a task keeps :data:`LANES` episodes in
flight, each in a lane, written as a state machine that stops wherever the
scalar kernel would evaluate the stages (a trial step, an iterate of the
event search, its final state): every pass, :func:`evaluate` computes those
stages for all lanes at once with a lane loop the compiler vectorises, and
each lane then goes on, in scalar code, to its next evaluation. The flights
are closed-form and take no evaluation.

Each lane performs exactly the floating-point operations of
:func:`~slipadapt.kernels.exact.exact_record` in the same order (the same
helpers where they are not the stages; the stages with the same sums in the
same order, and no fused multiply-adds), so an episode's record is bit for
bit the scalar kernel's (``tests/test_exact_lanes.py``), and so are the
lifetimes, which follow the same bookkeeping as the Euler lanes
(:mod:`~slipadapt.kernels.lane_lifetimes`).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..model.integrators import EXACT_CODE
from ..model.status import EpisodeEnd
from .exact import (
    _A,
    _B,
    _E3,
    _E5,
    _EPS,
    _G_FALL,
    _G_LIFTOFF,
    _G_LIFTOFF_FIRST,
    _N_STAGES,
    ATOL,
    DEG,
    EVENT_MAX_ITER,
    EVENT_TOL,
    H0_FRACTION,
    H_MIN_FRACTION,
    RTOL,
    _bracket,
    _deriv,
    _event_g,
    _flight_event,
    _fly,
    _grow,
    _secant,
    _shrink,
    _touch_down,
)
from .exact import EV_FALL as _EV_FALL
from .lane_lifetimes import (
    B_ALPHA,
    B_START,
    B_STIFFNESS,
    DRAIN_LANES,
    LANES,
    STATS,
    drain,
    finished,
    new_book,
    next_episode,
)
from .layout import (
    N_LOG,
    N_OUT,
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
    P_DURATION,
    P_GRAVITY,
    P_MASS,
    P_REST_LENGTH,
    P_VX0,
    P_VY0,
    P_X0,
    P_Y0,
)
from .learning import CACHE_ROWS, compiled_for, deal, episode_distance, is_user_rule, memo_rows
from .memo import N_MEMO_VALUES, capacity, new_memos
from .starts import per_start

# columns of a lane's scalar state E[lane, column] (its state s, foot x, k/m and request live in the
# evaluation's rows X0, FOOT, W and H); E_NEW … E_NEW + 3 hold its step's new state and E_F_NEW … E_F_NEW + 3
# f of that state
(E_T, E_STEPS, E_TOUCH, E_STANCE, E_STATUS, E_YTD, E_FDX, E_H0, E_HMIN, E_H, E_FIRST, E_REJECTED, E_LAST, E_ERR,
 E_LDOT, E_RNEW, E_KIND, E_TAU, E_PHASE, E_LKIND, E_LA, E_LB, E_LFA, E_LFB, E_LBEST, E_LBEST_RES, E_LSIDE,
 E_LITER) = range(28)
E_NEW = 28
E_F_NEW = 32
N_E = 36
OUT_ERR = 4
"""Row of an evaluation's OUT (rows 0–3: the eighth-order state) that holds the step's error norm."""

# phases of a lane
PH_DONE = 0.0  # no episode, or its episode has ended
PH_STEP = 1.0  # a trial step waits for its stages
PH_LOCATE = 2.0  # an iterate of the event search waits for its state
PH_FINAL = 3.0  # the event search's final state waits

_TIME = int(EpisodeEnd.TIME)
_FALL = int(EpisodeEnd.FALL)
_jit = nb.njit(cache=True, error_model="numpy")
_jit_inline = nb.njit(cache=True, error_model="numpy", inline="always")


@_jit
def evaluate(X0, H, FOOT, W, KS, ACC, OUT, l0, g):
    """One DOP853 step for every lane at once, as :func:`~slipadapt.kernels.exact._stages`,
    :func:`~slipadapt.kernels.exact._deriv` and :func:`~slipadapt.kernels.exact._error_norm` compute it
    for one.

    Lane j starts from X0[:, j] with KS[0, :, j] = f(X0[:, j]) over a step of
    H[j] (s), with foot x FOOT[j] (m) and k/m = W[j] (1/s²). Its stages 2 … 12
    go to KS[1:12, :, j], its eighth-order state to OUT[:, j], f of that state
    to KS[12, :, j] and the step's error norm to OUT[OUT_ERR, j]. Every loop over lanes
    is innermost and reads and writes whole rows (``ACC`` and the flat views are
    scratch), so the compiler vectorises it; each lane's sums are taken in the
    scalar kernel's order.

    Terms whose coefficient is zero (20 of the 78 stage terms, 5 of the 13 in
    each error estimate) are left out, which changes no bit: each sum starts at
    +0.0 and a sum of round-to-nearest additions that starts at +0.0 is never
    −0.0, so adding 0·k (±0.0 for finite k) gives it back unchanged. The
    evaluation took a third less time (2.8 → 1.9 µs for 16 lanes, AMD EPYC
    Zen 3, 2026-12-16).
    """
    n = X0.shape[1]
    m = 4 * n
    flat = KS.reshape(KS.shape[0], m)
    for st in range(1, _N_STAGES + 1):
        coef = _B if st == _N_STAGES else _A[st]
        a0 = coef[0]
        for e in range(m):
            ACC[e] = 0.0 + a0 * flat[0, e]
        for jj in range(1, st):
            a = coef[jj]
            if a == 0.0:
                continue
            for e in range(m):
                ACC[e] += a * flat[jj, e]
        for j in range(n):
            h = H[j]
            x = X0[0, j] + h * ACC[j]
            y = X0[1, j] + h * ACC[n + j]
            vx = X0[2, j] + h * ACC[2 * n + j]
            vy = X0[3, j] + h * ACC[3 * n + j]
            if st == _N_STAGES:
                OUT[0, j] = x
                OUT[1, j] = y
                OUT[2, j] = vx
                OUT[3, j] = vy
            dx = x - FOOT[j]
            leg = math.sqrt(dx * dx + y * y)
            s = W[j] * (l0 - leg) / leg
            KS[st, 0, j] = vx
            KS[st, 1, j] = vy
            KS[st, 2, j] = s * dx
            KS[st, 3, j] = s * y - g
    # the error norm, lanes innermost: ACC[:n] and ACC[n:2n] take each component's fifth- and
    # third-order sums, ACC[2n:3n] and ACC[3n:] the sums of their squares over the components
    for j in range(n):
        ACC[2 * n + j] = 0.0
        ACC[3 * n + j] = 0.0
    for i in range(4):
        for j in range(2 * n):
            ACC[j] = 0.0
        for jj in range(_N_STAGES + 1):
            c5 = _E5[jj]
            c3 = _E3[jj]
            if c5 != 0.0:
                for j in range(n):
                    ACC[j] += c5 * KS[jj, i, j]
            if c3 != 0.0:
                for j in range(n):
                    ACC[n + j] += c3 * KS[jj, i, j]
        for j in range(n):
            scale = ATOL + max(abs(X0[i, j]), abs(OUT[i, j])) * RTOL
            ACC[2 * n + j] += (ACC[j] / scale) ** 2
            ACC[3 * n + j] += (ACC[n + j] / scale) ** 2
    for j in range(n):
        e5 = ACC[2 * n + j]
        e3 = ACC[3 * n + j]
        OUT[OUT_ERR, j] = 0.0 if (e5 == 0.0 and e3 == 0.0) else abs(H[j]) * e5 / math.sqrt((e5 + 0.01 * e3) * 4.0)


@_jit_inline
def _issue_step(E, H, j, t_end):
    """Ask for lane ``j``'s next trial step (shortened to the episode's end if it would pass it)."""
    h = E[j, E_H]
    rem = t_end - E[j, E_T]
    last = h >= rem
    if last:
        h = rem
    E[j, E_H] = h
    E[j, E_LAST] = 1.0 if last else 0.0
    H[j] = h
    E[j, E_PHASE] = PH_STEP


@_jit_inline
def _fly_on(E, X0, H, FOOT, W, KS, j, l0, g, t_end):
    """Flights of lane ``j`` in closed form until its next stance (which asks for a step) or the episode's end."""
    s = X0[:, j]
    while E[j, E_STATUS] == _TIME and E[j, E_T] < t_end:
        tau, kind = _flight_event(s, E[j, E_YTD], g, t_end - E[j, E_T])
        _fly(s, tau, g)
        if kind == -1:
            E[j, E_T] = t_end
            break
        E[j, E_T] += tau
        if kind == _EV_FALL:
            s[1] = 0.0  # the root, by construction
            E[j, E_STATUS] = _FALL
            break
        foot_x, ldot = _touch_down(s, E[j, E_YTD], E[j, E_FDX], l0)
        FOOT[j] = foot_x
        E[j, E_TOUCH] += 1.0
        if ldot >= 0.0:
            continue  # the leg would extend at once: a stance of zero length
        E[j, E_STANCE] = 1.0
        E[j, E_LDOT] = ldot
        KS[0, 0, j], KS[0, 1, j], KS[0, 2, j], KS[0, 3, j] = _deriv(s[0], s[1], s[2], s[3], foot_x, l0, g,
                                                                      W[j])
        E[j, E_H] = E[j, E_H0]
        E[j, E_FIRST] = 1.0
        E[j, E_REJECTED] = 0.0
        _issue_step(E, H, j, t_end)
        return
    E[j, E_PHASE] = PH_DONE


@_jit_inline
def begin(E, X0, H, FOOT, W, KS, j, alpha_deg, stiffness, p):
    """Start lane ``j``'s exact episode at (α in degrees, k in N/m) from the start state of ``p``."""
    l0 = p[P_REST_LENGTH]
    w = stiffness / p[P_MASS]
    a = alpha_deg * DEG
    W[j] = w
    E[j, E_YTD] = l0 * math.sin(a)
    E[j, E_FDX] = l0 * math.cos(a)
    h0 = H0_FRACTION / math.sqrt(w)
    E[j, E_H0] = h0
    E[j, E_HMIN] = H_MIN_FRACTION * h0
    X0[0, j], X0[1, j], X0[2, j], X0[3, j] = p[P_X0], p[P_Y0], p[P_VX0], p[P_VY0]
    E[j, E_T] = 0.0
    E[j, E_STANCE] = 0.0
    FOOT[j] = np.nan
    E[j, E_STEPS] = 0.0
    E[j, E_TOUCH] = 0.0
    E[j, E_STATUS] = _TIME
    if X0[1, j] <= 0.0:
        E[j, E_STATUS] = _FALL
        E[j, E_PHASE] = PH_DONE
        return
    _fly_on(E, X0, H, FOOT, W, KS, j, l0, p[P_GRAVITY], p[P_DURATION])


@_jit_inline
def _start_locate(E, H, j, kind, fa, fb):
    """Begin the event search of ``kind`` inside lane ``j``'s accepted step (``_locate``): ask for the first iterate."""
    h = E[j, E_H]
    E[j, E_LKIND] = kind
    E[j, E_LA] = 0.0
    E[j, E_LB] = h
    E[j, E_LFA] = fa
    E[j, E_LFB] = fb
    E[j, E_LBEST] = h
    E[j, E_LBEST_RES] = math.inf
    E[j, E_LSIDE] = 0.0
    E[j, E_LITER] = 0.0
    H[j] = _secant(0.0, h, fa, fb)
    E[j, E_PHASE] = PH_LOCATE


@_jit_inline
def _liftoff_or_end(E, X0, H, FOOT, W, KS, j, l0, g, t_end):
    """After a step (and its fall search, if any): search a lift-off inside it, or end the step."""
    if E[j, E_RNEW] >= 0.0:
        if E[j, E_FIRST] > 0.0:
            _start_locate(E, H, j, _G_LIFTOFF_FIRST, E[j, E_LDOT], E[j, E_RNEW] / E[j, E_H])
        else:
            dxs = X0[0, j] - FOOT[j]
            r_old = math.sqrt(dxs * dxs + X0[1, j] * X0[1, j]) - l0
            _start_locate(E, H, j, _G_LIFTOFF, r_old, E[j, E_RNEW])
        return
    _end_step(E, X0, H, FOOT, W, KS, j, l0, g, t_end)


@_jit_inline
def _end_step(E, X0, H, FOOT, W, KS, j, l0, g, t_end):
    """Move lane ``j`` to the end of its accepted step (or to its event) and go on."""
    for i in range(4):
        X0[i, j] = E[j, E_NEW + i]
    if E[j, E_KIND] == -1.0:
        if E[j, E_LAST] > 0.0:
            E[j, E_T] = t_end
            E[j, E_PHASE] = PH_DONE
            return
        E[j, E_T] = E[j, E_T] + E[j, E_H]
        for i in range(4):
            KS[0, i, j] = E[j, E_F_NEW + i]
        E[j, E_FIRST] = 0.0
        E[j, E_H] = E[j, E_H] * _grow(E[j, E_ERR], E[j, E_REJECTED] > 0.0)
        E[j, E_REJECTED] = 0.0
        _issue_step(E, H, j, t_end)
        return
    E[j, E_T] += E[j, E_TAU]
    if E[j, E_KIND] == _EV_FALL:
        E[j, E_STATUS] = _FALL
        E[j, E_PHASE] = PH_DONE
        return
    E[j, E_STANCE] = 0.0
    _fly_on(E, X0, H, FOOT, W, KS, j, l0, g, t_end)


@_jit_inline
def resume(E, X0, H, FOOT, W, KS, OUT, j, l0, g, t_end):
    """Take lane ``j``'s evaluation (KS[:, :, j], OUT[:, j]) and run it to its next request.

    The lane's arrays are few on purpose: each array an inlined helper takes costs
    a reference count in and out on every call, and this runs for each lane and step.
    """
    phase = E[j, E_PHASE]
    foot_x = FOOT[j]
    if phase == PH_STEP:
        h = E[j, E_H]
        err = OUT[OUT_ERR, j]
        if err >= 1.0 and h > E[j, E_HMIN]:
            E[j, E_H] = h * _shrink(err)
            E[j, E_REJECTED] = 1.0
            _issue_step(E, H, j, t_end)
            return
        for i in range(4):
            E[j, E_NEW + i] = OUT[i, j]
        for i in range(4):  # f(new): the next step's first stage, unless an event ends this one
            E[j, E_F_NEW + i] = KS[_N_STAGES, i, j]
        x_new, y_new = E[j, E_NEW], E[j, E_NEW + 1]
        E[j, E_ERR] = err
        E[j, E_STEPS] += 1.0
        dxn = x_new - foot_x
        E[j, E_RNEW] = math.sqrt(dxn * dxn + y_new * y_new) - l0
        E[j, E_KIND] = -1.0
        E[j, E_TAU] = h
        if y_new <= 0.0:
            _start_locate(E, H, j, _G_FALL, X0[1, j], y_new)
            return
        _liftoff_or_end(E, X0, H, FOOT, W, KS, j, l0, g, t_end)
        return
    if phase == PH_LOCATE:
        c = H[j]
        fc, res = _event_g(int(E[j, E_LKIND]), OUT[0, j], OUT[1, j], c, foot_x, l0)
        if res < E[j, E_LBEST_RES]:
            E[j, E_LBEST] = c
            E[j, E_LBEST_RES] = res
        E[j, E_LITER] += 1.0
        done = res <= EVENT_TOL * l0
        if not done:
            a, b, fa, fb, side = _bracket(E[j, E_LA], E[j, E_LB], E[j, E_LFA], E[j, E_LFB], c, fc,
                                          int(E[j, E_LSIDE]))
            E[j, E_LA], E[j, E_LB], E[j, E_LFA], E[j, E_LFB], E[j, E_LSIDE] = a, b, fa, fb, side
            done = b - a <= 4.0 * _EPS * b or E[j, E_LITER] >= EVENT_MAX_ITER
            if not done:
                H[j] = _secant(a, b, fa, fb)
                return
        if E[j, E_LBEST] != c:
            H[j] = E[j, E_LBEST]
            E[j, E_PHASE] = PH_FINAL
            return
        # the best iterate is this one, whose state OUT holds: the final evaluation would repeat it
    # PH_FINAL: the state at the event
    tau = E[j, E_LBEST]
    if int(E[j, E_LKIND]) == _G_FALL:
        for i in range(4):
            E[j, E_NEW + i] = OUT[i, j]
        E[j, E_TAU] = tau
        E[j, E_KIND] = _EV_FALL
        _liftoff_or_end(E, X0, H, FOOT, W, KS, j, l0, g, t_end)
        return
    if E[j, E_KIND] == -1.0 or tau < E[j, E_TAU]:
        E[j, E_TAU] = tau
        E[j, E_KIND] = 1.0  # lift-off
        for i in range(4):
            E[j, E_NEW + i] = OUT[i, j]
    _end_step(E, X0, H, FOOT, W, KS, j, l0, g, t_end)


@_jit_inline
def finish(E, X0, H, FOOT, j, rec):
    """Lane ``j``'s ended episode as an :func:`~slipadapt.kernels.exact.exact_record` record; returns its status."""
    rec[O_DISTANCE] = X0[0, j]
    rec[O_DURATION] = E[j, E_T]
    rec[O_STEPS] = E[j, E_STEPS]
    rec[O_STANCE_PHASES] = E[j, E_TOUCH]
    rec[O_X] = X0[0, j]
    rec[O_Y] = X0[1, j]
    rec[O_VX] = X0[2, j]
    rec[O_VY] = X0[3, j]
    rec[O_STANCE] = E[j, E_STANCE]
    rec[O_FOOT_X] = FOOT[j]
    rec[O_PATH] = np.nan
    H[j] = 0.0
    return int(E[j, E_STATUS])


@_jit
def new_lanes():
    """Empty lanes: (E, X0, H, FOOT, W, KS, OUT) and the evaluation's scratch ACC.

    Lane j's scalar state is E[j]; its state s is X0[:, j], its foot x
    FOOT[j], its k/m W[j], the first stage f(s) of its step KS[0, :, j], and
    the time τ it asks the next evaluation for H[j] (0 when it asks nothing):
    the lanes live in the evaluation's rows, so nothing is copied in. OUT
    receives the evaluation's states and error norms.
    """
    E = np.zeros((LANES, N_E))
    X0 = np.zeros((4, LANES))
    X0[1, :] = 1.0  # a harmless state for lanes with nothing to evaluate
    KS = np.zeros((_N_STAGES + 1, 4, LANES))
    lanes = (E, X0, np.zeros(LANES), np.zeros(LANES), np.ones(LANES), KS, np.zeros((OUT_ERR + 1, LANES)))
    return lanes, np.zeros(4 * LANES)


@_jit
def exact_lane_task(starts, learner, alpha0, k0, first_status, first_d, interp, ps, prow, cache_rows, table_size,
                    status, out, stats):
    """Every lifetime (all rule pairs of ``learner``) of the given ``starts``, exact episodes in lanes.

    Writes ``status[r, s]`` and ``out[r, s]`` exactly as
    :func:`~slipadapt.kernels.learning.lifetime_batch` with the exact
    integrator, and adds the work done to ``stats``. Start s begins its episodes
    from row ``ps[prow[s]]`` of the parameters (:mod:`~slipadapt.kernels.starts`).
    """
    (E, X0, H, FOOT, W, KS, OUT), ACC = new_lanes()
    busy = np.zeros(LANES, np.bool_)
    rec = np.empty(N_OUT)
    memos = new_memos(LANES, cache_rows, N_MEMO_VALUES, table_size)
    book = new_book(starts)
    ints, floats, _, queue = book
    no_log = np.empty((0, N_LOG))
    l0, g, t_end = ps[0, P_REST_LENGTH], ps[0, P_GRAVITY], ps[0, P_DURATION]
    running = 0
    while True:
        for j in range(LANES):
            if busy[j] or ints[B_START, j] < 0:
                continue
            while next_episode(j, book, starts, learner, alpha0, k0, first_status, first_d, interp, memos, no_log,
                               status, out, stats):
                p = ps[prow[ints[B_START, j]]]
                begin(E, X0, H, FOOT, W, KS, j, floats[B_ALPHA, j], floats[B_STIFFNESS, j], p)
                if E[j, E_PHASE] != PH_DONE:
                    busy[j] = True
                    running += 1
                    break
                st = finish(E, X0, H, FOOT, j, rec)
                finished(j, book, st, episode_distance(st, rec, interp, p), rec[O_STEPS], memos, stats)
        if running == 0:
            break
        if queue[0] == starts.shape[0] and running < DRAIN_LANES:
            for j in range(LANES):
                if busy[j]:
                    drain(j, book, learner, EXACT_CODE, alpha0, k0, first_status, first_d, interp, ps, prow, 0,
                          memos, status, out, stats)
            break
        evaluate(X0, H, FOOT, W, KS, ACC, OUT, l0, g)
        for j in range(LANES):
            if busy[j]:
                resume(E, X0, H, FOOT, W, KS, OUT, j, l0, g, t_end)
                if E[j, E_PHASE] == PH_DONE:
                    st = finish(E, X0, H, FOOT, j, rec)
                    busy[j] = False
                    running -= 1
                    d = episode_distance(st, rec, interp, ps[prow[ints[B_START, j]]])
                    finished(j, book, st, d, rec[O_STEPS], memos, stats)


def _exact_lanes_batch(tasks, n_task_starts, learner, alpha0, k0, first_status, first_d, interp, ps, prow, cache_rows,
                       table_size, status, out, stats):
    for t in nb.prange(tasks.shape[0]):
        exact_lane_task(tasks[t, :n_task_starts[t]], learner, alpha0, k0, first_status, first_d, interp, ps, prow,
                        cache_rows, table_size, status, out, stats[t])


_exact_lanes_batch_paper = nb.njit(cache=True, parallel=True, error_model="numpy")(_exact_lanes_batch)


def exact_lanes_batch(learner, alpha0, k0, first_status, first_d, interp, p, status, out, cache_rows=CACHE_ROWS,
                      prow=None):
    """:func:`~slipadapt.kernels.learning.lifetime_batch` with the exact integrator, in lanes.

    Same contract as :func:`~slipadapt.kernels.lanes.lanes_batch`: every start
    needs its stored first episode; returns the work done over
    :data:`~slipadapt.kernels.lane_lifetimes.STATS` (steps are accepted stance
    steps; no descent table; ``p`` and ``prow`` as
    :func:`~slipadapt.kernels.starts.per_start` takes them).
    """
    n = alpha0.shape[0]
    n_pairs = 1 if is_user_rule(learner) else learner[0].shape[0]
    tasks, n_task_starts = deal(n)
    stats = np.zeros((tasks.shape[0], len(STATS)))
    if n == 0 or n_pairs == 0:
        return dict(zip(STATS, stats.sum(axis=0).tolist()))
    if (np.asarray(first_status) < 0).any():
        raise ValueError("exact_lanes_batch needs every start's stored first episode (first_status >= 0)")
    rows = memo_rows(cache_rows, n_pairs, interp)
    ps, prow = per_start(p, n, prow)
    args = (tasks, n_task_starts, learner, alpha0, k0, first_status, first_d, interp, ps, prow, rows, capacity(rows),
            status, out, stats)
    kernel = (compiled_for(_exact_lanes_batch, args, parallel=True) if is_user_rule(learner)
              else _exact_lanes_batch_paper)
    with nb.parallel_chunksize(1):
        kernel(*args)
    return dict(zip(STATS, stats.sum(axis=0).tolist()))
