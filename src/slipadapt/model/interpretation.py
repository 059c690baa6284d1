"""The paper's open choices, made explicit (§2.2, §3.4).

The paper leaves several details of the learning method open. Each is one
field of the frozen :class:`Interpretation`; every stored result records the
interpretation that made it. ``docs/interpretation.md`` quotes the text behind
each option and the evidence for the default.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields, replace
from enum import IntEnum

import numpy as np

from ..errors import InputError
from . import limits


class FirstDelta(IntEnum):
    """1. ΔD after the first episode of a lifetime."""

    ZERO = 0
    """D_0 = 0: the first update uses ΔD = D_1."""
    SKIP = 1
    """No update until two episodes exist (episode 2 repeats episode 1's parameters)."""


class ZeroDelta(IntEnum):
    """2. What happens when ΔD = 0 exactly."""

    HOLD = 0
    """Neither better nor worse: no change."""
    WORSE = 1
    """Counts as a worsening (improvement needs ΔD > 0)."""
    BETTER = 2
    """Counts as an improvement (worsening needs ΔD < 0)."""


class Eq1Denominator(IntEnum):
    """3. Eq. 1, change = μ / (2 + ΔD), when ΔD ≤ −2."""

    AS_WRITTEN = 0
    """Taken literally: for ΔD < −2 the change flips sign, at ΔD = −2 it is infinite
    (which leaves the parameter range and ends the lifetime)."""
    ABS = 1
    """μ / (2 + |ΔD|): the step shrinks with the size of the change either way."""


class AmountPairing(IntEnum):
    """4. Which fixed amount R4 and R5 give, for Decrease rule sets in particular."""

    BETTER_WORSE = 0
    """R4 after an improvement, R5 after a worsening (§2.2 text)."""
    INCREASE_DECREASE = 1
    """R4 for an increase, R5 for a decrease (one reading of Fig. 2's footnote)."""


class AngleUnit(IntEnum):
    """5. Unit of an attack-angle change (R4, R5 and Eq. 1 for angle rules)."""

    DEGREES = 0
    RADIANS = 1


class SuccessCriterion(IntEnum):
    """6. When a lifetime counts as a success."""

    FIRST_STABLE = 0
    """The first stable episode ends the lifetime as a success."""
    FINAL_STABLE = 1
    """Learning goes on for all episodes; success if the last episode is stable."""


class Distance(IntEnum):
    """7. What the distance D of an episode is ("the distance the SLIP model has traveled")."""

    BODY_X = 0
    """The body's x at the end (negative after falling backwards)."""
    FOOT_X = 1
    """For a fall, the last foot position (the body's x if the leg never touched down)."""
    ABS_BODY_X = 2
    """For a fall, |x| of the body: displacement regardless of direction."""
    PATH_LENGTH = 3
    """The horizontal path length, Σ|Δx| over the steps: what an odometer would show."""
    NOMINAL = 4
    """vx0 · t: the distance covered at the start speed over the episode's time, i.e.
    how long the model kept locomoting, in metres."""


class UnfixedScaling(IntEnum):
    """8. Whether the 10^4 stiffness factor scales Eq. 1's change too."""

    ALL = 0
    """Footnote 1: "S4 and S5 are multiplied by a factor of 10^4" — μ = S4 included."""
    FIXED_ONLY = 1
    """Fig. 2: "If Rule S2/S3 is fixed, Rule S4/S5 is multiplied by 10^4"."""


class JointUpdate(IntEnum):
    """9. How α and k update together when both adapt (§3.4)."""

    SIMULTANEOUS = 0
    """Both rules apply after every episode, with the same ΔD."""
    ALTERNATING = 1
    """The angle rule after odd episodes, the stiffness rule after even ones."""


@dataclass(frozen=True)
class Interpretation:
    """One complete reading of the paper's learning method. See ``docs/interpretation.md``.

    The defaults are the reading chosen by ``slipadapt calibrate`` (angle changes
    in radians, D = vx0·t, ΔD = 0 counts as an improvement); :data:`PAPER_LITERAL`
    is the straightforward reading.

    Besides the nine enumerated choices, ``max_episodes`` is the lifetime length
    (§2.1, 100) and ``alpha_min``/``alpha_max`` the allowed attack-angle range in
    degrees (§2.2: "< 20°, > 90° … the learning process is terminated"). A
    parameter that becomes non-finite also ends the lifetime as unsuitable. Their
    ranges are :data:`~slipadapt.model.limits.MAX_EPISODES`,
    :data:`~slipadapt.model.limits.ALPHA` and
    :data:`~slipadapt.model.limits.STIFFNESS_FACTOR`.
    """

    first_delta: FirstDelta = FirstDelta.ZERO
    zero_delta: ZeroDelta = ZeroDelta.BETTER
    eq1_denominator: Eq1Denominator = Eq1Denominator.AS_WRITTEN
    amount_pairing: AmountPairing = AmountPairing.BETTER_WORSE
    angle_unit: AngleUnit = AngleUnit.RADIANS
    success: SuccessCriterion = SuccessCriterion.FIRST_STABLE
    distance: Distance = Distance.NOMINAL
    unfixed_scaling: UnfixedScaling = UnfixedScaling.ALL
    joint_update: JointUpdate = JointUpdate.SIMULTANEOUS
    stiffness_factor: float = 1.0e4
    max_episodes: int = 100
    alpha_min: float = 20.0
    alpha_max: float = 90.0

    def __post_init__(self) -> None:
        for f in fields(self):
            if isinstance(f.type, str) and f.type in _ENUMS:
                enum = _ENUMS[f.type]
                value = getattr(self, f.name)
                try:
                    value = enum[value.upper()] if isinstance(value, str) else enum(value)
                except (KeyError, ValueError):
                    choices = ", ".join(m.name.lower() for m in enum)
                    raise InputError(f"{f.name} must be one of {choices}; got {value!r}") from None
                object.__setattr__(self, f.name, value)
        if not (isinstance(self.max_episodes, (int, np.integer)) and self.max_episodes >= 1):
            raise InputError(f"max_episodes must be a positive integer, got {limits.shown(self.max_episodes)}")
        limits.MAX_EPISODES.check(self.max_episodes)
        limits.ALPHA.check(self.alpha_min, "alpha_min")
        limits.ALPHA.check(self.alpha_max, "alpha_max")
        if not (0.0 < self.alpha_min < self.alpha_max < 180.0):
            raise InputError("need 0 < alpha_min < alpha_max < 180 degrees")
        limits.STIFFNESS_FACTOR.check(self.stiffness_factor)

    def replace(self, **changes) -> "Interpretation":
        """A copy with some fields changed (names or enum values accepted)."""
        return replace(self, **changes)

    def to_dict(self) -> dict:
        """Plain dict with enum members as lower-case names, for metadata and JSON."""
        return {k: (v.name.lower() if isinstance(v, IntEnum) else v) for k, v in asdict(self).items()}

    @classmethod
    def from_dict(cls, d: dict) -> "Interpretation":
        """Inverse of :meth:`to_dict`."""
        return cls(**d)

    def label(self) -> str:
        """Short text naming the choices that differ from :data:`PAPER_LITERAL`."""
        base, mine = PAPER_LITERAL.to_dict(), self.to_dict()
        diff = [f"{k}={v}" for k, v in mine.items() if base[k] != v]
        return ", ".join(diff) if diff else "literal reading"

    def as_array(self, sense_sigma: float = 0.0, sense_seed: int = 0, hold_stable: bool = False) -> np.ndarray:
        """Flat float64 form for the kernels (slots I_* of :mod:`slipadapt.kernels.layout`).

        The fields are followed by three slots the kernels read next to them:
        the σ (m) and seed of noise on the D the learner sees
        (:class:`slipadapt.model.noise.Sensing`), none by default; and whether
        the learner holds its parameters after a stable episode instead of
        applying its rule (a lifetime that goes on after success, ``success =
        final_stable``, in a world that changes: issue 13), no by default.
        """
        return np.array([float(getattr(self, name)) for name in INTERPRETATION_FIELDS]
                        + [float(sense_sigma), float(sense_seed), 1.0 if hold_stable else 0.0])


_ENUMS = {e.__name__: e for e in (FirstDelta, ZeroDelta, Eq1Denominator, AmountPairing, AngleUnit,
                                  SuccessCriterion, Distance, UnfixedScaling, JointUpdate)}

INTERPRETATION_FIELDS: tuple[str, ...] = tuple(f.name for f in fields(Interpretation))

PAPER_LITERAL = Interpretation(zero_delta=ZeroDelta.HOLD, angle_unit=AngleUnit.DEGREES,
                               distance=Distance.BODY_X)
"""The straightforward reading: D_0 = 0, degrees, first stable episode ends the lifetime, D = body x."""

DEFAULT = Interpretation()
"""The default reading (see ``docs/interpretation.md`` for the evidence)."""
