"""Noise on the start state and on the learner's measurement (issue 12).

The paper starts every episode at one apex state, y0 = 1 m and vx0 = 5 m/s
(§2.1), and its learner sees each episode's distance D exactly (§2.2). Two
kinds of noise test whether its conclusions depend on that:

* :class:`StartNoise` draws each start's own apex height and forward speed
  around the paper's values. A start's lifetimes begin every episode from its
  drawn state, as the paper's begin every episode from its one state, so the
  learner still faces a repeatable task; what changes is the task, start by
  start. Every rule set from a start meets the same drawn state, so rule sets
  are compared on equal terms.
* :class:`Sensing` adds Gaussian noise to every D the learner sees; the
  episode itself is unchanged (:mod:`slipadapt.kernels.sensing`).

Both are reproducible from their seed alone: the start states from numpy's
``default_rng(seed)`` (one standard normal per start for the height, then one
per start for the speed, the same draws for every σ), the sensing draws from
a counter-based generator keyed on (seed, start, episode).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from . import limits
from .params import SLIPParams


def _seed(seed) -> int:
    return limits.SEED.check(seed, "seed")


@dataclass(frozen=True)
class StartNoise:
    """Each start's apex height and forward speed drawn around the model's (§2.1).

    Attributes
    ----------
    height_sigma : float
        Standard deviation of the apex height y0, m.
    speed_sigma : float
        Standard deviation of the forward speed vx0, m/s.
    seed : int
        Seed of the draws, 0 … 2**32 − 1.
    """

    height_sigma: float = 0.0
    speed_sigma: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "height_sigma", limits.HEIGHT_SIGMA.check(self.height_sigma))
        object.__setattr__(self, "speed_sigma", limits.SPEED_SIGMA.check(self.speed_sigma))
        object.__setattr__(self, "seed", _seed(self.seed))

    def draw(self, n_starts: int, params: SLIPParams | None = None) -> np.ndarray:
        """The (n_starts, 2) apex states: y0 (m) and vx0 (m/s) of each start, around those of ``params``.

        A drawn height at or below 1 mm or a speed at or below 1 mm/s (more than 19 σ away at the
        largest σ allowed) is clipped there, so that every start begins in flight, moving forward.
        """
        params = SLIPParams() if params is None else params
        rng = np.random.default_rng(self.seed)
        z_height = rng.standard_normal(n_starts)
        z_speed = rng.standard_normal(n_starts)
        apex = np.empty((n_starts, 2))
        apex[:, 0] = np.maximum(params.y0 + self.height_sigma * z_height, 1e-3)
        apex[:, 1] = np.maximum(params.vx0 + self.speed_sigma * z_speed, 1e-3)
        return apex

    def to_dict(self) -> dict:
        """Plain-dict form, for stored results."""
        return asdict(self)


@dataclass(frozen=True)
class Sensing:
    """Gaussian noise on every D the learner sees (§2.2's D_i), with its seed.

    Attributes
    ----------
    sigma : float
        Standard deviation, m.
    seed : int
        Seed of the draws, 0 … 2**32 − 1.
    """

    sigma: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "sigma", limits.SENSE_SIGMA.check(self.sigma))
        object.__setattr__(self, "seed", _seed(self.seed))

    def to_dict(self) -> dict:
        """Plain-dict form, for stored results."""
        return asdict(self)
