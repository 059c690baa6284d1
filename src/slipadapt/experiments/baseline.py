"""The non-learning baseline map (paper §3.1, Fig. 3).

Every start (α, k) of the grid is run as a single episode with fixed
parameters; a start is stable if that episode reaches the time limit. The
paper reports 60 of 1600 stable (3.75%).
"""

from __future__ import annotations

from ..model.grid import Grid
from ..model.integrators import DEFAULT_INTEGRATOR
from ..model.params import SLIPParams
from ..results.baseline import BaselineMap
from ..simulation.engine import FirstEpisodes


def baseline_map(grid: Grid | None = None, params: SLIPParams | None = None,
                 integrator: str = DEFAULT_INTEGRATOR) -> BaselineMap:
    """Run one fixed-parameter episode at every start of ``grid`` (§3.1, Fig. 3)."""
    grid = Grid() if grid is None else grid
    params = SLIPParams() if params is None else params
    return FirstEpisodes.run(grid, params, integrator).baseline()
