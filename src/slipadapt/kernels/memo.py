"""Episode memos in plain arrays: one open-addressing hash table per lane or task.

With the parameters fixed, an episode is a pure function of its attack angle
and stiffness (§2.1), and the same (α, k) recurs across the rule sets of one
start (§2.2), so a memo of earlier episodes gives bit for bit what a new run
would. Both lifetime engines keep one memo per start in flight (per lane, or
per task of the scalar engine) and clear it when they take a new start. A
numba typed dict per lane, kept in a typed list, cost about 45 ns of
reference counting for each access from the list; these tables are slices
of plain arrays and cost none.

Keys are compared with float ``==``, as a dict compares them; the hash is
taken of the bits of α + 0 and k + 0, so that −0 and +0, which compare
equal, hash alike. Clearing a table bumps its generation: a slot belongs to
the table only if it carries the current one, so nothing is overwritten.
"""

from __future__ import annotations

import numba as nb
import numpy as np

T_ALPHA, T_STIFFNESS, T_ROW, T_GENERATION = range(4)
"""Slots of a hash-table entry: the key (α in degrees, k in N/m), its row of values, its generation."""

_jit_inline = nb.njit(cache=True, error_model="numpy", inline="always")


def capacity(rows: int) -> int:
    """Hash-table size for a memo of ``rows`` entries: a power of two, at most half full."""
    return 1 << max(int(2 * max(rows, 1) - 1).bit_length(), 1)


@nb.njit(cache=True)
def new_memos(n_tables, rows, n_values, size):
    """``n_tables`` empty memos of ``rows`` entries with ``n_values`` float64 values each.

    ``size`` is :func:`capacity` of ``rows``. Returns ``memos`` = (table,
    values, generation, count): :func:`recall` and :func:`store` take the
    arrays they use, :func:`clear` the tuple, each with the memo's index.
    """
    table = np.zeros((n_tables, size, 4))
    values = np.empty((n_tables, rows, n_values))
    generation = np.ones(n_tables)
    count = np.zeros(n_tables, np.int64)
    return table, values, generation, count


@_jit_inline
def _home(alpha, k, mask):
    """First slot to probe for (α, k): the splitmix64 finalizer of the keys' bits, so that every bit of
    both keys reaches the low bits (round values such as 30.0 or 2e4 have all-zero low mantissas)."""
    a = np.uint64(np.float64(alpha + 0.0).view(np.uint64))
    b = np.uint64(np.float64(k + 0.0).view(np.uint64))
    h = a ^ (b * np.uint64(0x9E3779B97F4A7C15))
    h = (h ^ (h >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    h = (h ^ (h >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    h ^= h >> np.uint64(31)
    return np.int64(h & np.uint64(mask))


@_jit_inline
def recall(table, generation, j, alpha, k):
    """Row of memo ``j``'s values for (α, k), or −1 if it holds none."""
    mask = table.shape[1] - 1
    gen = generation[j]
    i = _home(alpha, k, mask)
    while table[j, i, T_GENERATION] == gen:
        if table[j, i, T_ALPHA] == alpha and table[j, i, T_STIFFNESS] == k:
            return np.int64(table[j, i, T_ROW])
        i = (i + 1) & mask
    return np.int64(-1)


@_jit_inline
def store(table, values, generation, count, j, alpha, k):
    """Add (α, k) to memo ``j`` and return the row of ``values[j]`` to fill, or −1 if it is full.

    The key must not be in the memo yet (:func:`recall` first).
    """
    row = count[j]
    if row >= values.shape[1]:
        return np.int64(-1)
    mask = table.shape[1] - 1
    gen = generation[j]
    i = _home(alpha, k, mask)
    while table[j, i, T_GENERATION] == gen:
        i = (i + 1) & mask
    table[j, i, T_ALPHA] = alpha
    table[j, i, T_STIFFNESS] = k
    table[j, i, T_ROW] = row
    table[j, i, T_GENERATION] = gen
    count[j] = row + 1
    return row


@_jit_inline
def clear(memos, j):
    """Empty memo ``j`` of :func:`new_memos`' ``memos``."""
    _, _, generation, count = memos
    generation[j] += 1.0
    count[j] = 0


M_STATUS, M_DISTANCE, M_STEPS, M_END_VX = range(4)
"""Values of an episode memo: what the learning step needs of an episode (its :class:`EpisodeEnd`
status and D, m), its integration steps (for the work counts) and the horizontal velocity at its end
(m/s, for learners that sense it; the lane engines store with :func:`store_episode`, which leaves it
NaN)."""
N_MEMO_VALUES = 4


@_jit_inline
def recall_episode(memos, j, alpha, k):
    """Memo ``j``'s episode at (α, k): (status, D, steps), or status −1 if it holds none."""
    table, values, generation, _ = memos
    row = recall(table, generation, j, alpha, k)
    if row < 0:
        return -1, np.nan, 0.0
    return int(values[j, row, M_STATUS]), values[j, row, M_DISTANCE], values[j, row, M_STEPS]


@_jit_inline
def store_episode(memos, j, alpha, k, status, distance, steps):
    """Memoise the episode at (α, k) in memo ``j``, if it has a row left, with no end velocity (NaN)."""
    store_sensed(memos, j, alpha, k, status, distance, steps, np.nan)


@_jit_inline
def recall_sensed(memos, j, alpha, k):
    """Memo ``j``'s episode at (α, k) as :func:`store_sensed` stored it: (status, D, vx at the end),
    or status −1 if it holds none."""
    table, values, generation, _ = memos
    row = recall(table, generation, j, alpha, k)
    if row < 0:
        return -1, np.nan, np.nan
    return int(values[j, row, M_STATUS]), values[j, row, M_DISTANCE], values[j, row, M_END_VX]


@_jit_inline
def store_sensed(memos, j, alpha, k, status, distance, steps, vx):
    """Memoise the episode at (α, k) in memo ``j``, if it has a row left: its status, D (m), integration
    steps and the horizontal velocity at its end (m/s)."""
    table, values, generation, count = memos
    row = store(table, values, generation, count, j, alpha, k)
    if row >= 0:
        values[j, row, M_STATUS] = status
        values[j, row, M_DISTANCE] = distance
        values[j, row, M_STEPS] = steps
        values[j, row, M_END_VX] = vx
