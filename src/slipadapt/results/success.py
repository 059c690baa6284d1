"""The success map of one learner over the grid (§2.2, Figs. 4B, 6B, 7).

"The success rate is number of points out of all 1600 possible starting
points that lead to a stable solution (in percentage)."
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..model.grid import Grid
from ..model.integrators import EULER
from ..model.interpretation import Interpretation
from ..model.params import SLIPParams
from ..model.rules import RuleSet
from ..model.status import LifetimeEnd


@dataclass(frozen=True)
class SuccessMap:
    """Per-start lifetime outcomes of one learner over a grid (arrays shaped grid.shape, rows α).

    ``end`` holds :class:`LifetimeEnd` codes, ``episodes`` the episodes used,
    ``alpha``/``stiffness`` the parameters at the end (°, N/m). The learner is
    the paper's ``angle_rule`` and/or ``stiffness_rule``, or a user's ``rule``
    (named ``file.py:function``).
    """

    grid: Grid
    angle_rule: RuleSet | None
    stiffness_rule: RuleSet | None
    end: np.ndarray
    episodes: np.ndarray
    alpha: np.ndarray
    stiffness: np.ndarray
    interpretation: Interpretation
    params: SLIPParams
    metadata: dict = field(default_factory=dict)
    rule: str | None = None
    integrator: str = EULER

    @property
    def success(self) -> np.ndarray:
        """Boolean map: the lifetime from this start reached stable locomotion."""
        return self.end == int(LifetimeEnd.SUCCESS)

    @property
    def successes(self) -> int:
        """Number of successful starts."""
        return int(self.success.sum())

    @property
    def success_rate(self) -> float:
        """Percentage of successful starts (§2.2)."""
        return 100.0 * self.successes / self.grid.size

    def summary(self) -> dict:
        """JSON-ready form with stable keys."""
        return {
            "angle_rule": str(self.angle_rule) if self.angle_rule else None,
            "stiffness_rule": str(self.stiffness_rule) if self.stiffness_rule else None,
            "rule": self.rule, "integrator": self.integrator,
            "success_rate": self.success_rate, "successes": self.successes, "total": self.grid.size,
            "unsuitable": int((self.end == int(LifetimeEnd.UNSUITABLE)).sum()),
            "exhausted": int((self.end == int(LifetimeEnd.EXHAUSTED)).sum()),
            "mean_episodes_to_success": (float(self.episodes[self.success].mean())
                                         if self.successes else None),
            "interpretation": self.interpretation.to_dict(),
            "params": self.params.to_dict(), "grid": self.grid.to_dict(),
        }
