"""Parameter rows per start: every start of a batch may begin its episodes from its own apex state.

The paper starts every episode at one apex state (§2.1), so a batch has one
parameter array ``p``. Under start-state noise (issue 12) each start draws
its own apex height and forward speed, and so has its own row. The batch
kernels take ``ps``, a (rows, N_P) array of distinct parameter rows, and
``prow``, the row of each start; the paper's batches have one row, which
every start uses, so they compute exactly what they computed before.
Only the start state (x0, y0, vx0, vy0) may differ between rows.
"""

from __future__ import annotations

import numpy as np


def per_start(p: np.ndarray, n_starts: int, prow: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``(ps, prow)`` for a batch of ``n_starts``: ``p`` as a 2-D array of rows and each start's row.

    ``p`` is one parameter array (every start uses it; ``prow`` must be None) or
    a 2-D array of rows with ``prow`` giving each start's row.
    """
    p = np.asarray(p, dtype=np.float64)
    if p.ndim == 1:
        if prow is not None:
            raise ValueError("prow needs a 2-D array of parameter rows")
        return np.ascontiguousarray(p[None, :]), np.zeros(n_starts, np.int64)
    if prow is None or np.shape(prow) != (n_starts,):
        raise ValueError("a 2-D parameter array needs prow, one row index per start")
    prow = np.ascontiguousarray(prow, dtype=np.int64)
    if n_starts and (prow.min() < 0 or prow.max() >= p.shape[0]):
        raise ValueError("prow indexes rows the parameter array does not have")
    return np.ascontiguousarray(p), prow
