"""One SLIP episode (paper §2.1): the public, validating wrapper around the kernels.

An *episode* runs from the apex start until the body falls (y < 0) or the
episode time (10 s) runs out, in which case it counts as stable.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .integrators import DEFAULT_INTEGRATOR, EULER, check_integrator
from .kernels.euler import euler_episode, euler_trajectory
from .kernels.layout import (
    N_OUT,
    N_TRAJ,
    O_DISTANCE,
    O_DURATION,
    O_FOOT_X,
    O_STANCE,
    O_STANCE_PHASES,
    O_STEPS,
    O_VX,
    O_VY,
    O_X,
    O_Y,
)
from .params import SLIPParams, check_alpha, check_stiffness
from .status import EpisodeEnd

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


def mechanical_energy(params: SLIPParams, stiffness: float, x: float, y: float,
                      vx: float, vy: float, stance: bool, foot_x: float) -> float:
    """Kinetic + gravitational + spring energy of the body, J (spring term only in stance)."""
    e = 0.5 * params.mass * (vx * vx + vy * vy) + params.mass * params.gravity * y
    if stance:
        leg = float(np.hypot(x - foot_x, y))
        e += 0.5 * stiffness * (params.rest_length - leg) ** 2
    return e


def run_episode(alpha_deg: float, stiffness: float, params: SLIPParams | None = None,
                integrator: str = DEFAULT_INTEGRATOR, trajectory: bool = False) -> EpisodeResult:
    """Simulate one episode at attack angle ``alpha_deg`` (°) and stiffness (N/m), §2.1.

    Raises :class:`~slipadapt.errors.InputError` for α outside (0°, 180°),
    k ≤ 0, non-finite numbers or an unknown integrator.
    """
    alpha_deg = check_alpha(alpha_deg)
    stiffness = check_stiffness(stiffness)
    integrator = check_integrator(integrator)
    params = SLIPParams() if params is None else params
    p = params.as_array()
    out = np.full(N_OUT, np.nan)
    traj = None
    if integrator == EULER:
        status = euler_episode(alpha_deg, stiffness, p, params.n_steps, out)
        if trajectory:
            buf = np.empty((params.n_steps + 1, N_TRAJ))
            rows = euler_trajectory(alpha_deg, stiffness, p, params.n_steps, buf)
            traj = buf[:rows]
    else:
        from .kernels.exact import exact_episode  # scipy is imported only when needed

        run = exact_episode(alpha_deg, stiffness, p, out, record=trajectory)
        status, traj = run.status, run.trajectory
    e0 = mechanical_energy(params, stiffness, params.x0, params.y0, params.vx0, params.vy0, False, 0.0)
    e1 = mechanical_energy(params, stiffness, out[O_X], out[O_Y], out[O_VX], out[O_VY],
                           bool(out[O_STANCE]), out[O_FOOT_X])
    return EpisodeResult(
        alpha_deg=alpha_deg,
        stiffness=stiffness,
        end=EpisodeEnd(int(status)),
        distance=float(out[O_DISTANCE]),
        duration=float(out[O_DURATION]),
        steps=int(out[O_STEPS]),
        stance_phases=int(out[O_STANCE_PHASES]),
        energy_change=float((e1 - e0) / e0),
        integrator=integrator,
        params=params,
        trajectory=traj,
    )
