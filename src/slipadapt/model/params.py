"""Model constants of the SLIP model (paper §2.1, after Seyfarth et al. 2003).

Everything the simulator needs is held in one frozen :class:`SLIPParams`.
Quantities that follow from the constants (number of steps, touchdown height)
are properties, never stored values.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numpy as np

from ..errors import InputError
from . import limits
from .environment import Environment


def check_finite(name: str, value: float) -> float:
    """Return ``value`` as a float, or raise :class:`InputError` if it is not a finite number."""
    try:
        v = float(value)
    except (TypeError, ValueError, OverflowError):
        raise InputError(f"{name} must be a number, got {limits.shown(value)}") from None
    if not math.isfinite(v):
        raise InputError(f"{name} must be finite, got {limits.shown(value)}")
    return v


def check_positive(name: str, value: float) -> float:
    """Return ``value`` as a float, or raise :class:`InputError` unless it is finite and > 0."""
    v = check_finite(name, value)
    if v <= 0.0:
        raise InputError(f"{name} must be positive, got {limits.shown(value)}")
    return v


def check_alpha(alpha_deg: float) -> float:
    """Validate an attack angle in degrees measured from the ground: 0° < α < 180° (:data:`limits.ALPHA`)."""
    return limits.ALPHA.check(check_finite("attack angle alpha (deg)", alpha_deg))


def check_stiffness(stiffness: float) -> float:
    """Validate a leg stiffness in N/m: 0 < k ≤ 10^7 (:data:`limits.STIFFNESS`)."""
    return limits.STIFFNESS.check(check_finite("stiffness k (N/m)", stiffness))


_RANGES = {"mass": limits.MASS, "rest_length": limits.REST_LENGTH, "gravity": limits.GRAVITY_MODEL,
           "dt": limits.DT, "duration": limits.DURATION, "x0": limits.START_X, "y0": limits.HEIGHT_MODEL,
           "vx0": limits.SPEED_MODEL, "vy0": limits.VERTICAL_SPEED}
"""The range of each constant (:mod:`slipadapt.model.limits`; the command line asks for g, vx0, y0 > 0)."""


@dataclass(frozen=True)
class SLIPParams:
    """Constants of one SLIP episode.

    Defaults are the paper's (§2.1): m = 80 kg, l0 = 1 m, Euler step 1 ms,
    episodes of at most 10 s, and Seyfarth et al.'s (2003) apex start at
    y = 1 m with 5 m/s forward speed.

    Attributes
    ----------
    mass : float
        Point mass m, kg.
    rest_length : float
        Leg rest length l0, m.
    gravity : float
        Gravitational acceleration g, m/s^2.
    dt : float
        Integration time step, s (the Euler integrator's step; §2.1 "Δt = 0.001 s").
    duration : float
        Episode length after which the run counts as stable, s (§2.1 "t = 10 s").
    x0, y0 : float
        Start position of the body, m (apex).
    vx0, vy0 : float
        Start velocity of the body, m/s.
    environment : Environment
        Ground, leg wear and load (:mod:`slipadapt.model.environment`); the
        default is the paper's flat ground with neither.
    """

    mass: float = 80.0
    rest_length: float = 1.0
    gravity: float = 9.81
    dt: float = 0.001
    duration: float = 10.0
    x0: float = 0.0
    y0: float = 1.0
    vx0: float = 5.0
    vy0: float = 0.0
    environment: Environment = field(default_factory=Environment)

    def __post_init__(self) -> None:
        if isinstance(self.environment, dict):
            object.__setattr__(self, "environment", Environment.from_dict(self.environment))
        if not isinstance(self.environment, Environment):
            raise InputError("environment must be an Environment")
        for name in ("mass", "rest_length", "dt", "duration"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))
        for name in ("gravity", "x0", "y0", "vx0", "vy0"):
            object.__setattr__(self, name, check_finite(name, getattr(self, name)))
        for name, rng in _RANGES.items():
            rng.check(getattr(self, name), name)
        if self.dt > self.duration:
            raise InputError(f"dt ({self.dt}) must not exceed duration ({self.duration})")
        limits.n_steps(self.duration, self.dt)
        self.environment.check_height(self.y0)

    @property
    def n_steps(self) -> int:
        """Number of Euler steps in a full episode: round(duration / dt) (10,000 by default)."""
        return int(round(self.duration / self.dt))

    def touchdown_height(self, alpha_deg: float) -> float:
        """Height y = l0·sin α at which the leg, held at α, touches the ground (m)."""
        return self.rest_length * math.sin(math.radians(alpha_deg))

    def as_array(self) -> np.ndarray:
        """The constants as the flat float64 array the kernels take (order of :data:`PARAM_FIELDS`)."""
        return np.array([getattr(self, f) for f in PARAM_FIELDS], dtype=np.float64)

    def to_dict(self) -> dict:
        """Plain-dict form, for metadata of stored results; the environment appears only when it is not
        the paper's, so that results on flat ground keep the metadata they had."""
        d = {f: getattr(self, f) for f in PARAM_FIELDS}
        if not self.environment.is_default:
            d["environment"] = self.environment.to_dict()
        return d

    def reach(self) -> float:
        """How far an episode could carry the body or its foot, m (:func:`~slipadapt.model.environment.reach`)."""
        from .environment import reach

        g = self.environment.ground
        depth = 10.0 * (g.roughness or 0.0) + abs(g.step_height or 0.0)
        return reach(self.x0, self.y0, self.vx0, self.vy0, self.gravity, self.duration, self.rest_length, depth)


PARAM_FIELDS: tuple[str, ...] = tuple(f.name for f in fields(SLIPParams) if f.name != "environment")
"""The numeric constants, in the order of :meth:`SLIPParams.as_array`."""
