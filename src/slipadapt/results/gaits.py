"""Maps of periodic gaits over (α, k) (issue 15) and their file ``gaits.parquet``."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..model.grid import Grid
from ..model.params import SLIPParams
from .store import check_rows, loader, read_table, write_table

GAITS_TABLE = "gaits.parquet"
"""File name of the stored gait map inside its directory."""

_COLUMNS = {"n_fixed": "int64", "n_stable": "int64", "stable_height": "float64", "stable_slope": "float64",
            "basin": "float64", "basin_fraction": "float64", "start_in_basin": "bool"}


@dataclass(frozen=True)
class GaitMap:
    """Periodic gaits of every (α, k) of a grid at one energy (rows α, columns k).

    Attributes
    ----------
    grid : Grid
    energy : float
        Mechanical energy, J.
    samples : int
        Apex heights sampled per (α, k).
    start_height : float
        The start whose membership of the basin is mapped, m (the paper's y0 = 1 m).
    n_fixed, n_stable : numpy.ndarray of int
        Fixed points found, and how many of them are self-stable (|P′| < 1).
    stable_height : numpy.ndarray
        y* of the stable gait with the largest basin, m (NaN where none).
    stable_slope : numpy.ndarray
        P′(y*) there (NaN where none).
    basin : numpy.ndarray
        Measure of that gait's basin of attraction on y, m: the sampled apex
        heights whose orbit reaches it, times the sample spacing (0 where none).
    basin_fraction : numpy.ndarray
        The basin as a share of the apex heights that allow a stride (0 … 1).
    start_in_basin : numpy.ndarray of bool
        Whether the orbit from an apex at ``start_height`` reaches the stable gait (False where that
        apex is not below the highest apex E/(m·g)).
    integrator : str
    params : SLIPParams
    metadata : dict
    """

    grid: Grid
    energy: float
    samples: int
    start_height: float
    n_fixed: np.ndarray
    n_stable: np.ndarray
    stable_height: np.ndarray
    stable_slope: np.ndarray
    basin: np.ndarray
    basin_fraction: np.ndarray
    start_in_basin: np.ndarray
    integrator: str
    params: SLIPParams
    metadata: dict = field(default_factory=dict)

    @property
    def has_stable(self) -> np.ndarray:
        """Where a self-stable gait exists."""
        return self.n_stable > 0

    def summary(self) -> dict:
        """Counts for ``gaits --json`` and the report."""
        n = self.grid.size
        return {
            "grid": self.grid.to_dict(), "energy": self.energy, "samples": self.samples,
            "start_height": self.start_height, "integrator": self.integrator,
            "with_fixed_point": int((self.n_fixed > 0).sum()), "with_stable_gait": int(self.has_stable.sum()),
            "start_in_basin": int(self.start_in_basin.sum()), "cells": n,
            "fixed_point_counts": {str(int(c)): int((self.n_fixed == c).sum()) for c in np.unique(self.n_fixed)},
            "several_stable": int((self.n_stable > 1).sum()),
        }


def save_gaits(gmap: GaitMap, out_dir) -> Path:
    """Store ``gmap`` as ``gaits.parquet`` in ``out_dir`` (one row per (α, k); settings in the metadata)."""
    alpha, k = gmap.grid.pairs()
    meta = dict(gmap.metadata, grid=gmap.grid.to_dict(), params=gmap.params.to_dict(), energy=gmap.energy,
                samples=gmap.samples, start_height=gmap.start_height, integrator=gmap.integrator)
    cols = {"alpha_deg": alpha, "stiffness": k}
    cols.update({name: np.asarray(getattr(gmap, name)).ravel().astype(dtype) for name, dtype in _COLUMNS.items()})
    return write_table(Path(out_dir) / GAITS_TABLE, cols, metadata=meta)


@loader("gait map")
def load_gaits(path) -> GaitMap:
    """Read a map stored by :func:`save_gaits` (its directory or the table itself)."""
    path = Path(path)
    if path.is_dir():
        path = path / GAITS_TABLE
    cols, meta = read_table(path)
    grid = Grid(**meta["grid"])
    alpha, k = grid.pairs()
    check_rows(path, cols, {"alpha_deg": alpha, "stiffness": k}, _COLUMNS)
    shaped = {name: cols[name].reshape(grid.shape) for name in _COLUMNS}
    return GaitMap(grid=grid, energy=float(meta["energy"]), samples=int(meta["samples"]),
                   start_height=float(meta["start_height"]), integrator=meta["integrator"],
                   params=SLIPParams(**meta["params"]), metadata=meta, **shaped)
