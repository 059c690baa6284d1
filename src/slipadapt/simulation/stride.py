"""The apex return map's strides (issue 15): the validating wrapper around :mod:`slipadapt.kernels.stride`.

A stride runs from an apex at height y (m) to the next. At a fixed
mechanical energy E (J) the apex speed follows from the height,
vx = sqrt(2(E/m − g·y)), so the stride is a map of one number,
y_{n+1} = P(y_n; α, k) (Seyfarth et al. 2002). The paper's start, the apex
y0 = 1 m at vx0 = 5 m/s (§2.1), fixes the default energy.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError, SlipadaptError
from ..kernels.layout import N_STRIDE, S_ADVANCE, S_APEX_VX, S_APEX_Y, S_SLOPE, S_STEPS, S_TIME
from ..kernels.stride import stride_batch
from ..model import limits
from ..model.integrators import EXACT, EXACT_CODE, INTEGRATORS, check_integrator
from ..model.params import SLIPParams, check_alpha, check_stiffness
from ..model.status import StrideEnd

__all__ = ["Strides", "paper_energy", "apex_speed", "apex_range", "check_energy", "default_energy", "check_inputs",
           "strides"]


def paper_energy(params: SLIPParams | None = None) -> float:
    """Mechanical energy of the start state, J: m·g·y0 + m·(vx0² + vy0²)/2 (1784.8 J for the paper's, §2.1)."""
    p = SLIPParams() if params is None else params
    return p.mass * (p.gravity * p.y0 + 0.5 * (p.vx0 * p.vx0 + p.vy0 * p.vy0))


def check_energy(energy: float, params: SLIPParams | None = None, what: str = "energy E") -> float:
    """Validate a mechanical energy in J (:data:`~slipadapt.model.limits.ENERGY`) and, with ``params``, its
    scale: the highest apex E/(m·g) at most :data:`~slipadapt.model.limits.APEX_SCALE` leg lengths."""
    energy = limits.ENERGY.check(energy, what)
    if params is not None:
        limits.APEX_SCALE.check(energy / (params.mass * params.gravity * params.rest_length),
                                f"{what} over m·g·l0")
    return energy


def default_energy(energy: float | None, params: SLIPParams) -> float:
    """``energy`` (J), or the start state's where it is None, checked with :func:`check_energy`."""
    if energy is None:
        return check_energy(paper_energy(params), params, "the start state's energy m·g·y0 + m·v0²/2")
    return check_energy(energy, params)


def apex_speed(heights, energy: float, params: SLIPParams) -> np.ndarray:
    """Forward speed at an apex of height ``heights`` (m) with energy ``energy`` (J): sqrt(2(E/m − g·y)), m/s."""
    return np.sqrt(np.maximum(2.0 * (energy / params.mass - params.gravity * np.asarray(heights, float)), 0.0))


def apex_range(alpha_deg: float, energy: float, params: SLIPParams) -> tuple[float, float]:
    """The apex heights (m) that allow a stride: above the touchdown height l0·sin α, below E/(m·g) (vx > 0).

    Raises :class:`InputError` where the energy cannot lift the body above
    the touchdown height.
    """
    y_td = params.touchdown_height(alpha_deg)
    y_max = energy / (params.mass * params.gravity)
    if not y_max > y_td:
        raise InputError(f"energy {energy:g} J is too low to reach touchdown at alpha = {alpha_deg:g} deg: "
                         f"the highest apex, {y_max:.4g} m, is not above l0·sin(alpha) = {y_td:.4g} m")
    return y_td, y_max


def check_inputs(alpha_deg, stiffness, heights) -> None:
    """Raise :class:`InputError` for the first attack angle (°) or stiffness (N/m) out of range, or a
    non-finite apex height (m); arrays of any shape."""
    a, k, y = (np.asarray(v, float).ravel() for v in (alpha_deg, stiffness, heights))
    bad_a = ~(np.isfinite(a) & (a > limits.ALPHA.lo) & (a < limits.ALPHA.hi))
    if bad_a.any():
        check_alpha(a[bad_a][0])
    bad_k = ~(np.isfinite(k) & (k > limits.STIFFNESS.lo) & (k <= limits.STIFFNESS.hi))
    if bad_k.any():
        check_stiffness(k[bad_k][0])
    if not np.all(np.isfinite(y)):
        raise InputError("apex heights must be finite")


@dataclass(frozen=True)
class Strides:
    """Strides from apex heights ``height`` (m), element by element.

    Attributes
    ----------
    height : numpy.ndarray
        Apex heights y_n, m.
    next_height : numpy.ndarray
        P(y_n), the next apex height, m (NaN where the stride failed).
    end : numpy.ndarray of int
        :class:`~slipadapt.model.status.StrideEnd` codes.
    slope : numpy.ndarray
        P′(y_n) at fixed energy (exact: from the variational equations; NaN for Euler and failed strides).
    next_speed, time, advance : numpy.ndarray
        Forward speed at the next apex (m/s), stride time (s; for a failed stride the time of its
        failure), forward distance (m).
    steps : numpy.ndarray
        Accepted stance steps (exact) or Euler steps.
    """

    height: np.ndarray
    next_height: np.ndarray
    end: np.ndarray
    slope: np.ndarray
    next_speed: np.ndarray
    time: np.ndarray
    advance: np.ndarray
    steps: np.ndarray


def strides(alpha_deg, stiffness, heights, energy: float, params: SLIPParams | None = None,
            integrator: str = EXACT, check: bool = True) -> Strides:
    """One stride from each apex height at energy ``energy`` (J); α (°), k (N/m) and heights broadcast.

    ``check=False`` skips the validation of α and k (for callers that have
    validated a whole grid already).
    """
    params = SLIPParams() if params is None else params
    integrator = check_integrator(integrator)
    energy = check_energy(energy, params)
    a, k, y = np.broadcast_arrays(np.asarray(alpha_deg, float), np.asarray(stiffness, float),
                                  np.asarray(heights, float))
    shape = y.shape
    a, k, y = (np.ascontiguousarray(v, dtype=np.float64).ravel() for v in (a, k, y))
    if check:
        check_inputs(a, k, y)
    vx = apex_speed(y, energy, params)
    with np.errstate(divide="ignore"):
        dvx = np.where(vx > 0, -params.gravity / np.where(vx > 0, vx, 1.0), -math.inf)
    codes = np.full(y.size, -1, np.int64)
    out = np.full((y.size, N_STRIDE), np.nan)
    stride_batch(INTEGRATORS[integrator].code == EXACT_CODE, a, k, y, vx, dvx, params.as_array(), codes, out)
    if not np.all((codes >= 0) & (codes < len(StrideEnd))):
        raise SlipadaptError("a stride could not be computed for these constants (its kernel stopped); "
                             "please report it with the command that caused it")
    return Strides(y.reshape(shape), out[:, S_APEX_Y].reshape(shape), codes.reshape(shape),
                   out[:, S_SLOPE].reshape(shape), out[:, S_APEX_VX].reshape(shape),
                   out[:, S_TIME].reshape(shape), out[:, S_ADVANCE].reshape(shape), out[:, S_STEPS].reshape(shape))
