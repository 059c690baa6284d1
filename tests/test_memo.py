"""The array memos behave as one dict per lane, keyed by float equality."""

import numba as nb
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from slipadapt.kernels.memo import capacity, clear, new_memos, recall, store


@nb.njit
def _recall(memos, j, a, k):
    table, values, generation, count = memos
    row = recall(table, generation, j, a, k)
    return -1.0 if row < 0 else values[j, row, 0]


@nb.njit
def _store(memos, j, a, k, v):
    table, values, generation, count = memos
    row = store(table, values, generation, count, j, a, k)
    if row >= 0:
        values[j, row, 0] = v
    return row


@nb.njit
def _clear(memos, j):
    clear(memos, j)


# few distinct values, so keys repeat, collide in small tables and include -0.0 beside 0.0
VALUE = st.sampled_from([0.0, -0.0, 1.0, 2.5, 30.0, 30.000000000000004, 1e4, 2e4, np.nan])
OPS = st.lists(st.tuples(st.sampled_from(["store", "recall", "clear"]), st.integers(0, 2), VALUE, VALUE),
               max_size=120)


@settings(max_examples=200, deadline=None)
@given(ops=OPS, rows=st.integers(1, 12))
def test_memos_match_a_dict_per_table(ops, rows):
    memos = new_memos(3, rows, 1, capacity(rows))
    ref = [{}, {}, {}]
    stored = [0, 0, 0]  # rows taken, NaN keys included: they are stored but, as in a dict, never found
    for n, (op, j, a, k) in enumerate(ops):
        key = (a + 0.0, k + 0.0)  # a dict keyed by float ==: -0.0 and 0.0 are one key
        found = key in ref[j]
        if op == "store":
            if found:
                continue  # store is only called for keys not yet in the memo
            row = _store(memos, j, a, k, float(n))
            assert row == (stored[j] if stored[j] < rows else -1)
            if row >= 0:
                stored[j] += 1
                if not (np.isnan(a) or np.isnan(k)):
                    ref[j][key] = float(n)
        elif op == "recall":
            assert _recall(memos, j, a, k) == (ref[j][key] if found else -1.0)
        else:
            _clear(memos, j)
            ref[j], stored[j] = {}, 0
    for j in range(3):  # everything stored is still there, in its own table only
        for (a, k), v in ref[j].items():
            assert _recall(memos, j, a, k) == v


def test_capacity_keeps_tables_at_most_half_full():
    for rows in (1, 2, 3, 5, 1000, 1 << 15):
        size = capacity(rows)
        assert size >= 2 * rows and size & (size - 1) == 0 and size < 4 * rows + 2
    memos = new_memos(1, 1000, 1, capacity(1000))
    for i in range(1000):
        assert _store(memos, 0, float(i), 2e4, float(i)) == i
    assert _store(memos, 0, -1.0, 2e4, 0.0) == -1
    assert all(_recall(memos, 0, float(i), 2e4) == i for i in range(1000))


def test_minus_zero_is_the_same_key_and_clear_empties_one_memo():
    memos = new_memos(2, 64, 1, capacity(64))
    assert _store(memos, 0, 0.0, 2e4, 7.0) == 0
    assert _store(memos, 1, 30.0, 0.0, 8.0) == 0
    assert _recall(memos, 0, -0.0, 2e4) == 7.0
    assert _recall(memos, 1, 30.0, -0.0) == 8.0
    _clear(memos, 0)
    assert _recall(memos, 0, 0.0, 2e4) == -1.0
    assert _recall(memos, 1, 30.0, 0.0) == 8.0
    assert _store(memos, 0, 1.0, 1.0, 9.0) == 0  # rows are reused after a clear
