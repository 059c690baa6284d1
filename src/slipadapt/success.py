"""Success rate of one rule set, or one angle/stiffness pair, over the grid (§2.2, Figs. 4B, 6B, 7).

"The success rate is number of points out of all 1600 possible starting
points that lead to a stable solution (in percentage)."
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .batch import FirstEpisodes, run_pairs
from .errors import InputError
from .grid import Grid
from .interpretation import Interpretation
from .kernels.layout import L_ALPHA, L_EPISODES, L_STIFFNESS
from .lifetime import as_rule, rule_arrays
from .params import SLIPParams
from .provenance import provenance
from .rules import RuleSet
from .status import LifetimeEnd


@dataclass(frozen=True)
class SuccessMap:
    """Per-start lifetime outcomes of one rule pair over a grid (arrays shaped grid.shape, rows α).

    ``end`` holds :class:`LifetimeEnd` codes, ``episodes`` the episodes used,
    ``alpha``/``stiffness`` the parameters at the end (°, N/m).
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
            "success_rate": self.success_rate, "successes": self.successes, "total": self.grid.size,
            "unsuitable": int((self.end == int(LifetimeEnd.UNSUITABLE)).sum()),
            "exhausted": int((self.end == int(LifetimeEnd.EXHAUSTED)).sum()),
            "mean_episodes_to_success": (float(self.episodes[self.success].mean())
                                         if self.successes else None),
            "interpretation": self.interpretation.to_dict(),
            "params": self.params.to_dict(), "grid": self.grid.to_dict(),
        }


def success_map(angle_rule: RuleSet | str | None = None, stiffness_rule: RuleSet | str | None = None,
                grid: Grid | None = None, interpretation: Interpretation | None = None,
                params: SLIPParams | None = None, first: FirstEpisodes | None = None) -> SuccessMap:
    """Run the lifetimes of one rule set (or pair) from every grid start."""
    angle_rule, stiffness_rule = as_rule(angle_rule), as_rule(stiffness_rule)
    if angle_rule is None and stiffness_rule is None:
        raise InputError("give an angle rule set, a stiffness rule set, or both")
    grid = Grid() if grid is None else grid
    interp = Interpretation() if interpretation is None else interpretation
    params = SLIPParams() if params is None else params
    if grid.alpha_min < interp.alpha_min or grid.alpha_max > interp.alpha_max:
        raise InputError("grid angles must lie inside the learning range "
                         f"[{interp.alpha_min}, {interp.alpha_max}]°")
    first = FirstEpisodes.run(grid, params) if first is None else first
    ar, sr = rule_arrays(angle_rule, stiffness_rule)
    status, out = run_pairs(ar, sr, angle_rule is not None, stiffness_rule is not None,
                            first, interp, params)
    shape = grid.shape
    return SuccessMap(
        grid=grid, angle_rule=angle_rule, stiffness_rule=stiffness_rule,
        end=status[0].reshape(shape), episodes=out[0, :, L_EPISODES].astype(np.int64).reshape(shape),
        alpha=out[0, :, L_ALPHA].reshape(shape), stiffness=out[0, :, L_STIFFNESS].reshape(shape),
        interpretation=interp, params=params,
        metadata=provenance(params=params, grid=grid, interpretation=interp, integrator="euler"),
    )
