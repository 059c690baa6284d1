"""Many lifetimes at once: rule pairs × grid starts, run by the parallel kernel.

Every lifetime starts with the episode at its start (α0, k0), which is the
same for every rule set; those first episodes are run once per grid
(:class:`FirstEpisodes`) and reused.

Two engines give bit-identical results (``tests/test_lanes.py``): ``"lanes"``
(:mod:`slipadapt.kernels.lanes`, SIMD lanes, the default) and ``"scalar"``
(:func:`slipadapt.kernels.learning.lifetime_batch`, the readable reference).
The ``path_length`` reading of D always runs on the scalar engine, because
the lanes do not track the path.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .errors import InputError
from .grid import Grid
from .interpretation import Distance, Interpretation
from .kernels.euler import euler_batch
from .kernels.lanes import lanes_batch
from .kernels.layout import N_LIFE, N_OUT, N_RULE
from .kernels.learning import lifetime_batch
from .params import SLIPParams

ENGINES = ("lanes", "scalar")
"""Lifetime engines of :func:`run_pairs`."""


@dataclass(frozen=True)
class FirstEpisodes:
    """The first (non-learning) episode of every grid start, shared by all rule sets."""

    alpha0: np.ndarray
    stiffness0: np.ndarray
    status: np.ndarray
    record: np.ndarray

    @classmethod
    def run(cls, grid: Grid, params: SLIPParams) -> "FirstEpisodes":
        """Simulate the grid's starts once (the §3.1 baseline episodes)."""
        alpha0, k0 = grid.pairs()
        status = np.empty(grid.size, np.int64)
        record = np.empty((grid.size, N_OUT))
        euler_batch(alpha0, k0, params.as_array(), params.n_steps, status, record)
        return cls(alpha0, k0, status, record)


def run_pairs(angle_rules: np.ndarray, stiffness_rules: np.ndarray, adapt_angle: bool,
              adapt_stiffness: bool, first: FirstEpisodes, interpretation: Interpretation,
              params: SLIPParams, engine: str = "lanes") -> tuple[np.ndarray, np.ndarray]:
    """Run lifetimes for every pair r = (angle_rules[r], stiffness_rules[r]) from every start.

    ``engine`` is one of :data:`ENGINES`; both give the same results.

    Returns (status, out): :class:`~slipadapt.status.LifetimeEnd` codes of
    shape (n_pairs, n_starts) and records (n_pairs, n_starts, N_LIFE).
    """
    angle_rules = np.ascontiguousarray(angle_rules, dtype=np.float64).reshape(-1, N_RULE)
    stiffness_rules = np.ascontiguousarray(stiffness_rules, dtype=np.float64).reshape(-1, N_RULE)
    if angle_rules.shape != stiffness_rules.shape:
        raise ValueError("angle and stiffness rule arrays must pair up one to one")
    n_pairs, n_starts = angle_rules.shape[0], first.alpha0.size
    status = np.empty((n_pairs, n_starts), np.int64)
    out = np.empty((n_pairs, n_starts, N_LIFE))
    if engine not in ENGINES:
        raise InputError(f"engine must be one of {', '.join(ENGINES)}, got {engine!r}")
    if engine == "lanes" and interpretation.distance is not Distance.PATH_LENGTH:
        kernel = lanes_batch
    else:
        kernel = lifetime_batch
    kernel(first.alpha0, first.stiffness0, first.status, first.record, angle_rules, stiffness_rules,
           adapt_angle, adapt_stiffness, interpretation.as_array(), params.as_array(), params.n_steps,
           status, out)
    return status, out
