"""The lifetimes of a task's starts, dealt to lanes: what each lane simulates next (§2.2).

A lane engine (:mod:`~slipadapt.kernels.lanes` for Euler,
:mod:`~slipadapt.kernels.exact_lanes` for the exact integrator) keeps
:data:`LANES` starts in flight, one per lane. Each lane works through its
start's rule pairs exactly as the scalar engine
(:func:`~slipadapt.kernels.learning.lifetime_batch`) does: same pairs in the
same order, the same learning steps, the same memo hits. This module holds
that bookkeeping, so that both engines share it: :func:`next_episode` runs a
lane's learning steps until it needs an episode the memo does not hold, and
:func:`drain` finishes a lane's start on the scalar kernel.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .layout import N_LOG, N_OUT, O_STEPS
from .learning import (
    CONTINUE,
    MEMORY_SLOTS,
    episode_distance,
    learning_step,
    record_lifetime,
    reset_memory,
    rule_pairs,
    simulate,
)
from .memo import clear, recall_episode, store_episode
from .sensing import sensed

LANES = 16
"""Starts in flight per task (one AVX-512 register holds 8 float64; 16 measured fastest for Euler)."""
DRAIN_LANES = 6
"""Below this many busy lanes, with no start left to take, the task finishes on the scalar kernel."""

ST_SIMULATED_EPISODES, ST_SIMULATED_STEPS, ST_MEMO_EPISODES, ST_MEMO_STEPS, ST_DESCENT_STEPS = range(5)
STATS = ("simulated_episodes", "simulated_steps", "memo_episodes", "memo_steps", "descent_steps")
"""The work a lane engine counts, in the order of the ``ST_*`` slots: episodes simulated and their
integration steps, then those the memo served, then how many of the simulated steps the shared apex
descent supplied (Euler only)."""

B_START, B_PAIR, B_EPISODE, B_READY = range(4)
"""Rows of a book's integer array: the lane's start (−1 once it has none), its current rule pair, its
current episode (0-based), and the status of its finished episode (−1: begin a lifetime)."""
B_ALPHA, B_STIFFNESS, B_D_PREV, B_READY_D = range(4)
"""Rows of a book's float array: the lane's α (°) and k (N/m) of the episode it needs or runs, the
previous D and the D of its finished episode (m)."""

_jit = nb.njit(cache=True, error_model="numpy")
_jit_inline = nb.njit(cache=True, error_model="numpy", inline="always")


@_jit
def new_book(starts):
    """A task's bookkeeping: (ints, floats, memory, queue), the first :data:`LANES` starts dealt to the lanes.

    ``memory`` holds each lane's user-rule slots; ``queue[0]`` is the next of ``starts`` to deal.
    """
    ints = np.zeros((4, LANES), np.int64)
    ints[B_START, :] = -1
    ints[B_READY, :] = -1
    floats = np.zeros((4, LANES))
    memory = np.zeros((LANES, MEMORY_SLOTS))
    queue = np.zeros(1, np.int64)
    for j in range(LANES):
        if queue[0] < starts.shape[0]:
            ints[B_START, j] = starts[queue[0]]
            queue[0] += 1
            ints[B_PAIR, j] = -1
    return ints, floats, memory, queue


@_jit_inline
def next_episode(j, book, starts, learner, alpha0, k0, first_status, first_d, interp, memos, no_log, status, out,
                 stats):
    """Run lane ``j``'s learning steps from its finished episode until it needs a new one.

    Returns True with the episode's α and k in the book's floats, or False when the lane has no work
    left. Finished lifetimes go into ``status`` and ``out``; episodes the lane's memo holds are taken
    from it and counted in ``stats``.
    """
    ints, floats, memory, queue = book
    n_pairs = rule_pairs(learner)
    st = ints[B_READY, j]
    d = floats[B_READY_D, j]
    ints[B_READY, j] = -1
    while True:
        s = ints[B_START, j]
        if st < 0:  # begin the lane's next lifetime with its stored first episode
            ints[B_PAIR, j] += 1
            if ints[B_PAIR, j] == n_pairs:
                if queue[0] == starts.shape[0]:
                    ints[B_START, j] = -1
                    return False
                s = starts[queue[0]]
                ints[B_START, j] = s
                queue[0] += 1
                ints[B_PAIR, j] = 0
                clear(memos, j)
            ints[B_EPISODE, j] = 0
            floats[B_ALPHA, j] = alpha0[s]
            floats[B_STIFFNESS, j] = k0[s]
            floats[B_D_PREV, j] = 0.0
            reset_memory(learner, memory, j)
            st = first_status[s]
            d = first_d[s]
        r = ints[B_PAIR, j]
        e = ints[B_EPISODE, j]
        code, a, kk, d = learning_step(learner, r, e, floats[B_ALPHA, j], floats[B_STIFFNESS, j],
                                       floats[B_D_PREV, j], st, sensed(d, interp, s, e), interp, memory, j, no_log)
        if code != CONTINUE:
            status[r, s] = code
            record_lifetime(out[r, s], ints[B_EPISODE, j], a, kk, d)
            st = -1
            continue
        ints[B_EPISODE, j] += 1
        floats[B_ALPHA, j] = a
        floats[B_STIFFNESS, j] = kk
        floats[B_D_PREV, j] = d
        st, d, steps = recall_episode(memos, j, a, kk)
        if st >= 0:
            stats[ST_MEMO_EPISODES] += 1.0
            stats[ST_MEMO_STEPS] += steps
            continue
        return True


@_jit_inline
def finished(j, book, status_code, distance, steps, memos, stats):
    """Hand lane ``j``'s finished episode (status, D in m, integration steps) to its book and memo."""
    ints, floats, _, _ = book
    ints[B_READY, j] = status_code
    floats[B_READY_D, j] = distance
    stats[ST_SIMULATED_EPISODES] += 1.0
    stats[ST_SIMULATED_STEPS] += steps
    store_episode(memos, j, floats[B_ALPHA, j], floats[B_STIFFNESS, j], status_code, distance, steps)


@_jit
def drain(j, book, learner, integrator, alpha0, k0, first_status, first_d, interp, ps, prow, n_steps, memos, status,
          out, stats):
    """Finish lane ``j``'s start on the scalar kernel: its current episode, then the rest of its pairs.

    The start simulates with its row ``ps[prow[s]]`` of the parameters (:mod:`~slipadapt.kernels.starts`).

    The same steps as :func:`~slipadapt.kernels.learning.lifetime` with the
    lane's memo, written out so that the work done is counted in ``stats``.
    """
    ints, floats, memory, _ = book
    s, r, e = ints[B_START, j], ints[B_PAIR, j], ints[B_EPISODE, j]
    p = ps[prow[s]]
    alpha, k, d_prev = floats[B_ALPHA, j], floats[B_STIFFNESS, j], floats[B_D_PREV, j]
    no_log = np.empty((0, N_LOG))
    rec = np.empty(N_OUT)
    n_pairs = rule_pairs(learner)
    while True:
        st, d, steps = recall_episode(memos, j, alpha, k)
        if st >= 0:
            stats[ST_MEMO_EPISODES] += 1.0
            stats[ST_MEMO_STEPS] += steps
        else:
            st = simulate(integrator, alpha, k, p, n_steps, rec)
            d = episode_distance(st, rec, interp, p)
            stats[ST_SIMULATED_EPISODES] += 1.0
            stats[ST_SIMULATED_STEPS] += rec[O_STEPS]
            store_episode(memos, j, alpha, k, st, d, rec[O_STEPS])
        code, alpha, k, d_prev = learning_step(learner, r, e, alpha, k, d_prev, st, sensed(d, interp, s, e), interp,
                                               memory, j, no_log)
        while code != CONTINUE:
            status[r, s] = code
            record_lifetime(out[r, s], e, alpha, k, d_prev)
            r += 1
            if r == n_pairs:
                return
            e = 0
            reset_memory(learner, memory, j)
            code, alpha, k, d_prev = learning_step(learner, r, 0, alpha0[s], k0[s], 0.0, first_status[s],
                                                   sensed(first_d[s], interp, s, 0), interp, memory, j, no_log)
        e += 1
