"""Viability of the SLIP's apex states under a choice of attack angle (issue 15), and ``viability.parquet``.

In the sense of Heim & Sproewitz (vibly): the state is the apex height y at
fixed energy, the action the attack angle α of the next stride. The
transition map sends (y, α) to the next apex height or to failure. The
viable set Q_V holds the state-action pairs whose next state lies in the
viability kernel S_V, the largest set of states from which some action
always keeps the body in the set; a state's measure is the share of actions
that do.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..model.params import SLIPParams
from ..model.status import StrideEnd
from .store import check_rows, loader, read_table, write_table

VIABILITY_TABLE = "viability.parquet"
"""File name of the stored transition map inside its directory."""


@dataclass(frozen=True)
class Viability:
    """The transition map over states (apex heights, m) × actions (attack angles, °) of one stiffness.

    Attributes
    ----------
    stiffness, energy : float
        N/m, J.
    heights : numpy.ndarray
        The states: midpoints of equal cells in [0, E/(m·g)], m.
    alpha_deg : numpy.ndarray
        The actions, degrees.
    next_heights : numpy.ndarray, shape (states, actions)
        P(y; α, k), m (NaN where the stride fails).
    ends : numpy.ndarray of int, same shape
        :class:`StrideEnd` codes.
    viable_set : numpy.ndarray of bool, same shape
        Q_V: the stride succeeds and lands in a cell of the kernel.
    params : SLIPParams
    metadata : dict
    """

    stiffness: float
    energy: float
    heights: np.ndarray
    alpha_deg: np.ndarray
    next_heights: np.ndarray
    ends: np.ndarray
    viable_set: np.ndarray
    params: SLIPParams
    metadata: dict = field(default_factory=dict)

    @property
    def kernel(self) -> np.ndarray:
        """S_V: the states with at least one viable action."""
        return self.viable_set.any(axis=1)

    @property
    def measure(self) -> np.ndarray:
        """Each state's share of viable actions (0 outside the kernel)."""
        return self.viable_set.mean(axis=1)

    def kernel_intervals(self) -> list[list[float]]:
        """The kernel as intervals [low, high] of apex height (m), cell edges included."""
        width = self.heights[1] - self.heights[0] if self.heights.size > 1 else 0.0
        out, inside = [], False
        for y, k in zip(self.heights, self.kernel):
            if k and not inside:
                out.append([float(y - width / 2), float(y + width / 2)])
            elif k:
                out[-1][1] = float(y + width / 2)
            inside = bool(k)
        return out

    def summary(self) -> dict:
        """JSON form for ``viability --json`` and the report."""
        codes, counts = np.unique(self.ends, return_counts=True)
        kernel = self.kernel
        return {
            "stiffness": self.stiffness, "energy": self.energy, "states": int(self.heights.size),
            "actions": int(self.alpha_deg.size), "alpha_range": [float(self.alpha_deg[0]), float(self.alpha_deg[-1])],
            "kernel_states": int(kernel.sum()), "kernel_share": float(kernel.mean()),
            "kernel_intervals": self.kernel_intervals(),
            "viable_pairs": int(self.viable_set.sum()),
            "mean_measure_in_kernel": float(self.measure[kernel].mean()) if kernel.any() else 0.0,
            "max_measure": float(self.measure.max()),
            "strides": {StrideEnd(int(c)).label: int(n) for c, n in zip(codes, counts)},
            "metadata": self.metadata,
        }


def save_viability(v: Viability, out_dir) -> Path:
    """Store ``v`` as ``viability.parquet`` in ``out_dir``: one row per (state, action)."""
    y, a = np.meshgrid(v.heights, v.alpha_deg, indexing="ij")
    meta = dict(v.metadata, stiffness=v.stiffness, energy=v.energy, params=v.params.to_dict(),
                heights=v.heights.tolist(), alpha_deg=v.alpha_deg.tolist())
    return write_table(Path(out_dir) / VIABILITY_TABLE, {
        "height": y.ravel(), "alpha_deg": a.ravel(), "next_height": v.next_heights.ravel(),
        "end": v.ends.ravel().astype(np.int64), "viable": v.viable_set.ravel(),
    }, metadata=meta)


@loader("viability result")
def load_viability(path) -> Viability:
    """Read what :func:`save_viability` stored (its directory or the table itself)."""
    path = Path(path)
    if path.is_dir():
        path = path / VIABILITY_TABLE
    cols, meta = read_table(path)
    heights, alphas = np.array(meta["heights"], float), np.array(meta["alpha_deg"], float)
    y, a = np.meshgrid(heights, alphas, indexing="ij")
    check_rows(path, cols, {"height": y.ravel(), "alpha_deg": a.ravel()},
               {"next_height": "float64", "end": "int64", "viable": "bool"})
    shape = (heights.size, alphas.size)
    return Viability(float(meta["stiffness"]), float(meta["energy"]), heights, alphas,
                     cols["next_height"].reshape(shape), cols["end"].reshape(shape),
                     cols["viable"].reshape(shape), SLIPParams(**meta["params"]), meta)
