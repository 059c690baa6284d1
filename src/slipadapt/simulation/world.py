"""The kernels' form of a model's environment: ground rows, and what each episode of a lifetime meets.

:class:`~slipadapt.model.environment.Environment` says it in the model's
terms; :func:`kernel_env` turns it into the tuple that
:func:`slipadapt.kernels.learning.lifetime` takes, and :func:`first_ground`
gives the ground of a lifetime's first episode (the baseline's).
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..kernels.learning import fixed_world
from ..model.integrators import EULER
from ..model.params import SLIPParams


def ground_rows(params: SLIPParams, max_episodes: int) -> tuple[np.ndarray, np.ndarray]:
    """(grounds, each episode's row): the environment's ground rows stacked, padded with zeros."""
    env = params.environment
    rows = env.grounds(params.reach(), max_episodes)
    grounds = np.zeros((len(rows), max(r.size for r in rows)))
    for q, r in enumerate(rows):
        grounds[q, :r.size] = r
    return grounds, env.ground_index(max_episodes)


def kernel_env(params: SLIPParams, max_episodes: int) -> tuple:
    """The ``env`` tuple of :func:`~slipadapt.kernels.learning.lifetime` for ``params.environment``.

    Each distinct (ground, mass) that episodes meet gets its own memo: an
    episode is a pure function of (α, leg stiffness) within one of them.
    """
    env = params.environment
    if env.is_default:
        return fixed_world(max_episodes)
    env.check_episodes(max_episodes)
    grounds, ground_of = ground_rows(params, max_episodes)
    load_from = env.load_from(max_episodes)
    loaded = np.arange(max_episodes) >= load_from
    _, memo_of = np.unique(np.stack([ground_of, loaded]), axis=1, return_inverse=True)
    return (grounds, ground_of, env.decay(max_episodes), memo_of.reshape(-1).astype(np.int64), int(load_from),
            float(env.load))


def first_ground(params: SLIPParams) -> tuple[np.ndarray, int] | None:
    """(grounds, row) of a lifetime's first episode, or None where it is flat ground."""
    env = params.environment
    if env.is_default:
        return None
    grounds, ground_of = ground_rows(params, 1)
    if grounds[int(ground_of[0]), 0] == 0.0:
        return None
    return grounds, int(ground_of[0])


def check_trajectory_ground(params: SLIPParams, integrator: str) -> None:
    """Refuse a trajectory of the exact integrator over a ground profile, which it does not record."""
    if integrator != EULER and not params.environment.ground.is_flat:
        raise InputError(f"the {integrator} integrator does not record trajectories over --ground "
                         f"{params.environment.ground.kind}; use --integrator euler for the trajectory")


def ground_heights(params: SLIPParams, x: np.ndarray) -> np.ndarray:
    """h(x), m, of the ground a lifetime's first episode meets, at the positions ``x`` (m); 0 on flat ground."""
    from ..kernels.ground import ground_height

    x = np.asarray(x, float)
    found = first_ground(params)
    if found is None:
        return np.zeros_like(x)
    grounds, row = found
    return np.array([ground_height(grounds, row, float(v)) for v in x.ravel()]).reshape(x.shape)
