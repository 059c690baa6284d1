"""Compiled lifetimes: episodes with the trial-and-error rules applied in between (§2.2).

After episode i the learner compares its distance D_i with D_{i-1}:
ΔD = D_i − D_{i−1}. An improvement (ΔD > 0) moves each adapted parameter in
the direction of rule R1, a worsening the other way; the amount is fixed
(R4 after an improvement, R5 after a worsening) or follows Eq. 1,
μ / (2 + ΔD) with μ = R4. Every open choice is read from the interpretation
array (see :class:`slipadapt.interpretation.Interpretation`).

All kernels use numpy's error model so that Eq. 1 at ΔD = −2 gives an infinite
change (which ends the lifetime as unsuitable) instead of raising.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from numba import types
from numba.typed import Dict

from ..interpretation import (
    AmountPairing,
    AngleUnit,
    Distance,
    Eq1Denominator,
    FirstDelta,
    JointUpdate,
    SuccessCriterion,
    UnfixedScaling,
    ZeroDelta,
)
from ..status import EpisodeEnd, LifetimeEnd
from .euler import euler_episode
from .layout import (
    E_ALPHA,
    E_DELTA,
    E_DISTANCE,
    E_STABLE,
    E_STIFFNESS,
    I_ALPHA_MAX,
    I_ALPHA_MIN,
    I_AMOUNT_PAIRING,
    I_ANGLE_UNIT,
    I_DISTANCE,
    I_EQ1_DENOMINATOR,
    I_FIRST_DELTA,
    I_JOINT_UPDATE,
    I_MAX_EPISODES,
    I_STIFFNESS_FACTOR,
    I_SUCCESS,
    I_UNFIXED_SCALING,
    I_ZERO_DELTA,
    L_ALPHA,
    L_DISTANCE,
    L_EPISODES,
    L_STIFFNESS,
    N_LOG,
    N_OUT,
    O_DISTANCE,
    O_DURATION,
    O_FOOT_X,
    O_PATH,
    O_STANCE_PHASES,
    P_VX0,
    R_DECREASE_FIXED,
    R_DIRECTION,
    R_INCREASE_FIXED,
    R_R4,
    R_R5,
)

RAD_TO_DEG = 180.0 / math.pi

_KEY = types.UniTuple(types.float64, 2)

_TIME = int(EpisodeEnd.TIME)
_SUCCESS = int(LifetimeEnd.SUCCESS)
_EXHAUSTED = int(LifetimeEnd.EXHAUSTED)
_UNSUITABLE = int(LifetimeEnd.UNSUITABLE)

_jit = nb.njit(cache=True, error_model="numpy")
_jit_inline = nb.njit(cache=True, error_model="numpy", inline="always")


@_jit_inline
def episode_distance(status, rec, interp, p):
    """Distance D (m) of an episode record, read as the interpretation says (choice 7)."""
    mode = int(interp[I_DISTANCE])
    if mode == Distance.PATH_LENGTH:
        return rec[O_PATH]
    if mode == Distance.NOMINAL:
        return p[P_VX0] * rec[O_DURATION]
    x = rec[O_DISTANCE]
    if status == _TIME:
        return x
    if mode == Distance.FOOT_X and rec[O_STANCE_PHASES] > 0:
        return rec[O_FOOT_X]
    if mode == Distance.ABS_BODY_X:
        return abs(x)
    return x


@_jit_inline
def outcome_sign(delta, interp):
    """+1 for an improvement, −1 for a worsening, 0 for no update (choice 2 at ΔD = 0)."""
    if delta > 0.0:
        return 1
    if delta < 0.0:
        return -1
    mode = int(interp[I_ZERO_DELTA])
    if mode == ZeroDelta.WORSE:
        return -1
    if mode == ZeroDelta.BETTER:
        return 1
    return 0


@_jit_inline
def rule_change(rule, sign, delta, interp, fixed_scale, unfixed_scale):
    """Signed change of a parameter after one episode (§2.2 rules R1–R5, Eq. 1).

    ``sign`` is the outcome (+1 better, −1 worse); the scales convert the
    rule's amounts into the parameter's unit (degrees, N/m).
    """
    increase = (sign > 0) == (rule[R_DIRECTION] > 0.0)
    fixed = rule[R_INCREASE_FIXED] if increase else rule[R_DECREASE_FIXED]
    if fixed != 0.0:
        if int(interp[I_AMOUNT_PAIRING]) == AmountPairing.BETTER_WORSE:
            amount = rule[R_R4] if sign > 0 else rule[R_R5]
        else:
            amount = rule[R_R4] if increase else rule[R_R5]
        amount = amount * fixed_scale
    else:
        d = abs(delta) if int(interp[I_EQ1_DENOMINATOR]) == Eq1Denominator.ABS else delta
        amount = rule[R_R4] / (2.0 + d) * unfixed_scale
    return amount if increase else -amount


@_jit_inline
def memo_recall(cache, cache_rec, alpha, k, rec):
    """Copy the memoised record of the episode at (α, k) into ``rec``; return its status, or −1 if none."""
    key = (alpha, k)
    if key in cache:
        row = cache[key]
        rec[:] = cache_rec[row, :N_OUT]
        return int(cache_rec[row, N_OUT])
    return -1


@_jit_inline
def memo_store(cache, cache_rec, alpha, k, rec, status):
    """Memoise the episode at (α, k) with its record and status, if ``cache_rec`` has a row left."""
    row = len(cache)
    if row < cache_rec.shape[0]:
        cache[(alpha, k)] = row
        cache_rec[row, :N_OUT] = rec
        cache_rec[row, N_OUT] = status


@_jit_inline
def cached_episode(alpha, k, p, n_steps, rec, cache, cache_rec):
    """:func:`euler_episode` through a memo of earlier episodes at the same (α, k).

    An episode is a pure function of (α, k) for fixed ``p``, so a hit returns
    bit for bit what a new run would. ``cache`` maps (α, k) to a row of
    ``cache_rec`` (N_OUT record, then the status); with 0 rows nothing is cached.
    """
    if cache_rec.shape[0] == 0:
        return euler_episode(alpha, k, p, n_steps, rec)
    status = memo_recall(cache, cache_rec, alpha, k, rec)
    if status >= 0:
        return status
    status = euler_episode(alpha, k, p, n_steps, rec)
    memo_store(cache, cache_rec, alpha, k, rec, status)
    return status


def new_cache(rows: int):
    """An empty episode memo for :func:`lifetime` with room for ``rows`` episodes (0: no memo)."""
    cache = Dict.empty(key_type=_KEY, value_type=types.int64)
    return cache, np.empty((rows, N_OUT + 1))


CONTINUE = -1
"""Code of :func:`after_episode`: the lifetime goes on with the returned parameters."""


@_jit_inline
def after_episode(e, alpha, k, d_prev, status, distance, angle_rule, stiffness_rule, adapt_angle,
                  adapt_stiffness, interp, log):
    """The learning step after episode ``e`` (0-based) of a lifetime (§2.2).

    ``alpha`` (°) and ``k`` (N/m) are the episode's parameters, ``d_prev`` the
    previous D (m), ``status`` the episode's :class:`EpisodeEnd` and
    ``distance`` its D (m, :func:`episode_distance`): the rules see nothing
    else of an episode. The rules are rule arrays or tuples in their layout.
    Writes, if ``log`` has rows, the log row ``e``. Returns (code, α, k, D):
    code is :data:`CONTINUE` with the next episode's α and k, or the
    :class:`LifetimeEnd` code of the finished lifetime with the α, k and D
    that its record keeps (:func:`record_lifetime`).
    """
    max_episodes = int(interp[I_MAX_EPISODES])
    first_stable_ends = int(interp[I_SUCCESS]) == SuccessCriterion.FIRST_STABLE
    stable = status == _TIME
    has_delta = not (e == 0 and int(interp[I_FIRST_DELTA]) == FirstDelta.SKIP)
    delta = distance - d_prev if has_delta else np.nan
    if log.shape[0] > 0:
        log[e, E_ALPHA] = alpha
        log[e, E_STIFFNESS] = k
        log[e, E_DISTANCE] = distance
        log[e, E_DELTA] = delta
        log[e, E_STABLE] = 1.0 if stable else 0.0
    if stable and first_stable_ends:
        return _SUCCESS, alpha, k, distance
    if e == max_episodes - 1:
        return (_SUCCESS if stable else _EXHAUSTED), alpha, k, distance
    if not has_delta:
        return CONTINUE, alpha, k, distance
    sign = outcome_sign(delta, interp)
    if sign == 0:
        return CONTINUE, alpha, k, distance
    alternating = int(interp[I_JOINT_UPDATE]) == JointUpdate.ALTERNATING
    if adapt_angle and not (alternating and adapt_stiffness and e % 2 == 1):
        scale = RAD_TO_DEG if int(interp[I_ANGLE_UNIT]) == AngleUnit.RADIANS else 1.0
        alpha = alpha + rule_change(angle_rule, sign, delta, interp, scale, scale)
    if adapt_stiffness and not (alternating and adapt_angle and e % 2 == 0):
        fixed = interp[I_STIFFNESS_FACTOR]
        unfixed = fixed if int(interp[I_UNFIXED_SCALING]) == UnfixedScaling.ALL else 1.0
        k = k + rule_change(stiffness_rule, sign, delta, interp, fixed, unfixed)
    if not (interp[I_ALPHA_MIN] <= alpha <= interp[I_ALPHA_MAX]) or not (k > 0.0 and k < np.inf):
        return _UNSUITABLE, alpha, k, distance
    return CONTINUE, alpha, k, distance


@_jit_inline
def record_lifetime(out, e, alpha, k, distance):
    """Write a finished lifetime's record ``out`` (length N_LIFE): the episodes run (e + 1 after
    episode ``e``), the final α (°) and k (N/m) as :func:`after_episode` returned them, and D (m)."""
    out[L_EPISODES] = e + 1
    out[L_ALPHA] = alpha
    out[L_STIFFNESS] = k
    out[L_DISTANCE] = distance


@_jit_inline
def rule_at(rules, r):
    """Rule set ``r`` of a (n, N_RULE) rule array as a tuple in the same layout (no array view)."""
    return (rules[r, R_DIRECTION], rules[r, R_INCREASE_FIXED], rules[r, R_DECREASE_FIXED], rules[r, R_R4],
            rules[r, R_R5])


@_jit
def lifetime(alpha0, k0, angle_rule, stiffness_rule, adapt_angle, adapt_stiffness,
             interp, p, n_steps, first_status, first_rec, out, log, cache, cache_rec):
    """Run one lifetime from (α0 in degrees, k0 in N/m); return a :class:`LifetimeEnd` code.

    ``angle_rule``/``stiffness_rule`` are rule arrays (used only where
    ``adapt_angle``/``adapt_stiffness``). If ``first_status`` ≥ 0 the first
    episode is not run but taken from (``first_status``, ``first_rec``), its
    stored record, since every lifetime starts with its baseline episode.
    ``out`` (length N_LIFE) receives the outcome; ``log`` (max_episodes ×
    N_LOG, or 0 rows for none) receives one row per episode; ``cache`` and
    ``cache_rec`` are an episode memo (see :func:`cached_episode`).
    """
    rec = np.empty(N_OUT)
    alpha = alpha0
    k = k0
    d_prev = 0.0
    for e in range(int(interp[I_MAX_EPISODES])):
        if e == 0 and first_status >= 0:
            status = first_status
            distance = episode_distance(status, first_rec, interp, p)
        else:
            status = cached_episode(alpha, k, p, n_steps, rec, cache, cache_rec)
            distance = episode_distance(status, rec, interp, p)
        code, alpha, k, d_prev = after_episode(e, alpha, k, d_prev, status, distance, angle_rule,
                                               stiffness_rule, adapt_angle, adapt_stiffness, interp, log)
        if code != CONTINUE:
            record_lifetime(out, e, alpha, k, d_prev)
            return code
    return _EXHAUSTED


@nb.njit(cache=True, parallel=True, error_model="numpy")
def _lifetime_batch(alpha0, k0, first_status, first_rec, angle_rules, stiffness_rules,
                    adapt_angle, adapt_stiffness, interp, p, n_steps, cache_rows, status, out):
    n_pairs = angle_rules.shape[0]
    no_log = np.empty((0, N_LOG))
    # one task per start: all its pairs share one episode memo, because the
    # same (α, k) recurs across rule sets from the same start
    for s in nb.prange(alpha0.shape[0]):
        cache = Dict.empty(key_type=_KEY, value_type=types.int64)
        cache_rec = np.empty((cache_rows, N_OUT + 1))
        for r in range(n_pairs):
            status[r, s] = lifetime(alpha0[s], k0[s], angle_rules[r], stiffness_rules[r],
                                    adapt_angle, adapt_stiffness, interp, p, n_steps,
                                    first_status[s], first_rec[s], out[r, s], no_log,
                                    cache, cache_rec)


CACHE_ROWS = 1 << 15
"""Episodes memoised per start and batch (12 float64 each: 3 MiB)."""

START_CHUNK = 4
"""Starts handed to a thread at a time by :func:`lifetime_batch`."""


def lifetime_batch(alpha0, k0, first_status, first_rec, angle_rules, stiffness_rules,
                   adapt_angle, adapt_stiffness, interp, p, n_steps, status, out,
                   cache_rows=CACHE_ROWS):
    """Run every (rule pair r, start s) lifetime in parallel.

    ``angle_rules[r]`` and ``stiffness_rules[r]`` (each (n_pairs, N_RULE)) form
    pair r; the starts are ``alpha0[s], k0[s]`` with their stored first
    episodes. ``status`` (int64, (n_pairs, n_starts)) and ``out`` (float64,
    (n_pairs, n_starts, N_LIFE)) receive the results. Each task writes only its
    own cells and the memo cannot change a result, so results do not depend on
    the number of threads, the chunking or ``cache_rows`` (0 turns the memo off).
    """
    # a start's lifetimes cost from one stored episode each to 100 simulated ones
    with nb.parallel_chunksize(START_CHUNK):
        _lifetime_batch(alpha0, k0, first_status, first_rec, angle_rules, stiffness_rules,
                        adapt_angle, adapt_stiffness, interp, p, n_steps, int(cache_rows),
                        status, out)
