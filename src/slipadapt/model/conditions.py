"""The conditions under which the robustness study reruns the core of the paper (issue 12).

The paper computes every number with Forward Euler at Δt = 1 ms from one
exact apex start (y0 = 1 m, vx0 = 5 m/s, §2.1). A *condition* changes one of
those: the integrator and its step, noise on the start state, or noise on the
distance D the learner measures. A *reading* is the interpretation of the
paper's open choices the study runs under (``default``, the calibrated one,
or ``literal``, the straightforward one; ``docs/interpretation.md``).

The conditions are named as the issue names them. The integration
conditions run today; the noise conditions are defined here with their
σ so that their names are reserved and documented, and are refused with a
clear reason until the engine draws noisy start states and measurements.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import InputError, quote
from .integrators import EULER, EXACT
from .interpretation import DEFAULT, PAPER_LITERAL, Interpretation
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

AVAILABLE: tuple[str, ...] = tuple(n for n, c in CONDITIONS.items() if not c.noisy)
"""The conditions that run today (the noisy ones need noise in the engine, not built yet)."""


def _names(text: str | list[str] | tuple[str, ...], known: dict, what: str) -> list[str]:
    items = text.split(",") if isinstance(text, str) else list(text)
    names = [n.strip() for n in items if n.strip()]
    if not names:
        raise InputError(f"give at least one {what}: {', '.join(known)}")
    for n in names:
        if n not in known:
            raise InputError(f"unknown {what} {quote(n)!r}; choose from {', '.join(known)}")
    if len(set(names)) != len(names):
        raise InputError(f"each {what} may be given once")
    return names


def parse_conditions(text: str | list[str] | tuple[str, ...]) -> list[Condition]:
    """Conditions from a comma-separated list of names; :class:`InputError` for unknown or not yet runnable ones."""
    names = _names(text, CONDITIONS, "condition")
    noisy = [n for n in names if CONDITIONS[n].noisy]
    if noisy:
        raise InputError(f"noise conditions ({quote(', '.join(noisy), 40)}) are not built yet; "
                         f"available: {', '.join(AVAILABLE)}")
    return [CONDITIONS[n] for n in names]


def parse_readings(text: str | list[str] | tuple[str, ...]) -> list[str]:
    """Reading names from a comma-separated list (``default``, ``literal``)."""
    return _names(text, READINGS, "reading")
