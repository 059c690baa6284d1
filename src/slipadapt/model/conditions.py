"""The conditions under which the robustness study reruns the core of the paper (issue 12).

The paper computes every number with Forward Euler at Δt = 1 ms from one
exact apex start (y0 = 1 m, vx0 = 5 m/s, §2.1). A *condition* changes one of
those: the integrator and its step, noise on the start state, or noise on the
distance D the learner measures. A *reading* is the interpretation of the
paper's open choices the study runs under (``default``, the calibrated one,
or ``literal``, the straightforward one; ``docs/interpretation.md``).

The conditions are named as the issue names them (:data:`CONDITIONS`);
other steps and σ are written the same way (:func:`condition`):
``euler-0.2ms``, ``height-2cm``, ``speed-0.25`` (m/s), ``sense-0.5m``.
A noisy condition runs once per seed; seed i draws its start states with
:class:`~slipadapt.model.noise.StartNoise` and its measurements with
:class:`~slipadapt.model.noise.Sensing`, both from seed i, so every noisy
condition meets the same draws (scaled by its σ) at the same seed.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from ..errors import InputError, quote
from . import limits
from .integrators import EULER, EXACT
from .interpretation import DEFAULT, PAPER_LITERAL, Interpretation
from .noise import Sensing, StartNoise
from .params import SLIPParams


@dataclass(frozen=True)
class Condition:
    """One way of rerunning the study.

    Attributes
    ----------
    name : str
        The condition's name (``paper``, ``euler-0.5ms``, …).
    integrator : str
        ``euler`` or ``exact``.
    dt : float
        Euler time step, s (for ``exact`` only the step of sampled trajectories).
    height_sigma, speed_sigma : float
        Standard deviation of the start apex height (m) and forward speed (m/s) drawn around the
        paper's 1 m and 5 m/s; 0 for the paper's exact start.
    sense_sigma : float
        Standard deviation of Gaussian noise on the D the learner sees, m; 0 for none.
    """

    name: str
    integrator: str = EULER
    dt: float = 0.001
    height_sigma: float = 0.0
    speed_sigma: float = 0.0
    sense_sigma: float = 0.0

    @property
    def noisy(self) -> bool:
        """Whether the condition draws random numbers (and so needs seeds)."""
        return bool(self.height_sigma or self.speed_sigma or self.sense_sigma)

    def params(self) -> SLIPParams:
        """The model constants of this condition (the paper's, with this condition's dt)."""
        return SLIPParams(dt=self.dt)

    def noise(self) -> dict:
        """The noise of this condition, for reports: σ of height (m), speed (m/s) and sensing (m)."""
        return {"height_sigma": self.height_sigma, "speed_sigma": self.speed_sigma,
                "sense_sigma": self.sense_sigma}

    def start_noise(self, seed: int) -> StartNoise | None:
        """The start-state noise of seed ``seed``, or None if the condition starts where the paper does."""
        if not (self.height_sigma or self.speed_sigma):
            return None
        return StartNoise(self.height_sigma, self.speed_sigma, seed)

    def sensing(self, seed: int) -> Sensing | None:
        """The sensing noise of seed ``seed``, or None if the learner sees D exactly."""
        return Sensing(self.sense_sigma, seed) if self.sense_sigma else None

    def to_dict(self) -> dict:
        """Plain-dict form, for stored results."""
        return {"name": self.name, "integrator": self.integrator, "dt": self.dt, **self.noise()}


CONDITIONS: dict[str, Condition] = {c.name: c for c in (
    Condition("paper"),
    Condition("euler-0.5ms", dt=0.0005),
    Condition("euler-0.1ms", dt=0.0001),
    Condition("exact", integrator=EXACT),
    Condition("height-1cm", height_sigma=0.01),
    Condition("height-5cm", height_sigma=0.05),
    Condition("speed-0.1", speed_sigma=0.1),
    Condition("speed-0.5", speed_sigma=0.5),
    Condition("sense-0.1m", sense_sigma=0.1),
    Condition("sense-1m", sense_sigma=1.0),
)}
"""Every condition of the robustness study, by name, in the order the report lists them."""

READINGS: dict[str, Interpretation] = {"default": DEFAULT, "literal": PAPER_LITERAL}
"""The readings of the open choices the study runs under, by name."""

DEFAULT_READINGS = "default"
"""The readings ``slipadapt robustness`` runs unless told otherwise. The literal reading's sweeps take about
twice as long as the default's, and the whole study under both readings would take about three times the
issue's 45 minutes on 2 cores; ``--readings default,literal`` runs both."""

_PATTERNS = (
    (re.compile(r"euler-(.+)ms", re.ASCII), 1e-3, "dt"),
    (re.compile(r"height-(.+)cm", re.ASCII), 1e-2, "height_sigma"),
    (re.compile(r"speed-(.+)", re.ASCII), 1.0, "speed_sigma"),
    (re.compile(r"sense-(.+)m", re.ASCII), 1.0, "sense_sigma"),
)


def condition(name: str) -> Condition:
    """The condition of ``name``: one of :data:`CONDITIONS`, or one written as they are with another number
    (``euler-0.2ms``, ``height-2cm``, ``speed-0.25``, ``sense-0.5m``). :class:`InputError` otherwise."""
    if name in CONDITIONS:
        return CONDITIONS[name]
    for pattern, unit, field in _PATTERNS:
        m = pattern.fullmatch(name)
        if m is None:
            continue
        number = limits.parse_number(m[1])
        if number is None:
            raise InputError(f"condition {quote(name)!r}: {quote(m[1])!r} is not a number")
        value = number * unit
        if field == "dt":
            if not value > 0:
                raise InputError(f"condition {quote(name)!r}: the time step must be > 0 ms")
            limits.DT.check(value, f"condition {quote(name)!r}: time step dt")
            return Condition(name, dt=value)
        sigma = {"height_sigma": limits.HEIGHT_SIGMA, "speed_sigma": limits.SPEED_SIGMA,
                 "sense_sigma": limits.SENSE_SIGMA}[field]
        if value < 0:
            raise InputError(f"condition {quote(name)!r}: σ must be >= 0")
        sigma.check(value, f"condition {quote(name)!r}: {sigma.name}")
        return Condition(name, **{field: value})
    raise InputError(f"unknown condition {quote(name)!r}; choose from {', '.join(CONDITIONS)} "
                     "(or another number in the same form: euler-0.2ms, height-2cm, speed-0.25, sense-0.5m)")


def _names(text: str | list[str] | tuple[str, ...], known: dict | None, what: str) -> list[str]:
    items = text.split(",") if isinstance(text, str) else list(text)
    names = [n.strip() for n in items if n.strip()]
    if not names:
        raise InputError(f"give at least one {what}: {', '.join(CONDITIONS if known is None else known)}")
    for n in names if known is not None else ():
        if n not in known:
            raise InputError(f"unknown {what} {quote(n)!r}; choose from {', '.join(known)}")
    if len(set(names)) != len(names):
        raise InputError(f"each {what} may be given once")
    return names


def parse_conditions(text: str | list[str] | tuple[str, ...]) -> list[Condition]:
    """Conditions from a comma-separated list of names (:func:`condition`); :class:`InputError` for bad ones."""
    names = _names(text, None, "condition")
    return [condition(n) for n in names]


def parse_readings(text: str | list[str] | tuple[str, ...]) -> list[str]:
    """Reading names from a comma-separated list (``default``, ``literal``)."""
    return _names(text, READINGS, "reading")
