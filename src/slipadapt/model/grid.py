"""The grid of starting pairs (α, k) on which every map and success rate is computed (§2.2).

The paper: "for α, values from 20° to 90° (in 40 discrete steps) and for k
from 2000 to 60,000 N/m (also in 40 discrete steps). This results in 1600
different angle/stiffness pairs."
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from ..errors import InputError
from . import limits
from .params import check_alpha, check_stiffness


@dataclass(frozen=True)
class Grid:
    """A rectangular grid of attack angles (degrees) × stiffnesses (N/m), endpoints included.

    Angles lie in :data:`~slipadapt.model.limits.ALPHA`, stiffnesses in
    :data:`~slipadapt.model.limits.STIFFNESS`, and each side has 1 to 1000 values
    (:data:`~slipadapt.model.limits.GRID_SIDE`).
    """

    alpha_min: float = 20.0
    alpha_max: float = 90.0
    n_alpha: int = 40
    stiffness_min: float = 2000.0
    stiffness_max: float = 60000.0
    n_stiffness: int = 40

    def __post_init__(self) -> None:
        a0, a1 = check_alpha(self.alpha_min), check_alpha(self.alpha_max)
        k0, k1 = check_stiffness(self.stiffness_min), check_stiffness(self.stiffness_max)
        for name in ("n_alpha", "n_stiffness"):
            n = getattr(self, name)
            if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
                raise InputError(f"{name} must be a positive integer, got {limits.shown(n)}")
            object.__setattr__(self, name, limits.GRID_SIDE.check(n, name))
        if a1 < a0 or k1 < k0:
            raise InputError("grid maxima must not be below the minima")
        object.__setattr__(self, "alpha_min", a0)
        object.__setattr__(self, "alpha_max", a1)
        object.__setattr__(self, "stiffness_min", k0)
        object.__setattr__(self, "stiffness_max", k1)

    @property
    def alpha_deg(self) -> np.ndarray:
        """Attack angles, degrees: linspace(alpha_min, alpha_max, n_alpha)."""
        return np.linspace(self.alpha_min, self.alpha_max, self.n_alpha)

    @property
    def stiffness(self) -> np.ndarray:
        """Stiffnesses, N/m: linspace(stiffness_min, stiffness_max, n_stiffness)."""
        return np.linspace(self.stiffness_min, self.stiffness_max, self.n_stiffness)

    @property
    def size(self) -> int:
        """Number of starting pairs."""
        return self.n_alpha * self.n_stiffness

    @property
    def shape(self) -> tuple[int, int]:
        """(n_alpha, n_stiffness): maps are indexed [alpha, stiffness]."""
        return (self.n_alpha, self.n_stiffness)

    def pairs(self) -> tuple[np.ndarray, np.ndarray]:
        """Flat arrays (alpha_deg, stiffness) of all starts, α-major (row i·n_k + j is α_i, k_j)."""
        a, k = np.meshgrid(self.alpha_deg, self.stiffness, indexing="ij")
        return a.ravel().copy(), k.ravel().copy()

    def to_dict(self) -> dict:
        """Plain-dict form, for metadata."""
        return asdict(self)
