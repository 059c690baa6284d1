"""Rule families: parametrised learning rules with documented parameter spaces (issue 14, §4).

§4 of the paper: "Nonlinear optimization approaches, like Genetic Algorithms,
could be used to explore this big parameter space. Clearly, extending the
rules with additional features will potentially improve performance as
well." A *family* is a learning rule with free parameters; a *candidate* is
one family with every parameter set, written as a plain dict of named values
(numbers, or the names of a choice). Optimisers search a family's space
through its unit-cube coding (:meth:`Family.decode`): coordinate u ∈ [0, 1)
of a real parameter maps linearly or on a log scale onto [low, high], that
of a choice to choice ⌊u·n⌋.

The families:

* ``paper`` — the paper's rule sets R1–R5 for angle and stiffness together
  (§2.2, Fig. 2), with R4 and R5 continuous in [0.001, 2] (log scale), the
  joint-update choice (``docs/interpretation.md``) and which parameters are
  adapted. Uses the sign of ΔD and, through Eq. 1, its size.
* ``direction`` — remembers the direction of its last change: keeps it after
  an improvement (ΔD ≥ 0), reverses it after a worsening, fixed steps of α
  and k. Uses the sign of ΔD.
* ``adaptive`` — ``direction`` with Rprop's steps: ×η+ after repeated
  improvements, ×η− after a worsening. Uses the sign of ΔD and its history.
* ``fall`` — senses more than D: the sign of the body's horizontal velocity
  at the fall (forwards or backwards), which tells the two sides of the J
  apart (§3.2). Signed changes of α and k for each side, shrinking by γ per
  episode. Does not use D.

The compiled steps of the last three are :mod:`slipadapt.kernels.families`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from . import limits


@dataclass(frozen=True)
class Parameter:
    """One free parameter of a family.

    ``kind`` is ``"float"`` (linear in [low, high]), ``"log"`` (log scale in
    [low, high], low > 0) or ``"choice"`` (one of ``choices``).
    """

    name: str
    kind: str
    doc: str
    low: float = 0.0
    high: float = 1.0
    choices: tuple[str, ...] = ()
    unit: str = ""

    def decode(self, u: float):
        """The value at unit coordinate ``u`` (clipped to [0, 1])."""
        u = min(max(float(u), 0.0), 1.0)
        if self.kind == "choice":
            return self.choices[min(int(u * len(self.choices)), len(self.choices) - 1)]
        if self.kind == "log":
            v = math.exp(math.log(self.low) + u * (math.log(self.high) - math.log(self.low)))
        else:
            v = self.low + u * (self.high - self.low)
        return float(min(max(v, self.low), self.high))

    def check(self, value):
        """``value`` if it is valid for this parameter, else :class:`InputError`."""
        if self.kind == "choice":
            if not isinstance(value, str) or value not in self.choices:
                raise InputError(f"parameter {self.name} must be one of {', '.join(self.choices)}, "
                                 f"got {limits.shown(value)}")
            return value
        return limits.Range(f"parameter {self.name}", self.low, self.high, self.unit).check(value)


@dataclass(frozen=True)
class Family:
    """A parametrised learning rule: its name, what it senses and its parameters."""

    name: str
    senses: str
    doc: str
    parameters: tuple[Parameter, ...]

    @property
    def names(self) -> tuple[str, ...]:
        """The parameters' names, in order."""
        return tuple(p.name for p in self.parameters)

    @property
    def dimension(self) -> int:
        """Number of parameters (coordinates of the unit-cube coding)."""
        return len(self.parameters)

    def decode(self, u) -> dict:
        """The candidate at unit-cube point ``u`` (length :attr:`dimension`)."""
        u = np.asarray(u, dtype=np.float64).reshape(-1)
        if u.size != self.dimension:
            raise ValueError(f"family {self.name} has {self.dimension} coordinates, got {u.size}")
        return {p.name: p.decode(v) for p, v in zip(self.parameters, u)}

    def check(self, values) -> dict:
        """A complete, valid candidate of this family (a dict of every parameter), or :class:`InputError`."""
        if not isinstance(values, dict):
            raise InputError(f"a {self.name} learner is a mapping of its parameters, got {limits.shown(values)}")
        missing = [n for n in self.names if n not in values]
        extra = [str(n) for n in values if n not in self.names]
        if missing or extra:
            raise InputError(f"a {self.name} learner has the parameters {', '.join(self.names)}"
                             + (f"; missing {', '.join(missing)}" if missing else "")
                             + (f"; unknown {limits.shown(', '.join(extra))}" if extra else ""))
        return {p.name: p.check(values[p.name]) for p in self.parameters}


def _rules(prefix: str, what: str) -> tuple[Parameter, ...]:
    return (
        Parameter(f"{prefix}_r1", "choice", f"R1 of the {what} rule set: direction after an improvement",
                  choices=("Increase", "Decrease")),
        Parameter(f"{prefix}_r2", "choice", f"R2: whether an increase of {what} is a fixed amount or Eq. 1",
                  choices=("Fixed", "Unfixed")),
        Parameter(f"{prefix}_r3", "choice", f"R3: the same for a decrease of {what}", choices=("Fixed", "Unfixed")),
        Parameter(f"{prefix}_r4", "log", "R4: μ of Eq. 1 and the fixed amount after an improvement", 0.001, 2.0),
        Parameter(f"{prefix}_r5", "log", "R5: the fixed amount after a worsening", 0.001, 2.0),
    )


_DIRECTIONS = ("increase", "decrease")
_STEPS = (
    Parameter("step_alpha", "log", "step of the attack angle", 0.05, 10.0, unit="deg"),
    Parameter("step_stiffness", "log", "step of the stiffness", 10.0, 10000.0, unit="N/m"),
    Parameter("first_alpha", "choice", "direction of the first change of α", choices=_DIRECTIONS),
    Parameter("first_stiffness", "choice", "direction of the first change of k", choices=_DIRECTIONS),
)

FAMILIES: dict[str, Family] = {f.name: f for f in (
    Family("paper", "the sign and size of ΔD",
           "the paper's rule sets R1–R5 for angle and stiffness together (§2.2), R4 and R5 continuous; the "
           "amounts are in the interpretation's units (its angle unit; ×10^4 N/m by default)",
           _rules("angle", "angle") + _rules("stiffness", "stiffness") + (
               Parameter("joint_update", "choice", "how both rule sets act after one episode "
                         "(docs/interpretation.md)", choices=("simultaneous", "alternating")),
               Parameter("adapt", "choice", "which parameters are adapted",
                         choices=("both", "angle", "stiffness")))),
    Family("direction", "the sign of ΔD",
           "keeps the direction of its last change after an improvement (ΔD ≥ 0), reverses both after a "
           "worsening; fixed steps of α and k", _STEPS),
    Family("adaptive", "the sign of ΔD and of the ΔD before it",
           "direction, with Rprop's steps: ×η+ after an improvement that follows an improvement (up to 20° "
           "and 20,000 N/m), ×η− after a worsening",
           _STEPS + (Parameter("eta_plus", "float", "growth of a step after repeated improvements", 1.0, 2.0),
                     Parameter("eta_minus", "float", "shrinking of a step after a worsening", 0.1, 1.0))),
    Family("fall", "whether the body fell forwards (vx ≥ 0 at the fall) or backwards; not D",
           "signed changes of α and k after a forward and after a backward fall, scaled by γ^e in episode e; "
           "a stable episode changes nothing",
           (Parameter("forward_alpha", "float", "change of α after a forward fall", -10.0, 10.0, unit="deg"),
            Parameter("forward_stiffness", "float", "change of k after a forward fall", -10000.0, 10000.0,
                      unit="N/m"),
            Parameter("backward_alpha", "float", "change of α after a backward fall", -10.0, 10.0, unit="deg"),
            Parameter("backward_stiffness", "float", "change of k after a backward fall", -10000.0, 10000.0,
                      unit="N/m"),
            Parameter("gamma", "float", "shrinking of both changes per episode", 0.5, 1.0))),
)}
"""The built-in families, by name."""


def family(name: str) -> Family:
    """The family called ``name``, or :class:`InputError` naming the known ones."""
    if not isinstance(name, str) or name not in FAMILIES:
        raise InputError(f"family must be one of {', '.join(FAMILIES)}, got {limits.shown(name)}")
    return FAMILIES[name]
