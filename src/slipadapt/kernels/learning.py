"""Compiled lifetimes: episodes with a learning step in between (§2.2).

After episode i the learner sees its distance D_i and ΔD = D_i − D_{i−1}.
The paper's rule sets (:func:`after_episode`) move each adapted parameter in
the direction of rule R1 after an improvement (ΔD > 0), the other way after
a worsening; the amount is fixed (R4 after an improvement, R5 after a
worsening) or follows Eq. 1, μ / (2 + ΔD) with μ = R4. Every open choice is
read from the interpretation array (see
:class:`slipadapt.model.interpretation.Interpretation`). A rule users write
(:func:`after_episode_user`, ``docs/rules.md``) is a compiled function of
type :data:`RULE_TYPE`, called through a function pointer.

A *learner* is either the paper's rule pairs, a tuple ``(angle_rules,
stiffness_rules, adapt_angle, adapt_stiffness)`` with one rule pair per row
(with a fifth item, an array of interpretation rows, each pair learns under
its own reading: the calibration's full factorial runs every reading in one
call), or a user's rule. :func:`learning_step` and :func:`rule_pairs` dispatch on
its type at compile time, so each engine is compiled once per kind of
learner and the paper's path carries no trace of user code.

The lifetime ends exactly as §2.2 says, whichever the learner: success at
the first stable episode (or, with ``success = final_stable``, a stable last
episode), unsuitable when α leaves the learning range or k ≤ 0 or either
is not finite, exhausted after the last episode.

All kernels use numpy's error model so that Eq. 1 at ΔD = −2 gives an infinite
change (which ends the lifetime as unsuitable) instead of raising.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from numba import types
from numba.extending import overload

from ..model.integrators import EXACT_CODE
from ..model.interpretation import (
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
from ..model.status import EpisodeEnd, LifetimeEnd
from .euler import euler_episode
from .exact import exact_record
from .exact_ground import exact_ground_record
from .families import M_FALL_VX, family_update
from .ground import ground_episode
from .layout import (
    E_ALPHA,
    E_DELTA,
    E_DISTANCE,
    E_STABLE,
    E_STIFFNESS,
    G_CELL0,
    G_KIND,
    I_ALPHA_MAX,
    I_ALPHA_MIN,
    I_AMOUNT_PAIRING,
    I_ANGLE_UNIT,
    I_DISTANCE,
    I_EQ1_DENOMINATOR,
    I_FIRST_DELTA,
    I_HOLD_STABLE,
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
    O_STEPS,
    O_VX,
    P_MASS,
    P_VX0,
    R_DECREASE_FIXED,
    R_DIRECTION,
    R_INCREASE_FIXED,
    R_R4,
    R_R5,
)
from .memo import N_MEMO_VALUES, capacity, clear, new_memos, recall_sensed, store_sensed
from .sensing import sensed
from .starts import per_start

RAD_TO_DEG = 180.0 / math.pi

RULE_SIGNATURE = types.UniTuple(types.float64, 2)(
    types.float64, types.float64, types.float64, types.float64, types.boolean, types.int64, types.float64[::1])
"""Numba signature of a user's rule: ``update(alpha, stiffness, distance, delta, stable, episode, memory)
-> (alpha, stiffness)``, in degrees, N/m, m, m, bool, 0-based index and 8 float64 slots (``docs/rules.md``)."""
RULE_TYPE = types.FunctionType(RULE_SIGNATURE)
"""The first-class function type a user's rule takes inside the engines."""
MEMORY_SLOTS = 8
"""Slots of a user rule's memory, zeroed at the start of each lifetime."""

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


@_jit
def _first_distances(first_status, first_rec, interp, ps, prow):
    d = np.empty(first_status.shape[0])
    for s in range(d.shape[0]):
        d[s] = episode_distance(first_status[s], first_rec[s], interp, ps[prow[s]])
    return d


def first_distances(first_status, first_rec, interp, p, prow=None):
    """D (m) of every start's stored first episode (``p`` and ``prow`` as
    :func:`~slipadapt.kernels.starts.per_start` takes them)."""
    ps, prow = per_start(p, first_status.shape[0], prow)
    return _first_distances(first_status, first_rec, interp, ps, prow)


@_jit_inline
def simulate(integrator, alpha, k, p, n_steps, rec):
    """One episode at (α in degrees, k in N/m) with the integrator of code ``integrator``
    (:data:`slipadapt.model.integrators.INTEGRATORS`); writes ``rec``, returns its status."""
    if integrator == EXACT_CODE:
        return exact_record(alpha, k, p, rec)
    return euler_episode(alpha, k, p, n_steps, rec)


@_jit_inline
def simulate_on(integrator, alpha, k, p, grounds, q, n_steps, rec, track_path):
    """:func:`simulate` over ground row ``q`` of ``grounds`` (:mod:`~slipadapt.kernels.ground`,
    :mod:`~slipadapt.kernels.exact_ground`): the flat
    kernels where the row is flat ground, so that flat ground computes exactly what it always did.
    ``track_path``: the record needs the path length (the ``path_length`` reading of D)."""
    if grounds[q, G_KIND] == 0.0:
        return simulate(integrator, alpha, k, p, n_steps, rec)
    if integrator == EXACT_CODE:
        return exact_ground_record(alpha, k, p, grounds, q, rec)
    return ground_episode(alpha, k, p, grounds, q, n_steps, rec, track_path)


@_jit_inline
def memo_episode(integrator, alpha, k, interp, p, grounds, q, n_steps, rec, memos, j):
    """(status, D, vx at the end) of the episode at (α, k) over ground ``q``, from memo ``j`` if it
    holds it, else simulated and stored.

    An episode is a pure function of (α, k) for fixed ``p``, ground and
    integrator, so a memo hit is bit for bit what a new run would give; the
    caller gives each combination of ground and mass its own memo ``j``.
    """
    status, distance, vx = recall_sensed(memos, j, alpha, k)
    if status >= 0:
        return status, distance, vx
    status = simulate_on(integrator, alpha, k, p, grounds, q, n_steps, rec,
                         int(interp[I_DISTANCE]) == Distance.PATH_LENGTH)
    distance = episode_distance(status, rec, interp, p)
    store_sensed(memos, j, alpha, k, status, distance, rec[O_STEPS], rec[O_VX])
    return status, distance, rec[O_VX]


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


CONTINUE = -1
"""Code of a learning step: the lifetime goes on with the returned parameters."""


@_jit_inline
def has_delta(e, interp):
    """Whether episode ``e`` (0-based) has a ΔD: not the first one when ``first_delta`` is ``skip`` (choice 1)."""
    return not (e == 0 and int(interp[I_FIRST_DELTA]) == FirstDelta.SKIP)


@_jit_inline
def close_episode(e, alpha, k, status, distance, delta, interp, log):
    """Log episode ``e`` (if ``log`` has rows) and say whether the lifetime ends with it.

    Returns :data:`CONTINUE`, or the :class:`LifetimeEnd` code of a lifetime
    that ends: success at a stable episode when the first stable one ends it
    (choice 6), else success or exhaustion after the last episode.
    """
    stable = status == _TIME
    if log.shape[0] > 0:
        log[e, E_ALPHA] = alpha
        log[e, E_STIFFNESS] = k
        log[e, E_DISTANCE] = distance
        log[e, E_DELTA] = delta
        log[e, E_STABLE] = 1.0 if stable else 0.0
    if stable and int(interp[I_SUCCESS]) == SuccessCriterion.FIRST_STABLE:
        return _SUCCESS
    if e == int(interp[I_MAX_EPISODES]) - 1:
        return _SUCCESS if stable else _EXHAUSTED
    return CONTINUE


@_jit_inline
def checked(alpha, k, interp):
    """:data:`CONTINUE` if the next episode may run at (α in degrees, k in N/m), else unsuitable (§2.2:
    "outside of the range (< 20°, > 90° or a negative stiffness) the learning process is terminated")."""
    if not (interp[I_ALPHA_MIN] <= alpha <= interp[I_ALPHA_MAX]) or not (k > 0.0 and k < np.inf):
        return _UNSUITABLE
    return CONTINUE


@_jit_inline
def after_episode(e, alpha, k, d_prev, status, distance, angle_rule, stiffness_rule, adapt_angle,
                  adapt_stiffness, interp, log):
    """The paper's learning step after episode ``e`` (0-based) of a lifetime (§2.2).

    ``alpha`` (°) and ``k`` (N/m) are the episode's parameters, ``d_prev`` the
    previous D (m), ``status`` the episode's :class:`EpisodeEnd` and
    ``distance`` its D (m, :func:`episode_distance`): the rules see nothing
    else of an episode. The rules are rule arrays or tuples in their layout.
    Writes, if ``log`` has rows, the log row ``e``. Returns (code, α, k, D):
    code is :data:`CONTINUE` with the next episode's α and k, or the
    :class:`LifetimeEnd` code of the finished lifetime with the α, k and D
    that its record keeps (:func:`record_lifetime`).
    """
    with_delta = has_delta(e, interp)
    delta = distance - d_prev if with_delta else np.nan
    code = close_episode(e, alpha, k, status, distance, delta, interp, log)
    if code != CONTINUE or not with_delta:
        return code, alpha, k, distance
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
    return checked(alpha, k, interp), alpha, k, distance


@_jit_inline
def after_episode_user(e, alpha, k, d_prev, status, distance, update, memory, interp, log):
    """The learning step of a user's rule ``update`` after episode ``e`` (``docs/rules.md``).

    The same as :func:`after_episode` except that ``update(α, k, D, ΔD,
    stable, e, memory)`` gives the next parameters; ΔD is NaN where the
    interpretation has none. Non-finite or out-of-range results end the
    lifetime as unsuitable.
    """
    delta = distance - d_prev if has_delta(e, interp) else np.nan
    code = close_episode(e, alpha, k, status, distance, delta, interp, log)
    if code != CONTINUE:
        return code, alpha, k, distance
    alpha, k = update(alpha, k, distance, delta, status == _TIME, e, memory)
    return checked(alpha, k, interp), alpha, k, distance


@_jit_inline
def after_episode_family(e, alpha, k, d_prev, status, distance, theta, code, r, memory, j, interp, log):
    """The learning step of candidate ``r`` of a built-in family (:mod:`~slipadapt.kernels.families`)
    after episode ``e``: as :func:`after_episode_user`, with :func:`~slipadapt.kernels.families.family_update`
    giving the next parameters from the lifetime's memory row ``j``."""
    delta = distance - d_prev if has_delta(e, interp) else np.nan
    code_end = close_episode(e, alpha, k, status, distance, delta, interp, log)
    if code_end != CONTINUE:
        return code_end, alpha, k, distance
    alpha, k = family_update(code, theta, r, alpha, k, delta, status == _TIME, memory, j)
    return checked(alpha, k, interp), alpha, k, distance


@_jit_inline
def rule_at(rules, r):
    """Rule set ``r`` of a (n, N_RULE) rule array as a tuple in the same layout (no array view)."""
    return (rules[r, R_DIRECTION], rules[r, R_INCREASE_FIXED], rules[r, R_DECREASE_FIXED], rules[r, R_R4],
            rules[r, R_R5])


def learning_step(learner, r, e, alpha, k, d_prev, status, distance, interp, memory, j, log):
    """The learning step of rule pair ``r`` of ``learner`` after episode ``e``; returns (code, α, k, D).

    Compiled code only: dispatches on the learner's type to
    :func:`after_episode` (the paper's rule pairs) or :func:`after_episode_user`
    (a user's rule, which has one pair and uses row ``j`` of the
    (lanes × :data:`MEMORY_SLOTS`) ``memory``).
    """
    raise NotImplementedError("learning_step runs in compiled code only")


@overload(learning_step, jit_options={"error_model": "numpy", "cache": True})
def _learning_step(learner, r, e, alpha, k, d_prev, status, distance, interp, memory, j, log):
    if isinstance(learner, types.FunctionType):
        def user(learner, r, e, alpha, k, d_prev, status, distance, interp, memory, j, log):
            return after_episode_user(e, alpha, k, d_prev, status, distance, learner, memory[j], interp, log)
        return user

    if isinstance(learner, types.BaseTuple) and len(learner) == 2:
        # a built-in family: (theta, code), one candidate per row of theta
        def family(learner, r, e, alpha, k, d_prev, status, distance, interp, memory, j, log):
            theta, code = learner
            return after_episode_family(e, alpha, k, d_prev, status, distance, theta, code, r, memory, j, interp,
                                        log)
        return family

    if isinstance(learner, types.BaseTuple) and len(learner) == 5:
        # rule pairs with a reading each (calibration): row r of the fifth item is pair r's interpretation
        def per_pair(learner, r, e, alpha, k, d_prev, status, distance, interp, memory, j, log):
            angle_rules, stiffness_rules, adapt_angle, adapt_stiffness, readings = learner
            return after_episode(e, alpha, k, d_prev, status, distance, rule_at(angle_rules, r),
                                 rule_at(stiffness_rules, r), adapt_angle, adapt_stiffness, readings[r], log)
        return per_pair

    # the paper's rules leave memory alone: no row view is made, since that costs a
    # reference count on every learning step of a sweep
    def paper(learner, r, e, alpha, k, d_prev, status, distance, interp, memory, j, log):
        angle_rules, stiffness_rules, adapt_angle, adapt_stiffness = learner
        return after_episode(e, alpha, k, d_prev, status, distance, rule_at(angle_rules, r),
                             rule_at(stiffness_rules, r), adapt_angle, adapt_stiffness, interp, log)
    return paper


def reset_memory(learner, memory, j):
    """Zero row ``j`` of ``memory`` for a new lifetime (compiled code only; nothing to do for the paper's rules)."""
    raise NotImplementedError("reset_memory runs in compiled code only")


@overload(reset_memory, jit_options={"cache": True})
def _reset_memory(learner, memory, j):
    if isinstance(learner, types.FunctionType) or (isinstance(learner, types.BaseTuple) and len(learner) == 2):
        def user(learner, memory, j):
            for m in range(memory.shape[1]):
                memory[j, m] = 0.0
        return user
    return lambda learner, memory, j: None


def note_senses(learner, memory, j, vx):
    """Give a built-in family the horizontal velocity (m/s) at the end of the episode just run, in slot
    :data:`~slipadapt.kernels.families.M_FALL_VX` of memory row ``j`` (compiled code only; nothing to do
    for other learners)."""
    raise NotImplementedError("note_senses runs in compiled code only")


@overload(note_senses, jit_options={"cache": True})
def _note_senses(learner, memory, j, vx):
    if isinstance(learner, types.BaseTuple) and len(learner) == 2:
        def family(learner, memory, j, vx):
            memory[j, M_FALL_VX] = vx
        return family
    return lambda learner, memory, j, vx: None


def rule_pairs(learner):
    """Number of rule pairs of ``learner`` (compiled code only): rows of the rule arrays, or 1 for a user's rule."""
    raise NotImplementedError("rule_pairs runs in compiled code only")


@overload(rule_pairs, jit_options={"cache": True})
def _rule_pairs(learner):
    if isinstance(learner, types.FunctionType):
        return lambda learner: 1
    return lambda learner: learner[0].shape[0]


@_jit_inline
def record_lifetime(out, e, alpha, k, distance):
    """Write a finished lifetime's record ``out`` (length N_LIFE): the episodes run (e + 1 after
    episode ``e``), the final α (°) and k (N/m) as the learning step returned them, and D (m)."""
    out[L_EPISODES] = e + 1
    out[L_ALPHA] = alpha
    out[L_STIFFNESS] = k
    out[L_DISTANCE] = distance


def fixed_world(max_episodes: int) -> tuple:
    """The environment form (:func:`lifetime`'s ``env``) of the paper's world: flat ground, no wear, no load."""
    return (np.zeros((1, G_CELL0)), np.zeros(max_episodes, np.int64), np.ones(max_episodes),
            np.zeros(max_episodes, np.int64), int(max_episodes), 0.0)


def loaded_rows(ps: np.ndarray, env) -> np.ndarray:
    """Parameter rows (or one row) ``ps`` with the mass the body has from ``env``'s first loaded episode on:
    m + load (the same bits as ``ps`` where the load is 0)."""
    loaded = np.array(ps, dtype=np.float64)
    loaded[..., P_MASS] = loaded[..., P_MASS] + env[5]
    return loaded


def env_memos(env) -> int:
    """Memos one start needs under ``env``: one per combination of ground and mass its episodes meet."""
    return int(env[3].max()) + 1 if env[3].size else 1


@_jit
def lifetime(learner, r, integrator, alpha0, k0, interp, p, p_loaded, n_steps, first_status, first_d, memory,
             memos, j, out, log, s, env):
    """Run the lifetime of rule pair ``r`` of ``learner`` from start ``s`` at (α0 in degrees, k0 in N/m);
    return a :class:`LifetimeEnd` code.

    ``integrator`` is an integrator code. If ``first_status`` ≥ 0 the first
    episode is not run but taken as (``first_status``, ``first_d``), since
    every lifetime starts with its baseline episode. ``memos``
    (:func:`~slipadapt.kernels.memo.new_memos`) and ``j`` are the episode memos
    to use (``j`` … ``j`` + :func:`env_memos` − 1), and row ``j`` of ``memory`` the user rule's slots, zeroed
    first. ``out`` (length N_LIFE) receives the
    outcome; ``log`` (max_episodes × N_LOG, or 0 rows for none) one row per episode. The learner
    sees each D through the sensing noise of ``interp`` (:func:`~slipadapt.kernels.sensing.sensed`,
    keyed on ``s``), so the log and the record hold the D it saw.

    ``env`` = (grounds, ground of each episode, stiffness decay of each
    episode, memo of each episode, first loaded episode, load in kg) is what
    each episode meets (:class:`~slipadapt.model.environment.Environment`):
    episode e runs over ground row ``ground[e]`` with the leg's stiffness
    k·decay[e] and, from the first loaded episode on, the parameters
    ``p_loaded`` (``p`` with mass m + load: :func:`loaded_rows`). The
    learner sees and adapts the stiffness it commands, k; the log holds k.
    :func:`fixed_world` is the paper's world, in which this is the lifetime
    without an environment, operation for operation (k·1.0 = k).

    With the interpretation's hold slot set (``I_HOLD_STABLE``), a stable
    episode that does not end the lifetime is followed by no learning step:
    the learner keeps α and k and resumes learning after the next fall.
    """
    grounds, ground_of, decay, memo_of, load_from, _ = env
    rec = np.empty(N_OUT)
    alpha = alpha0
    k = k0
    d_prev = 0.0
    reset_memory(learner, memory, j)
    for e in range(int(interp[I_MAX_EPISODES])):
        if e == 0 and first_status >= 0:
            status = first_status
            distance = first_d
            vx = np.nan
        else:
            pe = p_loaded if e >= load_from else p
            status, distance, vx = memo_episode(integrator, alpha, k * decay[e], interp, pe, grounds,
                                                ground_of[e], n_steps, rec, memos, j + memo_of[e])
        note_senses(learner, memory, j, vx)
        seen = sensed(distance, interp, s, e)
        if status == _TIME and interp[I_HOLD_STABLE] != 0.0:
            # a stable episode with hold_stable: logged and seen, but no learning step; α and k stay
            delta = seen - d_prev if has_delta(e, interp) else np.nan
            code = close_episode(e, alpha, k, status, seen, delta, interp, log)
            d_prev = seen
        else:
            code, alpha, k, d_prev = learning_step(learner, r, e, alpha, k, d_prev, status, seen, interp, memory,
                                                   j, log)
        if code != CONTINUE:
            record_lifetime(out, e, alpha, k, d_prev)
            return code
    return _EXHAUSTED


def _lifetime_batch(tasks, n_task_starts, learner, integrator, alpha0, k0, first_status, first_d, interp, ps,
                    ps_loaded, prow, n_steps, rows, table_size, status, out, env, n_memos, logs):
    no_log = np.empty((0, N_LOG))
    keep = logs.shape[0] > 0
    n_pairs = rule_pairs(learner)
    for t in nb.prange(tasks.shape[0]):
        # one memo per task (and per ground and mass of the environment), cleared for each start: all the
        # start's pairs share it, because the same (α, k) recurs across rule sets from the same start
        memos = new_memos(n_memos, rows, N_MEMO_VALUES, table_size)
        memory = np.zeros((1, MEMORY_SLOTS))
        for i in range(n_task_starts[t]):
            s = tasks[t, i]
            p = ps[prow[s]]
            p_loaded = ps_loaded[prow[s]]
            for m in range(n_memos):
                clear(memos, m)
            for r in range(n_pairs):
                log = logs[r, s] if keep else no_log
                status[r, s] = lifetime(learner, r, integrator, alpha0[s], k0[s], interp, p, p_loaded, n_steps,
                                        first_status[s], first_d[s], memory, memos, 0, out[r, s], log, s, env)


CACHE_ROWS = 1 << 15
"""Most episodes memoised per start and batch."""

TASKS = 16
"""Tasks a batch of starts is split into (starts interleaved), handed to threads one at a time."""


def deal(n_starts: int, n_tasks: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Deal starts 0 … n−1 round-robin into at most ``n_tasks`` (default :data:`TASKS`) tasks:
    (tasks, starts per task). Row t of ``tasks`` lists its starts, padded with −1.
    """
    n_tasks = max(min(TASKS if n_tasks is None else n_tasks, n_starts), 1)
    width = max(-(-n_starts // n_tasks), 1)
    tasks = np.full((n_tasks, width), -1, np.int64)
    n_task_starts = np.zeros(n_tasks, np.int64)
    for t in range(n_tasks):
        mine = np.arange(t, n_starts, n_tasks, dtype=np.int64)
        tasks[t, :mine.size] = mine
        n_task_starts[t] = mine.size
    return tasks, n_task_starts


def memo_rows(cache_rows: int, n_pairs: int, interp: np.ndarray, episodes: int | None = None) -> int:
    """Rows of a start's memo: ``cache_rows``, but no more than its lifetimes can simulate (at least 1).

    ``episodes`` is the most episodes of a lifetime that use one memo (all
    but the first, by default; fewer where each ground has its own memo).
    """
    # a start's lifetimes in a batch simulate at most max_episodes - 1 episodes each
    if episodes is None:
        episodes = int(interp[I_MAX_EPISODES]) - 1
    return max(min(int(cache_rows), n_pairs * max(int(episodes), 1)), 1)


def env_memo_episodes(env) -> int:
    """The most episodes of one lifetime (after the first) that share one memo under ``env``."""
    counts = np.bincount(env[3][1:]) if env[3].size > 1 else np.zeros(1, np.int64)
    return int(counts.max()) if counts.size else 1


def compiled_for(pyfunc, args, **options):
    """``pyfunc`` compiled for exactly the types of ``args``, a user's rule typed as :data:`RULE_TYPE`.

    Numba types a compiled function passed as an argument by its identity,
    which would compile the engine anew for every rule and never reuse the
    disk cache; with an explicit signature the rule travels as a function
    pointer, and one cached engine serves every rule.
    """
    sig = tuple(RULE_TYPE if isinstance(a, nb.core.dispatcher.Dispatcher) else nb.typeof(a) for a in args)
    return _compiled(pyfunc, sig, tuple(sorted(options.items())))


_COMPILED: dict = {}


def _compiled(pyfunc, sig, options):
    key = (pyfunc, sig, options)
    if key not in _COMPILED:
        _COMPILED[key] = nb.njit(sig, cache=True, error_model="numpy", **dict(options))(pyfunc)
    return _COMPILED[key]


_lifetime_batch_paper = nb.njit(cache=True, parallel=True, error_model="numpy")(_lifetime_batch)


def is_user_rule(learner) -> bool:
    """Whether ``learner`` is a user's compiled rule rather than the paper's rule pairs."""
    return isinstance(learner, nb.core.dispatcher.Dispatcher)


def lifetime_batch(learner, integrator, alpha0, k0, first_status, first_d, interp, p, n_steps, status, out,
                   cache_rows=CACHE_ROWS, prow=None, env=None, logs=None):
    """Run every (rule pair r, start s) lifetime of ``learner`` in parallel: the scalar reference engine.

    The starts are ``alpha0[s], k0[s]`` with their stored first episodes
    (``first_status``, ``first_d``: status and D); ``integrator`` is an
    integrator code. ``status`` (int64, (n_pairs, n_starts)) and ``out``
    (float64, (n_pairs, n_starts, N_LIFE)) receive the results. ``p`` is one
    parameter array, or rows of them with ``prow`` giving each start's
    (:func:`~slipadapt.kernels.starts.per_start`). ``env`` is the
    environment form of :func:`lifetime` (default :func:`fixed_world`); ``logs``, if given, a
    (n_pairs, n_starts, max_episodes, N_LOG) float64 array that receives every lifetime's log. Each task
    writes only its own cells and the memo cannot change a result, so results
    do not depend on the number of threads, the tasks or ``cache_rows``.
    """
    n_pairs = 1 if is_user_rule(learner) else learner[0].shape[0]
    tasks, n_task_starts = deal(alpha0.shape[0])
    env = fixed_world(int(interp[I_MAX_EPISODES])) if env is None else env
    n_memos = env_memos(env)
    rows = memo_rows(cache_rows, n_pairs, interp, None if n_memos == 1 else env_memo_episodes(env))
    ps, prow = per_start(p, alpha0.shape[0], prow)
    args = (tasks, n_task_starts, learner, int(integrator), alpha0, k0, first_status, first_d, interp, ps,
            loaded_rows(ps, env), prow, int(n_steps), rows, capacity(rows), status, out, env, n_memos,
            np.empty((0, 0, 0, N_LOG)) if logs is None else logs)
    kernel = (compiled_for(_lifetime_batch, args, parallel=True) if is_user_rule(learner)
              else _lifetime_batch_paper)
    with nb.parallel_chunksize(1):
        kernel(*args)


def run_lifetime_kernel(learner, integrator, alpha0, k0, interp, p, n_steps, out, log, start=0, env=None):
    """One lifetime of ``learner`` (its first rule pair) from (α0, k0), first episode included, with no memo.

    ``start`` is the index of the start the sensing noise of ``interp`` is keyed on; ``env`` the
    environment form of :func:`lifetime` (default :func:`fixed_world`).

    Writes the record ``out`` and the per-episode ``log``; returns the :class:`LifetimeEnd` code.
    """
    env = fixed_world(int(interp[I_MAX_EPISODES])) if env is None else env
    memos = new_memos(env_memos(env), 0, N_MEMO_VALUES, capacity(0))
    args = (learner, 0, int(integrator), float(alpha0), float(k0), interp, p, loaded_rows(p, env), int(n_steps),
            -1, 0.0, np.zeros((1, MEMORY_SLOTS)), memos, 0, out, log, int(start), env)
    kernel = compiled_for(lifetime.py_func, args) if is_user_rule(learner) else lifetime
    return kernel(*args)
