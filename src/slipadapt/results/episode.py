"""The outcome of one episode (§2.1), and its trajectory file."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..model.params import SLIPParams
from ..model.status import EpisodeEnd
from .store import write_table

TRAJECTORY_COLUMNS: tuple[str, ...] = ("t", "x", "y", "vx", "vy", "phase")
"""Column names of :attr:`EpisodeResult.trajectory` (s, m, m, m/s, m/s, 0 flight / 1 stance)."""


@dataclass(frozen=True)
class EpisodeResult:
    """Outcome of one episode.

    Attributes
    ----------
    alpha_deg, stiffness : float
        Attack angle (degrees from the ground) and leg stiffness (N/m).
    end : EpisodeEnd
        Why the episode ended.
    distance : float
        Distance D of §2.2: the body's x at the end, m (negative if it fell backwards).
    duration : float
        Time at the end, s.
    steps : int
        Integration steps taken.
    stance_phases : int
        Number of touchdowns.
    energy_change : float
        Relative change of mechanical energy (kinetic + potential + spring), end vs. start.
    integrator : str
        Name of the integrator that produced it.
    params : SLIPParams
        Model constants used.
    trajectory : numpy.ndarray or None
        States (columns :data:`TRAJECTORY_COLUMNS`), if requested.
    """

    alpha_deg: float
    stiffness: float
    end: EpisodeEnd
    distance: float
    duration: float
    steps: int
    stance_phases: int
    energy_change: float
    integrator: str
    params: SLIPParams = field(repr=False)
    trajectory: np.ndarray | None = field(default=None, repr=False)

    @property
    def stable(self) -> bool:
        """True if the episode lasted its full duration without a fall."""
        return self.end is EpisodeEnd.TIME

    def summary(self) -> dict:
        """JSON-ready summary with stable keys."""
        return {
            "alpha_deg": self.alpha_deg,
            "stiffness": self.stiffness,
            "distance": self.distance,
            "stable": self.stable,
            "end": self.end.label,
            "duration": self.duration,
            "steps": self.steps,
            "stance_phases": self.stance_phases,
            "energy_change": self.energy_change,
            "integrator": self.integrator,
            "params": self.params.to_dict(),
        }


def save_trajectory(result: EpisodeResult, path: Path) -> Path:
    """Write the episode's trajectory to ``path`` (.csv or .parquet), its summary as Parquet metadata."""
    if result.trajectory is None:
        raise ValueError("the episode was run without trajectory=True")
    return write_table(path, {c: result.trajectory[:, i] for i, c in enumerate(TRAJECTORY_COLUMNS)},
                       metadata=result.summary())
