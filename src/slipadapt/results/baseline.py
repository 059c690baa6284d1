"""The non-learning baseline map (paper §3.1, Fig. 3) and its file ``baseline.parquet``."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..model.grid import Grid
from ..model.params import SLIPParams
from .store import loader, read_table, write_table


@dataclass(frozen=True)
class BaselineMap:
    """Stable/unstable map and distances over a grid (rows α, columns k).

    Attributes
    ----------
    grid : Grid
    stable : numpy.ndarray of bool, shape grid.shape
    distance : numpy.ndarray of float, shape grid.shape — D of each episode (the body's x at the end), m
    steps : numpy.ndarray of int, shape grid.shape — integration steps taken
    integrator : str
    params : SLIPParams
    metadata : dict — provenance (package version, date, ...)
    """

    grid: Grid
    stable: np.ndarray
    distance: np.ndarray
    steps: np.ndarray
    integrator: str
    params: SLIPParams
    metadata: dict = field(default_factory=dict)

    @property
    def stable_count(self) -> int:
        """Number of stable starts."""
        return int(self.stable.sum())

    @property
    def success_rate(self) -> float:
        """Percentage of stable starts (§2.2 "success rate")."""
        return 100.0 * self.stable_count / self.grid.size

    def summary(self) -> dict:
        """JSON-ready form with stable keys (maps as nested lists, rows α)."""
        return {
            "stable_count": self.stable_count,
            "total": self.grid.size,
            "success_rate": self.success_rate,
            "alpha_deg": self.grid.alpha_deg.tolist(),
            "stiffness": self.grid.stiffness.tolist(),
            "stable": self.stable.tolist(),
            "distance": self.distance.tolist(),
            "integrator": self.integrator,
            "params": self.params.to_dict(),
            "grid": self.grid.to_dict(),
            "metadata": self.metadata,
        }


BASELINE_TABLE = "baseline.parquet"
"""File name of the stored baseline table inside an output directory."""


def save_baseline(bmap: BaselineMap, out_dir) -> Path:
    """Store ``bmap`` as ``baseline.parquet`` in ``out_dir`` (one row per start, metadata in the schema).

    Columns: alpha_deg (°), stiffness (N/m), stable (bool), distance (m), steps.
    """
    alpha, k = bmap.grid.pairs()
    meta = dict(bmap.metadata, grid=bmap.grid.to_dict(), params=bmap.params.to_dict(),
                integrator=bmap.integrator)
    return write_table(Path(out_dir) / BASELINE_TABLE, {
        "alpha_deg": alpha, "stiffness": k, "stable": bmap.stable.ravel(),
        "distance": bmap.distance.ravel(), "steps": bmap.steps.ravel(),
    }, metadata=meta)


@loader("baseline")
def load_baseline(path) -> BaselineMap:
    """Read a map stored by :func:`save_baseline` (a directory or the table file itself)."""
    path = Path(path)
    if path.is_dir():
        path = path / BASELINE_TABLE
    cols, meta = read_table(path)
    grid = Grid(**meta["grid"])
    return BaselineMap(
        grid=grid,
        stable=cols["stable"].astype(bool).reshape(grid.shape),
        distance=cols["distance"].reshape(grid.shape),
        steps=cols["steps"].reshape(grid.shape),
        integrator=meta["integrator"],
        params=SLIPParams(**meta["params"]),
        metadata=meta,
    )
