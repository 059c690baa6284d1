"""Sets of starting pairs (α0, k0) on which a learner is judged (issue 14).

* ``grid`` — the paper's 40 × 40 grid (§2.2), the training starts of every
  optimiser and of the paper's own rule sets;
* ``midpoints`` — the 39 × 39 midpoints of the grid's cells, (α_i + α_{i+1}) / 2
  × (k_j + k_{j+1}) / 2, none of them a grid start;
* ``random:N:SEED`` — N starts drawn uniformly from the grid's rectangle
  (α ∈ [20°, 90°], k ∈ [2000, 60,000] N/m): ``rng = numpy.random.default_rng(SEED)``,
  then N angles ``rng.uniform(α_min, α_max, N)``, then N stiffnesses likewise.

The held-out starts of issue 14 are ``midpoints`` and ``random:4000:SEED``
(:data:`HELD_OUT`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from . import limits
from .grid import Grid

KINDS = ("grid", "midpoints", "random")
HELD_OUT_SEED = 2014
"""Seed of the 4000 random held-out starts (the paper's year; fixed before any learner was scored on them)."""


@dataclass(frozen=True)
class StartSet:
    """One set of starts: ``kind`` (:data:`KINDS`), with ``n`` and ``seed`` for ``random``, over ``grid``."""

    kind: str = "grid"
    n: int = 0
    seed: int = 0
    grid: Grid = Grid()

    def __post_init__(self) -> None:
        if self.kind not in KINDS:
            raise InputError(f"starts must be grid, midpoints or random:N:SEED, got {limits.shown(self.kind)}")
        if self.kind == "random":
            limits.RANDOM_STARTS.check(self.n, "random starts N")
            limits.SEED.check(self.seed, "random starts SEED")

    @classmethod
    def parse(cls, text: str, grid: Grid | None = None) -> "StartSet":
        """``grid``, ``midpoints`` or ``random:N:SEED``."""
        grid = Grid() if grid is None else grid
        if not isinstance(text, str):
            raise InputError(f"starts must be text, got {limits.shown(text)}")
        parts = text.strip().split(":")
        if parts[0] == "random" and len(parts) == 3:
            n, seed = (limits.parse_number(p, integer=True) for p in parts[1:])
            if n is None or seed is None:
                raise InputError(f"starts random:N:SEED need whole numbers, got {limits.shown(text)}")
            return cls("random", n, seed, grid)
        if len(parts) == 1 and parts[0] in ("grid", "midpoints"):
            return cls(parts[0], grid=grid)
        raise InputError(f"starts must be grid, midpoints or random:N:SEED, got {limits.shown(text)}")

    @property
    def label(self) -> str:
        """The set as ``--starts`` writes it."""
        return f"random:{self.n}:{self.seed}" if self.kind == "random" else self.kind

    @property
    def size(self) -> int:
        """Number of starts."""
        if self.kind == "grid":
            return self.grid.size
        if self.kind == "midpoints":
            return max(self.grid.n_alpha - 1, 0) * max(self.grid.n_stiffness - 1, 0)
        return self.n

    def pairs(self) -> tuple[np.ndarray, np.ndarray]:
        """Flat arrays (α0 in degrees, k0 in N/m); grid-like sets are α-major as :meth:`Grid.pairs`."""
        g = self.grid
        if self.kind == "grid":
            return g.pairs()
        if self.kind == "midpoints":
            a, k = g.alpha_deg, g.stiffness
            if a.size < 2 or k.size < 2:
                raise InputError("midpoints need a grid of at least 2 × 2 starts")
            am, km = np.meshgrid((a[:-1] + a[1:]) / 2.0, (k[:-1] + k[1:]) / 2.0, indexing="ij")
            return am.ravel().copy(), km.ravel().copy()
        rng = np.random.default_rng(self.seed)
        alpha = rng.uniform(g.alpha_min, g.alpha_max, self.n)
        k = rng.uniform(g.stiffness_min, g.stiffness_max, self.n)
        return alpha, k

    def to_dict(self) -> dict:
        """Plain-dict form, for metadata."""
        return {"starts": self.label, "n_starts": self.size}


HELD_OUT = (StartSet("midpoints"), StartSet("random", 4000, HELD_OUT_SEED))
"""Issue 14's held-out starts: the 1521 cell midpoints and 4000 uniform random starts."""
