"""The outcome of one lifetime of up to 100 episodes, episode by episode (§2.1–2.2)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..model.integrators import EULER
from ..model.interpretation import Interpretation
from ..model.rules import RuleSet
from ..model.status import LifetimeEnd

LOG_COLUMNS: tuple[str, ...] = ("alpha_deg", "stiffness", "distance", "delta_distance", "stable")
"""Columns of :attr:`LifetimeResult.log`: α (°), k (N/m), D (m), ΔD (m; NaN where the interpretation
has none) and 1.0 for a stable episode. Fig. 5's stored lifetimes use the same order."""


@dataclass(frozen=True)
class LifetimeResult:
    """Outcome of one lifetime.

    Attributes
    ----------
    alpha0, stiffness0 : float
        Start attack angle (°) and stiffness (N/m).
    end : LifetimeEnd
    episodes : int
        Episodes run.
    alpha, stiffness : float
        Parameters at the end (°, N/m); for an unsuitable lifetime, the out-of-range values.
    distance : float
        D of the last episode, m.
    log : numpy.ndarray, shape (episodes, 5)
        One row per episode, columns :data:`LOG_COLUMNS` (see :meth:`column`).
    angle_rule, stiffness_rule : RuleSet or None
        The paper's rule sets that learned, if they did.
    interpretation : Interpretation
    rule : str or None
        The user-written rule that learned instead (``file.py:function``), if one did.
    integrator : str
    """

    alpha0: float
    stiffness0: float
    end: LifetimeEnd
    episodes: int
    alpha: float
    stiffness: float
    distance: float
    log: np.ndarray = field(repr=False)
    angle_rule: RuleSet | None
    stiffness_rule: RuleSet | None
    interpretation: Interpretation = field(repr=False)
    rule: str | None = None
    integrator: str = EULER

    @property
    def success(self) -> bool:
        """True if the lifetime reached stable locomotion."""
        return self.end is LifetimeEnd.SUCCESS

    def column(self, name: str) -> np.ndarray:
        """One column of the episode log by name (:data:`LOG_COLUMNS`)."""
        return self.log[:, LOG_COLUMNS.index(name)]

    def summary(self) -> dict:
        """JSON-ready form with stable keys."""
        return {
            "alpha0": self.alpha0, "stiffness0": self.stiffness0,
            "angle_rule": str(self.angle_rule) if self.angle_rule else None,
            "stiffness_rule": str(self.stiffness_rule) if self.stiffness_rule else None,
            "outcome": self.end.label, "success": self.success, "episodes": self.episodes,
            "alpha": self.alpha, "stiffness": self.stiffness,
            "episode_log": [
                {"episode": i + 1, "alpha_deg": row[0], "stiffness": row[1], "distance": row[2],
                 "delta_distance": None if np.isnan(row[3]) else row[3], "stable": bool(row[4])}
                for i, row in enumerate(self.log)
            ],
            "interpretation": self.interpretation.to_dict(),
            "rule": self.rule, "integrator": self.integrator,
        }
