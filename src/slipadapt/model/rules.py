"""Rule sets of the trial-and-error learner (paper §2.2, Fig. 2).

A rule set has five rules, written as the paper writes them, e.g.
``Increase, Unfixed, Fixed, 0.67, 0.23``:

* R1 ``Increase | Decrease`` — direction of change when ΔD > 0 (opposite when ΔD < 0);
* R2 ``Fixed | Unfixed`` — whether an increase is a fixed amount or follows Eq. 1;
* R3 ``Fixed | Unfixed`` — the same for a decrease;
* R4 — μ of Eq. 1, and the fixed amount after an improvement;
* R5 — the fixed amount after a worsening.

Angle rules are A1–A5, stiffness rules S1–S5; the text is the same for both.
R4 and R5 take the 10 values ``linspace(0.01, 1.0, 10)`` (0.01, 0.12, …,
0.89, 1.00), which are the values in Tables 1–3; the text's "0.01 to 0.9"
is contradicted by Table 2's ``0.89, 1.00``.
"""

from __future__ import annotations

import functools
import itertools
import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from . import limits
from .interpretation import AmountPairing

AMOUNTS: tuple[float, ...] = tuple(round(float(v), 2) for v in np.linspace(0.01, 1.0, 10))
"""The 10 values of R4 and R5 explored in the paper: 0.01, 0.12, …, 0.89, 1.00."""

_DIRECTIONS = ("Increase", "Decrease")
_KINDS = ("Fixed", "Unfixed")


@dataclass(frozen=True, order=True)
class RuleSet:
    """One rule set R1–R5 (§2.2).

    Attributes
    ----------
    increase : bool
        R1: True for ``Increase`` (raise the parameter after an improvement).
    increase_fixed : bool
        R2: True for ``Fixed`` increases, False for ``Unfixed`` (Eq. 1).
    decrease_fixed : bool
        R3: True for ``Fixed`` decreases, False for ``Unfixed`` (Eq. 1).
    r4 : float
        R4: μ of Eq. 1 and the fixed amount after an improvement (paper units; see
        :class:`~slipadapt.interpretation.Interpretation` for angle units and the
        10^4 stiffness factor).
    r5 : float
        R5: the fixed amount after a worsening.
    """

    increase: bool
    increase_fixed: bool
    decrease_fixed: bool
    r4: float
    r5: float

    def __post_init__(self) -> None:
        # Any finite amount >= 0 is accepted here, not only limits.RULE_AMOUNT: the kernels are
        # tested with amounts whose stiffness overflows (the lifetime ends as unsuitable); rule
        # text from users is held to RULE_AMOUNT by parse().
        for name in ("r4", "r5"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)):
                raise InputError(f"rule {name.upper()} must be a number, got {limits.shown(v)}")
            v = float(v)
            if not math.isfinite(v) or v < 0.0:
                raise InputError(f"rule {name.upper()} must be a finite number >= 0, got {v!r}")
            object.__setattr__(self, name, v)
        for name in ("increase", "increase_fixed", "decrease_fixed"):
            object.__setattr__(self, name, bool(getattr(self, name)))

    @classmethod
    def parse(cls, text: str) -> "RuleSet":
        """Parse the paper's notation, e.g. ``"Increase, Unfixed, Fixed, 0.67, 0.23"``.

        Words are case-insensitive; brackets around the list are allowed. R4 and R5
        are numbers in ASCII digits within :data:`~slipadapt.model.limits.RULE_AMOUNT`
        (0 to 100; the paper's are 0.01 to 1.00). Raises :class:`InputError` with the
        reason if the text is malformed, quoting at most about 80 characters of it.
        """
        if not isinstance(text, str):
            raise InputError(f"a rule set must be text, got {limits.shown(text)}")
        body = text.strip().strip("[]()").strip()
        parts = [p.strip() for p in body.split(",")]
        if len(parts) != 5:
            raise InputError(
                f"a rule set has 5 comma-separated rules like 'Increase, Unfixed, Fixed, 0.67, 0.23'; "
                f"got {len(parts)} in {limits.shown(text)}")
        r1, r2, r3 = (p.capitalize() for p in parts[:3])
        if r1 not in _DIRECTIONS:
            raise InputError(f"rule 1 must be Increase or Decrease, got {limits.shown(parts[0])}")
        for i, r in ((2, r2), (3, r3)):
            if r not in _KINDS:
                raise InputError(f"rule {i} must be Fixed or Unfixed, got {limits.shown(parts[i - 1])}")
        values = []
        for i, p in ((4, parts[3]), (5, parts[4])):
            v = limits.parse_number(p)
            if v is None:
                raise InputError(f"rule {i} must be a number in ASCII digits, got {limits.shown(p)}")
            values.append(limits.RULE_AMOUNT.check(v, f"rule {i}"))
        return cls(r1 == "Increase", r2 == "Fixed", r3 == "Fixed", *values)

    def __str__(self) -> str:
        return ", ".join([
            _DIRECTIONS[0 if self.increase else 1],
            _KINDS[0 if self.increase_fixed else 1],
            _KINDS[0 if self.decrease_fixed else 1],
            f"{self.r4:.2f}", f"{self.r5:.2f}",
        ])

    def uses_r5(self, pairing: AmountPairing = AmountPairing.BETTER_WORSE) -> bool:
        """Whether R5 can change a lifetime: only a Fixed change that is given the amount R5 reads it.

        With ``BETTER_WORSE`` pairing R5 is the amount after a worsening, which
        an Increase rule set answers with a decrease (R3) and a Decrease rule
        set with an increase (R2); with ``INCREASE_DECREASE`` it is the amount
        of a decrease (R3). Unfixed changes follow Eq. 1 with μ = R4.
        """
        if AmountPairing(pairing) is AmountPairing.INCREASE_DECREASE:
            return self.decrease_fixed
        return self.decrease_fixed if self.increase else self.increase_fixed

    def behaviour(self, pairing: AmountPairing = AmountPairing.BETTER_WORSE) -> str:
        """The rule set as text with an unused R5 written ``·``: rule sets with equal text act alike."""
        text = str(self)
        return text if self.uses_r5(pairing) else text.rsplit(", ", 1)[0] + ", ·"

    @property
    def column(self) -> int:
        """Index 0–7 of the first three binary rules, the columns of Figs. 4A and 6A.

        Order: R1 (Increase, Decrease) slowest, then R2, then R3 (Fixed, Unfixed).
        """
        return (0 if self.increase else 4) + (0 if self.increase_fixed else 2) + (0 if self.decrease_fixed else 1)

    def as_array(self) -> np.ndarray:
        """Flat float64 form for the kernels (slots R_* of :mod:`slipadapt.kernels.layout`)."""
        return np.array([1.0 if self.increase else -1.0, float(self.increase_fixed),
                         float(self.decrease_fixed), self.r4, self.r5])


@functools.cache
def _rule_sets() -> tuple[RuleSet, ...]:
    return tuple(RuleSet(r1, r2, r3, r4, r5)
                 for r1, r2, r3 in itertools.product((True, False), repeat=3)
                 for r4 in AMOUNTS for r5 in AMOUNTS)


def all_rule_sets() -> list[RuleSet]:
    """The 2^3 · 10 · 10 = 800 rule sets of §2.2, ordered by column, then R4, then R5.

    A new list each call (the frozen rule sets in it are built once).
    """
    return list(_rule_sets())


def rules_array(rules) -> np.ndarray:
    """Stack rule sets into the (n, N_RULE) float64 array the kernels take."""
    return np.array([r.as_array() for r in rules], dtype=np.float64).reshape(-1, 5)
