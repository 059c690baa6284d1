"""Noise on the distance the learner measures (issue 12's sensing noise).

The learner sees D̃_e = D_e + σ·z, with z a standard normal draw, after every
episode e of a lifetime; the episode itself is unchanged, so the episode memo
still applies. The draws are counter-based: z is a pure function of (seed,
start s, episode e), computed from their bits, so a result depends on
neither the order in which lifetimes run nor the threads, tasks, chunks or
workers that run them. Every rule set from start s sees the same draws at
episode e (common random numbers), so rule sets are compared on equal terms
and differences between their rates are not noise of the noise. σ and the
seed travel in the last two slots of the interpretation array
(:meth:`slipadapt.model.interpretation.Interpretation.as_array`); σ = 0
returns D itself, bit for bit.

The generator: the splitmix64 finalizer mixes the seed, then s, then e into
64 bits, which give two uniforms in (0, 1) of 53 bits each; the Box–Muller
transform turns them into one normal deviate.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .layout import I_SENSE_SEED, I_SENSE_SIGMA

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_TO_UNIT = 2.0 ** -53

_jit_inline = nb.njit(cache=True, inline="always")


@_jit_inline
def _mix(h):
    """The splitmix64 finalizer (a bijection of 64-bit words that spreads every bit)."""
    h = (h ^ (h >> np.uint64(30))) * _M1
    h = (h ^ (h >> np.uint64(27))) * _M2
    return h ^ (h >> np.uint64(31))


@_jit_inline
def sense_normal(seed, s, e):
    """The standard normal draw of (``seed``, start ``s``, episode ``e``), all non-negative integers."""
    h = _mix(np.uint64(seed) + _GOLDEN)
    h = _mix(h ^ (np.uint64(s) + _GOLDEN))
    h = _mix(h ^ (np.uint64(e) + _GOLDEN))
    g = _mix(h + _GOLDEN)
    u1 = (float(h >> np.uint64(11)) + 0.5) * _TO_UNIT
    u2 = float(g >> np.uint64(11)) * _TO_UNIT
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


@_jit_inline
def sensed(distance, interp, s, e):
    """The D (m) the learner sees after episode ``e`` of a lifetime from start ``s``: ``distance`` plus the
    sensing noise of ``interp`` (``distance`` itself where its σ is 0)."""
    sigma = interp[I_SENSE_SIGMA]
    if sigma == 0.0:
        return distance
    return distance + sigma * sense_normal(int(interp[I_SENSE_SEED]), s, e)


@nb.njit(cache=True)
def sense_normals(seed, starts, episodes):
    """Draws of :func:`sense_normal` for every (start, episode) of two equal-length int64 arrays (tests,
    figures)."""
    z = np.empty(starts.shape[0])
    for i in range(z.shape[0]):
        z[i] = sense_normal(seed, starts[i], episodes[i])
    return z
