"""Lifetimes in SIMD lanes: :data:`LANES` starts advance together, one episode per lane.

The scalar kernel (:func:`~slipadapt.kernels.learning.lifetime_batch`) runs
one start's lifetimes, rule pair after rule pair, through one episode memo.
Here a task keeps :data:`LANES` starts in flight, each in its own lane with
its own memo, and works through them exactly as the scalar kernel would:
same pairs in the same order, same memo hits. Only the episodes the memo
cannot serve are simulated, and those run in lanes: every lane holds one
episode in a column of a (state, lane) array, and :func:`advance` steps all
lanes with branch-free code that the compiler vectorises across lanes.

Four fifths of a sweep's Euler steps are flight, where the division and the
square root that bound :func:`advance` are not needed. So a new episode does
not start at the apex but at the step before its first touchdown, taken from
the shared apex descent (:mod:`~slipadapt.kernels.descent`), and a lane found
in flight after a burst flies on its own, two lanes at a time in scalar code
(:func:`fly_all`), without testing the guards on the steps that
:mod:`~slipadapt.kernels.flight` proves clear of them, up to the step before
it lands or through the step that falls; :func:`advance` then takes the
touchdown step and the stance. Between bursts of
:data:`SYNC_STEPS` steps, lanes whose episode ended go
through the learning step (:func:`~slipadapt.kernels.learning.learning_step`,
the same code as the scalar path, for the paper's rules or a user's) until they need a new episode, begin the
next pair, or take the next start from the task's queue. When the queue is
empty and fewer than :data:`DRAIN_LANES` lanes are still busy, the rest of
their work runs on the scalar kernel, which is faster than a mostly idle
vector.

Each lane performs exactly the floating-point operations of
:func:`~slipadapt.kernels.euler._step` in the same order (selects replace
branches; no fused multiply-adds; a flight step is the same operations with
a = (0, −g)), so results are bit for bit those of the scalar kernel
(``tests/test_lanes.py``). The horizontal path length is not
tracked, since that accumulator stops the compiler from vectorising the lane
loop; :func:`slipadapt.simulation.engine.run_lifetimes` uses the scalar kernel
for the ``path_length`` reading of D. The lanes integrate with Euler only.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..model.integrators import EULER_CODE
from ..model.status import EpisodeEnd
from .descent import D_VX, D_VY, D_X, D_Y, descent_steps, descent_table
from .euler import DEG
from .flight import clear_steps, coast, coast_pair
from .lane_lifetimes import (
    B_ALPHA,
    B_START,
    B_STIFFNESS,
    DRAIN_LANES,
    LANES,
    ST_DESCENT_STEPS,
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
    P_DT,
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

SYNC_STEPS = 64
"""Euler steps of :func:`advance` between checks for lanes that finished or lifted off (on 100
literal angle rule sets, 2026-12-12: 64 and 32 within this VM's noise, 16, 24 and 128 slower)."""

# rows of the lane state array
S_X, S_Y, S_VX, S_VY, S_STANCE, S_FOOT, S_LEG, S_W, S_YTD, S_FDX = range(10)
S_RUN, S_STEPS, S_FELL, S_TOUCH = range(10, 14)
N_STATE = 14

_TIME = int(EpisodeEnd.TIME)
_FALL = int(EpisodeEnd.FALL)
_jit = nb.njit(cache=True, error_model="numpy")
_jit_inline = nb.njit(cache=True, error_model="numpy", inline="always")


@_jit
def advance(S, n_sync, l0, g, dt, n_steps):
    """Advance every running lane of ``S`` by up to ``n_sync`` Euler steps (§2.1).

    The lane loop reads every value into a local first and writes back with
    selects; its bound is read from the array, not a constant, so that the
    compiler vectorises the lane loop instead of unrolling it.
    """
    n_lanes = S.shape[1]
    for _ in range(n_sync):
        for j in range(n_lanes):
            x = S[S_X, j]
            y = S[S_Y, j]
            vx = S[S_VX, j]
            vy = S[S_VY, j]
            st = S[S_STANCE, j]
            foot = S[S_FOOT, j]
            leg = S[S_LEG, j]
            w = S[S_W, j]
            y_td = S[S_YTD, j]
            foot_dx = S[S_FDX, j]
            run = S[S_RUN, j] > 0.0
            steps = S[S_STEPS, j]
            fell = S[S_FELL, j]
            touches = S[S_TOUCH, j]
            stance = st > 0.0
            s = w * (l0 - leg) / leg
            ax = s * (x - foot) if stance else 0.0
            ay = s * y - g if stance else -g
            xn = x + dt * vx
            yn = y + dt * vy
            vxn = vx + dt * ax
            vyn = vy + dt * ay
            down = yn < 0.0
            touch = (~stance) & (y > y_td) & (yn <= y_td)
            foot_n = xn + foot_dx if touch else foot
            dx = xn - foot_n
            leg_n = math.sqrt(dx * dx + yn * yn)
            lift = stance & (leg_n >= l0)
            stance_n = (stance & ~lift) | touch
            go = run & ~down
            S[S_X, j] = xn if run else x
            S[S_Y, j] = yn if run else y
            S[S_VX, j] = vxn if run else vx
            S[S_VY, j] = vyn if run else vy
            S[S_FOOT, j] = foot_n if go else foot
            S[S_LEG, j] = leg_n if go else leg
            S[S_STANCE, j] = (1.0 if stance_n else 0.0) if go else st
            S[S_TOUCH, j] = touches + 1.0 if (go & touch) else touches
            steps_n = steps + 1.0 if run else steps
            S[S_STEPS, j] = steps_n
            S[S_FELL, j] = 1.0 if (run & down) else fell
            S[S_RUN, j] = 1.0 if (go & (steps_n < n_steps)) else 0.0


@_jit
def start_episode(S, j, alpha_deg, stiffness, p):
    """Put a new episode at (α in degrees, k in N/m) from the start state of ``p`` into lane ``j``."""
    l0 = p[P_REST_LENGTH]
    a = alpha_deg * DEG
    S[S_X, j] = p[P_X0]
    S[S_Y, j] = p[P_Y0]
    S[S_VX, j] = p[P_VX0]
    S[S_VY, j] = p[P_VY0]
    S[S_STANCE, j] = 0.0
    S[S_FOOT, j] = np.nan
    S[S_LEG, j] = l0
    S[S_W, j] = stiffness / p[P_MASS]
    S[S_YTD, j] = l0 * math.sin(a)
    S[S_FDX, j] = l0 * math.cos(a)
    S[S_RUN, j] = 1.0
    S[S_STEPS, j] = 0.0
    S[S_FELL, j] = 0.0
    S[S_TOUCH, j] = 0.0


@_jit
def skip_descent(S, j, table, top, fell, n_steps):
    """Move lane ``j``'s new episode along the shared apex descent to the step before its first
    touchdown or fall (:mod:`~slipadapt.kernels.descent`); return the steps skipped.

    Those steps are exactly what :func:`advance` would compute. The leg length
    is left at l0: in flight it is not used, and the touchdown step sets it.
    """
    i = descent_steps(table, top, fell, S[S_YTD, j])
    S[S_X, j] = table[i, D_X]
    S[S_Y, j] = table[i, D_Y]
    S[S_VX, j] = table[i, D_VX]
    S[S_VY, j] = table[i, D_VY]
    S[S_STEPS, j] = i
    if i >= n_steps:
        S[S_RUN, j] = 0.0
    return i


@_jit_inline
def _land(S, j, x, y, vx, vy, steps, g, dt, n_steps):
    """Guarded flight steps for lane ``j`` from this state up to the step before it touches down, or
    through the step that falls; write the state back into the lane.

    The step that touches down is left to :func:`advance`; a fall ends the
    episode here, as :func:`advance` would end it, and so does reaching
    ``n_steps``.
    """
    ax = 0.0
    ay = -g
    y_td = S[S_YTD, j]
    n = 0  # steps taken: counted as an integer, since step counts are whole numbers below 2**53
    fell = False
    for _ in range(int(n_steps - steps)):
        yn = y + dt * vy
        if yn >= 0.0 and y > y_td and yn <= y_td:
            break
        x = x + dt * vx
        y = yn
        vx = vx + dt * ax
        vy = vy + dt * ay
        n += 1
        if yn < 0.0:
            fell = True
            break
    steps += n
    S[S_X, j] = x
    S[S_Y, j] = y
    S[S_VX, j] = vx
    S[S_VY, j] = vy
    S[S_STEPS, j] = steps
    if fell:
        S[S_FELL, j] = 1.0
    if fell or steps >= n_steps:
        S[S_RUN, j] = 0.0


@_jit
def fly(S, j, g, dt, n_steps):
    """Run lane ``j``'s flight on its own, up to the step before it touches down, or until it falls.

    The same operations as a flight step of :func:`advance` (a = (0, −g)), in
    registers and without the division and square root that every lane of
    :func:`advance` pays. The steps that :func:`~slipadapt.kernels.flight.clear_steps`
    proves clear of both guards are taken without testing them
    (:func:`~slipadapt.kernels.flight.coast`), the rest one by one. The
    touchdown step is left to :func:`advance`; a fall, or a step count that
    reaches ``n_steps``, ends the episode, as in :func:`advance`.
    """
    x, y, vx, vy, steps = S[S_X, j], S[S_Y, j], S[S_VX, j], S[S_VY, j], S[S_STEPS, j]
    n = clear_steps(y, vy, S[S_YTD, j], g, dt, n_steps - steps)
    x, y, vx, vy = coast(x, y, vx, vy, n, g, dt)
    _land(S, j, x, y, vx, vy, steps + n, g, dt, n_steps)


@_jit
def fly_pair(S, a, b, g, dt, n_steps):
    """:func:`fly` for lanes ``a`` and ``b``, both in flight.

    A flight is a chain of dependent additions, so two of them coast together
    (:func:`~slipadapt.kernels.flight.coast_pair`) for as many steps as both
    are clear; the longer flight then coasts on alone. On 200,000 typical
    flights (this machine, 2026-12-13) that took 0.67 ns a lane-step, against
    0.86 ns for :func:`fly` on each lane.
    """
    xa, ya, vxa, vya, steps_a = S[S_X, a], S[S_Y, a], S[S_VX, a], S[S_VY, a], S[S_STEPS, a]
    xb, yb, vxb, vyb, steps_b = S[S_X, b], S[S_Y, b], S[S_VX, b], S[S_VY, b], S[S_STEPS, b]
    na = clear_steps(ya, vya, S[S_YTD, a], g, dt, n_steps - steps_a)
    nb = clear_steps(yb, vyb, S[S_YTD, b], g, dt, n_steps - steps_b)
    both = min(na, nb)
    xa, ya, vxa, vya, xb, yb, vxb, vyb = coast_pair(xa, ya, vxa, vya, xb, yb, vxb, vyb, both, g, dt)
    xa, ya, vxa, vya = coast(xa, ya, vxa, vya, na - both, g, dt)
    xb, yb, vxb, vyb = coast(xb, yb, vxb, vyb, nb - both, g, dt)
    _land(S, a, xa, ya, vxa, vya, steps_a + na, g, dt, n_steps)
    _land(S, b, xb, yb, vxb, vyb, steps_b + nb, g, dt, n_steps)


@_jit_inline
def fly_all(S, busy, g, dt, n_steps):
    """Fly every lane that is ``busy``, running and in flight (after a burst of :func:`advance`),
    in pairs through :func:`fly_pair`."""
    # inlined into lane_task: as a call of its own it measured about 18% slower on the literal angle sweep
    waiting = -1  # a lane in flight without a partner yet
    for j in range(S.shape[1]):
        if busy[j] and S[S_RUN, j] > 0.0 and S[S_STANCE, j] == 0.0:
            if waiting < 0:
                waiting = j
            else:
                fly_pair(S, waiting, j, g, dt, n_steps)
                waiting = -1
    if waiting >= 0:
        fly(S, waiting, g, dt, n_steps)


@_jit
def finish_episode(S, j, dt, rec):
    """Write lane ``j``'s finished episode as an :func:`euler_episode` record; return its status."""
    rec[O_DISTANCE] = S[S_X, j]
    rec[O_DURATION] = S[S_STEPS, j] * dt
    rec[O_STEPS] = S[S_STEPS, j]
    rec[O_STANCE_PHASES] = S[S_TOUCH, j]
    rec[O_X] = S[S_X, j]
    rec[O_Y] = S[S_Y, j]
    rec[O_VX] = S[S_VX, j]
    rec[O_VY] = S[S_VY, j]
    rec[O_STANCE] = S[S_STANCE, j]
    rec[O_FOOT_X] = S[S_FOOT, j]
    rec[O_PATH] = np.nan
    return _FALL if S[S_FELL, j] > 0.0 else _TIME


@_jit
def lane_task(starts, learner, alpha0, k0, first_status, first_d, interp, ps, prow, n_steps, cache_rows, table_size,
              descents, lengths, tops, fells, status, out, stats):
    """Every lifetime (all rule pairs of ``learner``) of the given ``starts``, in lanes.

    Writes ``status[r, s]`` and ``out[r, s]`` for every pair r and start s in
    ``starts``, exactly as :func:`~slipadapt.kernels.learning.lifetime_batch`,
    and adds the work done to ``stats`` (slots ``ST_*`` of
    :mod:`~slipadapt.kernels.lane_lifetimes`). ``first_d`` is
    :func:`~slipadapt.kernels.learning.first_distances`; each lane's memo holds
    ``cache_rows`` episodes in a hash table of ``table_size``
    (:func:`~slipadapt.kernels.memo.capacity`). Start s simulates with row
    ``ps[prow[s]]`` of the parameters (:mod:`~slipadapt.kernels.starts`);
    ``descents[q, :lengths[q]]``, ``tops[q]`` and ``fells[q]`` are
    :func:`~slipadapt.kernels.descent.descent_table` of row q: each new
    episode starts at its first touchdown.

    The learning step needs only an episode's status and D, so a lane keeps
    just those (and the memo stores just those): no record is copied, and the
    loop creates no array views and takes no dict from a list, whose
    reference counts had cost about a sixth of a sweep's time.
    """
    S = np.zeros((N_STATE, LANES))
    busy = np.zeros(LANES, np.bool_)  # the lane is simulating an episode
    skipped = np.zeros(LANES)  # steps of the lane's episode taken from the shared descent
    rec = np.empty(N_OUT)
    memos = new_memos(LANES, cache_rows, N_MEMO_VALUES, table_size)
    book = new_book(starts)
    ints, floats, _, queue = book
    no_log = np.empty((0, N_LOG))
    l0, g, dt = ps[0, P_REST_LENGTH], ps[0, P_GRAVITY], ps[0, P_DT]
    n_steps_f = float(n_steps)
    running = 0
    while True:
        for j in range(LANES):
            if busy[j] or ints[B_START, j] < 0:
                continue
            if next_episode(j, book, starts, learner, alpha0, k0, first_status, first_d, interp, memos, no_log,
                            status, out, stats):
                q = prow[ints[B_START, j]]
                start_episode(S, j, floats[B_ALPHA, j], floats[B_STIFFNESS, j], ps[q])
                skipped[j] = skip_descent(S, j, descents[q, :lengths[q]], tops[q], fells[q], n_steps)
                busy[j] = True
                running += 1
        if running == 0:
            break
        if queue[0] == starts.shape[0] and running < DRAIN_LANES:
            for j in range(LANES):
                if busy[j]:
                    drain(j, book, learner, EULER_CODE, alpha0, k0, first_status, first_d, interp, ps, prow,
                          n_steps, memos, status, out, stats)
            break
        advance(S, SYNC_STEPS, l0, g, dt, n_steps_f)
        fly_all(S, busy, g, dt, n_steps_f)
        for j in range(LANES):
            if busy[j] and S[S_RUN, j] == 0.0:
                st = finish_episode(S, j, dt, rec)
                busy[j] = False
                running -= 1
                stats[ST_DESCENT_STEPS] += skipped[j]
                d = episode_distance(st, rec, interp, ps[prow[ints[B_START, j]]])
                finished(j, book, st, d, rec[O_STEPS], memos, stats)


def _lanes_batch(tasks, n_task_starts, learner, alpha0, k0, first_status, first_d, interp, ps, prow, n_steps,
                 cache_rows, table_size, descents, lengths, tops, fells, status, out, stats):
    for t in nb.prange(tasks.shape[0]):
        lane_task(tasks[t, :n_task_starts[t]], learner, alpha0, k0, first_status, first_d, interp, ps, prow, n_steps,
                  cache_rows, table_size, descents, lengths, tops, fells, status, out, stats[t])


_lanes_batch_paper = nb.njit(cache=True, parallel=True, error_model="numpy")(_lanes_batch)


def lanes_batch(learner, alpha0, k0, first_status, first_d, interp, p, n_steps, status, out,
                cache_rows=CACHE_ROWS, prow=None):
    """Drop-in for :func:`~slipadapt.kernels.learning.lifetime_batch` with Euler that simulates in lanes.

    The starts are dealt round-robin into :data:`~slipadapt.kernels.learning.TASKS`
    tasks, run in parallel, one task per thread at a time. Results do not
    depend on the number of threads or tasks, or on ``cache_rows`` (at least 1
    row is used). Returns the work done as a dict over :data:`STATS`: the
    stored first episodes are not counted, and an episode a lane had begun
    when its task drained to the scalar kernel counts once, with the scalar
    kernel's steps. Unlike the scalar kernel, every start needs its stored
    first episode (``first_status`` ≥ 0), as
    :class:`slipadapt.simulation.engine.FirstEpisodes` provides. ``p`` and
    ``prow`` are as :func:`~slipadapt.kernels.starts.per_start` takes them;
    each distinct row gets its own descent table.
    """
    n = alpha0.shape[0]
    n_pairs = 1 if is_user_rule(learner) else learner[0].shape[0]
    tasks, n_task_starts = deal(n)
    stats = np.zeros((tasks.shape[0], len(STATS)))
    if n == 0 or n_pairs == 0:
        return dict(zip(STATS, stats.sum(axis=0).tolist()))
    if (np.asarray(first_status) < 0).any():
        raise ValueError("lanes_batch needs every start's stored first episode (first_status >= 0)")
    ps, prow = per_start(p, n, prow)
    descents, lengths, tops, fells = descent_tables(ps, n_steps)
    rows = memo_rows(cache_rows, n_pairs, interp)
    args = (tasks, n_task_starts, learner, alpha0, k0, first_status, first_d, interp, ps, prow, int(n_steps), rows,
            capacity(rows), descents, lengths, tops, fells, status, out, stats)
    kernel = compiled_for(_lanes_batch, args, parallel=True) if is_user_rule(learner) else _lanes_batch_paper
    with nb.parallel_chunksize(1):
        kernel(*args)
    return dict(zip(STATS, stats.sum(axis=0).tolist()))


def descent_tables(ps: np.ndarray, n_steps: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`~slipadapt.kernels.descent.descent_table` of every row of ``ps``, stacked: (tables padded to
    the longest, each table's length, tops, whether each fell)."""
    made = [descent_table(ps[q], n_steps) for q in range(ps.shape[0])]
    lengths = np.array([table.shape[0] for table, _, _ in made], np.int64)
    tables = np.zeros((len(made), int(lengths.max()), 4))
    for q, (table, _, _) in enumerate(made):
        tables[q, :table.shape[0]] = table
    return (tables, lengths, np.array([top for _, top, _ in made], np.int64),
            np.array([fell for _, _, fell in made], np.bool_))
