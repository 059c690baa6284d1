"""The apex return map of one (α, k) and its periodic gaits (issue 15): the result types.

A periodic gait is a fixed point y* = P(y*) of the apex return map; it is
self-stable when |P′(y*)| < 1 (Seyfarth et al. 2002, 2003).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..model.status import StrideEnd


@dataclass(frozen=True)
class FixedPoint:
    """A periodic gait: the apex height y* = P(y*) (m), the slope P′(y*) and its stability.

    Attributes
    ----------
    apex_height : float
        y*, m.
    slope : float
        P′(y*): from the variational equations under ``exact``, a secant over
        ±:data:`~slipadapt.experiments.returnmap.EULER_SECANT` under Euler.
    stable : bool
        |P′(y*)| < 1: a small error in apex height shrinks from stride to stride (False where the
        slope is unknown, NaN).
    residual : float
        |P(y*) − y*|, m.
    """

    apex_height: float
    slope: float
    stable: bool
    residual: float

    def to_dict(self) -> dict:
        """JSON form: apex_height, slope (null where unknown), stable, residual."""
        return {"apex_height": self.apex_height, "slope": self.slope if np.isfinite(self.slope) else None,
                "stable": self.stable, "residual": self.residual}


@dataclass(frozen=True)
class ReturnMap:
    """P(y) sampled over the apex heights of one (α, k) at energy E, with its fixed points.

    Attributes
    ----------
    alpha_deg, stiffness, energy : float
        Attack angle (°), stiffness (N/m), mechanical energy (J).
    integrator : str
    heights, next_heights : numpy.ndarray
        The samples y (m) and P(y) (m, NaN where the stride fails).
    ends : numpy.ndarray of int
        Each sample's :class:`StrideEnd` code.
    touchdown_height, highest_apex : float
        The domain of the map, m: l0·sin α and E/(m·g).
    fixed_points : tuple of FixedPoint
        In increasing apex height.
    metadata : dict
    """

    alpha_deg: float
    stiffness: float
    energy: float
    integrator: str
    heights: np.ndarray
    next_heights: np.ndarray
    ends: np.ndarray
    touchdown_height: float
    highest_apex: float
    fixed_points: tuple[FixedPoint, ...]
    metadata: dict = field(default_factory=dict)

    @property
    def stable_points(self) -> tuple[FixedPoint, ...]:
        """The self-stable gaits."""
        return tuple(f for f in self.fixed_points if f.stable)

    def failures(self) -> dict[str, int]:
        """How many samples failed, by reason (:attr:`StrideEnd.label`)."""
        codes, counts = np.unique(self.ends[self.ends != int(StrideEnd.APEX)], return_counts=True)
        return {StrideEnd(int(c)).label: int(n) for c, n in zip(codes, counts)}

    def summary(self) -> dict:
        """The ``returnmap --json`` form: alpha, stiffness, energy, fixed_points, samples [[y, P(y)], …]
        (P null where the stride fails) and each failing sample's reason."""
        return {
            "alpha": self.alpha_deg, "stiffness": self.stiffness, "energy": self.energy,
            "integrator": self.integrator, "touchdown_height": self.touchdown_height,
            "highest_apex": self.highest_apex,
            "fixed_points": [f.to_dict() for f in self.fixed_points],
            "samples": [[float(y), float(p) if np.isfinite(p) else None]
                        for y, p in zip(self.heights, self.next_heights)],
            "reasons": [StrideEnd(int(c)).label for c in self.ends],
            "failures": self.failures(),
            "metadata": self.metadata,
        }
