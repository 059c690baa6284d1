"""Fig. 5: the distance landscape D(α) at one stiffness, and lifetimes drawn on it (§3.2).

"The top figures shows how the rule adapts its angles over multiples steps
with respect to the underlying cost function landscape … (A) Shows results
for a successful starting angle. (B) Shows results for an unsuccessful
starting position … The stiffness in both cases is kept constant at 20,000 N/m."
"""

from __future__ import annotations

import numpy as np

from ..model.grid import Grid
from ..model.integrators import DEFAULT_INTEGRATOR
from ..model.interpretation import Interpretation
from ..model.params import SLIPParams
from ..model.rules import RuleSet
from ..results.fig5 import Fig5, Landscape
from ..simulation.engine import FirstEpisodes
from ..simulation.lifetime import run_lifetime

FIG5_STIFFNESS = 20000.0
"""Stiffness of Fig. 5, N/m."""
LANDSCAPE_ANGLES = 561
"""Attack angles of the landscape drawn behind Fig. 5's lifetimes (every 0.125° from 20° to 90°)."""


def distance_landscape(stiffness: float, alpha_deg: np.ndarray, interpretation: Interpretation,
                       params: SLIPParams, integrator: str = DEFAULT_INTEGRATOR) -> Landscape:
    """One episode per angle (°) at ``stiffness`` (N/m); D (m) as the interpretation defines it (choice 7)."""
    alpha_deg = np.asarray(alpha_deg, float)
    first = FirstEpisodes.at(alpha_deg, np.full(alpha_deg.size, float(stiffness)), params, integrator)
    return Landscape(stiffness, alpha_deg, first.distances(interpretation), first.stable)


def fig5(rule: RuleSet, interpretation: Interpretation, params: SLIPParams,
         grid: Grid | None = None, stiffness: float = FIG5_STIFFNESS,
         integrator: str = DEFAULT_INTEGRATOR) -> Fig5:
    """Compute Fig. 5 for ``rule``.

    The paper does not say which starts it drew. Ours: (A) the smallest grid
    angle whose lifetime succeeds; (B) of the failing grid angles right of
    the stable band (where §3.2 describes the zig-zag), the one whose
    lifetime lasted longest; any failing angle if none lies right of it.
    """
    grid = Grid() if grid is None else grid
    land = distance_landscape(stiffness, np.linspace(grid.alpha_min, grid.alpha_max, LANDSCAPE_ANGLES),
                              interpretation, params, integrator)
    lives = [run_lifetime(a, stiffness, rule, None, interpretation, params, integrator) for a in grid.alpha_deg]
    ok = [life for life in lives if life.success]
    bad = [life for life in lives if not life.success]
    if land.stable.any():
        right = [life for life in bad if life.alpha0 > land.alpha_deg[land.stable].max()]
        bad = right or bad
    worst = max(bad, key=lambda life: life.episodes) if bad else None
    return Fig5(land, rule, ok[0] if ok else None, worst)
