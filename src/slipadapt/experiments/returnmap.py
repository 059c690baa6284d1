"""Periodic gaits of the apex return map (issue 15; Seyfarth et al. 2002, 2003).

The map y ↦ P(y) of one (α, k) at energy E is sampled on the apex heights
between the touchdown height l0·sin α and the highest apex E/(m·g). Its
periodic gaits are the roots of F(y) = P(y) − y: each sign change of F
between neighbouring successful samples is a bracket, refined by
Chandrupatla's method (:func:`scipy.optimize.elementwise.find_root`, all
brackets of a grid at once). Two fixed points closer than the sample
spacing, a tangency (F touching 0 without changing sign) and a fixed point
between a sample and a failure are not found; the samples set that
resolution.

Orbits iterate P from a start, as a 10-s episode does under ``exact``: the
paper's start (§2.1) is the apex y0 = 1 m, and an exact episode is its
orbit of strides until a fall or t = 10 s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import elementwise

from ..model import limits
from ..model.integrators import EULER, EXACT, check_integrator
from ..model.params import SLIPParams, check_alpha, check_stiffness
from ..model.status import StrideEnd
from ..results.provenance import provenance
from ..results.returnmap import FixedPoint, ReturnMap
from ..simulation.stride import apex_range, check_energy, check_inputs, default_energy, strides

EULER_SECANT = 0.005
"""Half-width (m) of the secant that stands for P′ under Euler, whose map jumps wherever a phase event
moves by one 1-ms step (jumps of ~1 mm; between them its local slope is not the map's); narrower where
the gait lies closer than twice this to the touchdown height. Near a steep P′ the secant's value, and so
the stability it implies, depends on this width."""

FIXED_POINT_TOL = 1e-10
"""A root under Euler counts as a fixed point only where |P(y*) − y*| ≤ this (m); others straddle a jump."""

_TOLERANCES = {"xatol": 1e-14, "xrtol": 0.0, "fatol": 1e-14, "frtol": 0.0}


def sample_heights(low, high, n: int) -> np.ndarray:
    """``n`` apex heights per row between ``low`` and ``high`` (m): the midpoints of ``n`` cells of equal
    width in u = sqrt(y − low), that is in the vertical speed at touchdown, sqrt(2g·u²).

    P changes fastest just above the touchdown height, where the stable
    gaits of the paper's box lie; these cells are narrowest there.
    """
    n = limits.APEX_SAMPLES.check(n, "samples")
    low, high = np.asarray(low, float), np.asarray(high, float)
    u = np.sqrt(high - low)[..., None] * (np.arange(n) + 0.5) / n
    return low[..., None] + u * u


def cell_edges(low: float, high: float, n: int) -> np.ndarray:
    """The ``n + 1`` edges (m) of the cells of :func:`sample_heights`."""
    u = math.sqrt(high - low) * np.arange(n + 1) / n
    return low + u * u


def cell_of(heights, low: float, high: float, n: int) -> np.ndarray:
    """The cell of :func:`sample_heights` that holds each height (int64), or ``n`` for none (NaN, below
    ``low`` or above ``high``)."""
    with np.errstate(invalid="ignore"):
        j = np.floor(np.sqrt(np.asarray(heights, float) - low) / math.sqrt(high - low) * n)
    return np.where(np.isfinite(j) & (j >= 0) & (j < n), j, n).astype(np.int64)


@dataclass(frozen=True)
class Roots:
    """Fixed points of many maps at once: row ``cell`` of the caller's arrays, y* (m), P′(y*), |P(y*) − y*| (m)."""

    cell: np.ndarray
    height: np.ndarray
    slope: np.ndarray
    residual: np.ndarray

    @property
    def stable(self) -> np.ndarray:
        """|P′(y*)| < 1."""
        return np.abs(self.slope) < 1.0


def find_fixed_points(alpha, stiffness, heights, next_heights, energy: float, params: SLIPParams,
                      integrator: str = EXACT) -> Roots:
    """Fixed points of the maps of rows (α_i, k_i) sampled at ``heights[i]`` with values ``next_heights[i]``.

    ``alpha`` and ``stiffness`` have one value per row; the result lists
    every root found, rows in order and heights increasing within a row.
    """
    f = next_heights - heights
    lo_f, hi_f = f[:, :-1], f[:, 1:]
    finite = np.isfinite(lo_f) & np.isfinite(hi_f)
    change = finite & (((lo_f < 0) != (hi_f < 0)) | (lo_f == 0))
    cell, j = np.nonzero(change)
    empty = np.empty(0)
    if cell.size == 0:
        return Roots(cell, empty, empty, empty)
    a = np.asarray(alpha, float)[cell]
    k = np.asarray(stiffness, float)[cell]
    lo, hi = heights[cell, j], heights[cell, j + 1]

    def residual(y, alpha, k):
        return strides(alpha, k, y, energy, params, integrator, check=False).next_height - y

    res = elementwise.find_root(residual, (lo, hi), args=(a, k), tolerances=_TOLERANCES)
    exact_zero = lo_f[cell, j] == 0
    y = np.where(exact_zero, lo, res.x)
    keep = np.isfinite(y) & (exact_zero | res.success)
    cell, a, k, y = cell[keep], a[keep], k[keep], y[keep]
    # a sample where P(y) − y is exactly 0 closes one bracket and opens the next: count it once
    first = np.r_[True, (cell[1:] != cell[:-1]) | (y[1:] != y[:-1])]
    cell, a, k, y = cell[first], a[first], k[first], y[first]
    at = strides(a, k, y, energy, params, integrator, check=False)
    residual = np.abs(at.next_height - y)
    if integrator == EULER:
        # A sign change across one of the map's jumps is no fixed point: P(y) = y nowhere in the bracket.
        real = residual <= FIXED_POINT_TOL
        cell, a, k, y, residual = cell[real], a[real], k[real], y[real], residual[real]
        # the secant stays above the touchdown height, where the map is defined
        h = np.minimum(EULER_SECANT, 0.5 * (y - params.rest_length * np.sin(np.radians(a))))
        up = strides(a, k, y + h, energy, params, integrator, check=False).next_height
        down = strides(a, k, y - h, energy, params, integrator, check=False).next_height
        slope = (up - down) / (2 * h)
    else:
        slope = at.slope
    return Roots(cell, y, slope, residual)


def return_map(alpha_deg: float, stiffness: float, samples: int = 1000, energy: float | None = None,
               params: SLIPParams | None = None, integrator: str = EXACT) -> ReturnMap:
    """P over ``samples`` apex heights of one (α (°), k (N/m)) at energy ``energy`` (J; default the start's),
    with every fixed point found and its stability.

    Raises :class:`~slipadapt.errors.InputError` for α, k or the energy
    out of range, and for an energy too low to reach touchdown.
    """
    params = SLIPParams() if params is None else params
    alpha_deg, stiffness = check_alpha(alpha_deg), check_stiffness(stiffness)
    integrator = check_integrator(integrator)
    energy = default_energy(energy, params)
    y_td, y_max = apex_range(alpha_deg, energy, params)
    y = sample_heights(y_td, y_max, samples)[None, :]
    run = strides(alpha_deg, stiffness, y, energy, params, integrator, check=False)
    roots = find_fixed_points([alpha_deg], [stiffness], y, run.next_height, energy, params, integrator)
    points = tuple(FixedPoint(float(h), float(s), bool(abs(s) < 1.0), float(r))
                   for h, s, r in zip(roots.height, roots.slope, roots.residual))
    return ReturnMap(alpha_deg, stiffness, energy, integrator, y[0], run.next_height[0], run.end[0], y_td, y_max,
                     points, provenance(params=params, integrator=integrator))


ORBIT_CONVERGED = "converged"
ORBIT_ELSEWHERE = "elsewhere"
ORBIT_FAILED = "failed"
ORBIT_RUNNING = "running"

TARGET_TOL = 1e-6
"""An orbit has reached its target gait once |y_n − y*| ≤ this (m)."""


@dataclass(frozen=True)
class Orbits:
    """Orbits y_{n+1} = P(y_n) of many (α, k) from their starts, element by element.

    Attributes
    ----------
    state : numpy.ndarray of str
        ``"converged"`` (at its target gait, |y_n − y*| ≤ :data:`TARGET_TOL`, or without a target at a
        gait, |y_{n+1} − y_n| ≤ tol), ``"elsewhere"`` (at another gait than its target), ``"failed"`` (a
        stride failed) or ``"running"`` (none of these within the strides allowed).
    strides : numpy.ndarray of int
        Strides completed.
    failure : numpy.ndarray of int
        The failed stride's :class:`StrideEnd` code (``APEX`` where none failed).
    failure_time : numpy.ndarray
        Time of the failure from the start, s (inf where none failed): the fall, or the lift-off
        after which there is no apex.
    height : numpy.ndarray
        The last apex height reached, m.
    time : numpy.ndarray
        Time of the last apex reached, s.
    """

    state: np.ndarray
    strides: np.ndarray
    failure: np.ndarray
    failure_time: np.ndarray
    height: np.ndarray
    time: np.ndarray

    @property
    def converged(self) -> np.ndarray:
        """Where the orbit reached its (target) gait."""
        return self.state == ORBIT_CONVERGED

    def fails_before(self, t: float) -> np.ndarray:
        """Whether the stride map failed before time ``t`` (s)."""
        return self.failure_time <= t


def orbits(alpha, stiffness, start_height, energy: float, params: SLIPParams, integrator: str = EXACT,
           max_strides: int = 2000, tol: float = 1e-10, target=None) -> Orbits:
    """Iterate P from ``start_height`` (m) for every (α_i, k_i), all in step, up to ``max_strides`` strides.

    ``target`` (m, broadcast like the rest) makes an orbit stop as converged
    once it comes within :data:`TARGET_TOL` of it.
    """
    max_strides = limits.ORBIT_STRIDES.check(max_strides, "strides")
    energy = check_energy(energy, params)
    a, k, y, goal = (np.array(v, float).ravel() for v in np.broadcast_arrays(
        alpha, stiffness, start_height, np.nan if target is None else target))
    check_inputs(a, k, y)
    n = y.size
    state = np.full(n, ORBIT_RUNNING, dtype=object)
    count = np.zeros(n, np.int64)
    failure = np.full(n, int(StrideEnd.APEX), np.int64)
    failure_time = np.full(n, np.inf)
    t = np.zeros(n)
    if target is not None:
        near = np.abs(y - goal) <= TARGET_TOL
        state[near] = ORBIT_CONVERGED
        active = np.nonzero(~near)[0]
    else:
        active = np.arange(n)
    for _ in range(max_strides):
        if active.size == 0:
            break
        run = strides(a[active], k[active], y[active], energy, params, integrator, check=False)
        failed = run.end != int(StrideEnd.APEX)
        idx = active[failed]
        state[idx] = ORBIT_FAILED
        failure[idx] = run.end[failed]
        failure_time[idx] = t[idx] + run.time[failed]
        ok = active[~failed]
        count[ok] += 1
        t[ok] += run.time[~failed]
        step = np.abs(run.next_height[~failed] - y[ok])
        y[ok] = run.next_height[~failed]
        if target is None:
            done = step <= tol
            state[ok[done]] = ORBIT_CONVERGED
        else:
            at = np.abs(y[ok] - goal[ok]) <= TARGET_TOL
            still = (step <= tol) & ~at
            state[ok[at]] = ORBIT_CONVERGED
            state[ok[still]] = ORBIT_ELSEWHERE
            done = at | still
        active = ok[~done]
    return Orbits(state.astype(str), count, failure, failure_time, y, t)
