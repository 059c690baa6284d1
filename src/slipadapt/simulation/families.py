"""Candidates of a rule family as a learner the engines run (issue 14).

A batch of candidates of one family (:mod:`slipadapt.model.families`) becomes
one learner with a row per candidate, so that an optimiser's whole
population runs in one engine call and shares each start's episode memo:

* ``paper`` candidates become :class:`~slipadapt.simulation.engine.RulePairs`
  with a reading per pair (its joint update). A candidate that adapts one
  parameter gives the other a rule set that never changes it (Fixed, Fixed,
  amounts 0, so k + 0 = k bit for bit) and learns with simultaneous updates,
  which is what the paper's single-parameter rule sets do.
* the compiled families become a :class:`FamilyLearner`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..kernels.families import (
    FAMILY_CODES,
    N_THETA,
    SENSING_CODES,
    T_BACKWARD_ALPHA,
    T_BACKWARD_STIFFNESS,
    T_DIR_ALPHA,
    T_DIR_STIFFNESS,
    T_ETA_MINUS,
    T_ETA_PLUS,
    T_FORWARD_ALPHA,
    T_FORWARD_STIFFNESS,
    T_GAMMA,
    T_STEP_ALPHA,
    T_STEP_STIFFNESS,
)
from ..model.families import family
from ..model.interpretation import Interpretation, JointUpdate
from ..model.rules import RuleSet
from .engine import RulePairs

_STILL = RuleSet(True, True, True, 0.0, 0.0)
"""A rule set that never changes its parameter: both changes are fixed amounts of 0."""


@dataclass(frozen=True)
class FamilyLearner:
    """Candidates of a compiled family: row r of ``theta`` (the slots of :mod:`slipadapt.kernels.families`)."""

    name: str
    theta: np.ndarray

    def __post_init__(self) -> None:
        theta = np.ascontiguousarray(self.theta, dtype=np.float64).reshape(-1, N_THETA)
        object.__setattr__(self, "theta", theta)

    @property
    def code(self) -> int:
        """The family's kernel code."""
        return FAMILY_CODES[self.name]

    @property
    def n_pairs(self) -> int:
        """Number of candidates (the engines' rule pairs)."""
        return self.theta.shape[0]

    @property
    def senses_fall(self) -> bool:
        """Whether the family reads the fall velocity, which only the scalar engine reports."""
        return self.code in SENSING_CODES

    def kernel_form(self) -> tuple:
        """The tuple the kernels take: (theta, code)."""
        return (self.theta, self.code)


def paper_rule_sets(values: dict) -> tuple[RuleSet | None, RuleSet | None]:
    """The (angle, stiffness) rule sets of a ``paper`` candidate; None for a parameter it does not adapt."""
    def rule(prefix):
        return RuleSet(values[f"{prefix}_r1"] == "Increase", values[f"{prefix}_r2"] == "Fixed",
                       values[f"{prefix}_r3"] == "Fixed", values[f"{prefix}_r4"], values[f"{prefix}_r5"])
    adapt = values["adapt"]
    return (rule("angle") if adapt in ("both", "angle") else None,
            rule("stiffness") if adapt in ("both", "stiffness") else None)


def _theta(name: str, values: dict) -> np.ndarray:
    row = np.zeros(N_THETA)
    if name == "fall":
        row[T_FORWARD_ALPHA] = values["forward_alpha"]
        row[T_FORWARD_STIFFNESS] = values["forward_stiffness"]
        row[T_BACKWARD_ALPHA] = values["backward_alpha"]
        row[T_BACKWARD_STIFFNESS] = values["backward_stiffness"]
        row[T_GAMMA] = values["gamma"]
        return row
    row[T_STEP_ALPHA] = values["step_alpha"]
    row[T_STEP_STIFFNESS] = values["step_stiffness"]
    row[T_DIR_ALPHA] = 1.0 if values["first_alpha"] == "increase" else -1.0
    row[T_DIR_STIFFNESS] = 1.0 if values["first_stiffness"] == "increase" else -1.0
    if name == "adaptive":
        row[T_ETA_PLUS] = values["eta_plus"]
        row[T_ETA_MINUS] = values["eta_minus"]
    return row


def learner_for(name: str, candidates: Sequence[dict], interpretation: Interpretation | None = None):
    """One learner with a row per candidate of family ``name`` (each checked), under ``interpretation``."""
    fam = family(name)
    candidates = [fam.check(c) for c in candidates]
    if not candidates:
        raise ValueError("no candidates")
    interp = Interpretation() if interpretation is None else interpretation
    if name != "paper":
        return FamilyLearner(name, np.array([_theta(name, c) for c in candidates]))
    angle, stiffness, readings = [], [], []
    for c in candidates:
        a, s = paper_rule_sets(c)
        angle.append((a or _STILL).as_array())
        stiffness.append((s or _STILL).as_array())
        both = c["adapt"] == "both"
        joint = JointUpdate.ALTERNATING if both and c["joint_update"] == "alternating" else JointUpdate.SIMULTANEOUS
        readings.append(interp.replace(joint_update=joint))
    return RulePairs(np.array(angle), np.array(stiffness), True, True, readings=readings)
