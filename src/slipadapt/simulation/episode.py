"""One SLIP episode (paper §2.1): the public, validating wrapper around the episode kernels.

An *episode* runs from the apex start until the body falls (y < 0) or the
episode time (10 s) runs out, in which case it counts as stable.
"""

from __future__ import annotations

import numpy as np

from ..kernels.euler import euler_episode, euler_trajectory
from ..kernels.exact import exact_episode
from ..kernels.exact_ground import exact_ground_record
from ..kernels.ground import ground_episode, ground_trajectory
from ..kernels.layout import (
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
from ..model import limits
from ..model.integrators import DEFAULT_INTEGRATOR, EULER, check_integrator
from ..model.params import SLIPParams, check_alpha, check_stiffness
from ..model.status import EpisodeEnd
from ..results.episode import EpisodeResult
from .world import check_trajectory_ground, first_ground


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

    Over the ground of ``params`` a lifetime's first episode meets
    (:mod:`slipadapt.model.environment`); the energy change is then measured
    from y = 0, not from the ground.

    Raises :class:`~slipadapt.errors.InputError` for α outside (0°, 180°),
    k outside (0, 10^7] N/m, non-finite numbers, an unknown integrator, or a
    ``trajectory`` too long to hold in memory (:func:`~slipadapt.model.limits.check_trajectory`).
    """
    alpha_deg = check_alpha(alpha_deg)
    stiffness = check_stiffness(stiffness)
    integrator = check_integrator(integrator)
    params = SLIPParams() if params is None else params
    if trajectory:
        limits.check_trajectory(params.n_steps)
    if trajectory:
        check_trajectory_ground(params, integrator)
    p = params.as_array()
    out = np.full(N_OUT, np.nan)
    traj = None
    ground = first_ground(params)
    if ground is not None and integrator != EULER:
        status = exact_ground_record(alpha_deg, stiffness, p, ground[0], ground[1], out)
    elif ground is not None:
        status = ground_episode(alpha_deg, stiffness, p, ground[0], ground[1], params.n_steps, out)
        if trajectory:
            buf = np.empty((params.n_steps + 1, N_TRAJ))
            rows = ground_trajectory(alpha_deg, stiffness, p, ground[0], ground[1], params.n_steps, buf)
            traj = buf[:rows]
    elif integrator == EULER:
        status = euler_episode(alpha_deg, stiffness, p, params.n_steps, out)
        if trajectory:
            buf = np.empty((params.n_steps + 1, N_TRAJ))
            rows = euler_trajectory(alpha_deg, stiffness, p, params.n_steps, buf)
            traj = buf[:rows]
    else:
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
