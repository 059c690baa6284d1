"""One lifetime of up to 100 episodes with the learning rules applied (§2.1–2.2).

The public, validating wrapper around :func:`slipadapt.kernels.learning.lifetime`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .errors import InputError
from .interpretation import Interpretation
from .kernels.layout import (
    E_ALPHA,
    E_DELTA,
    E_DISTANCE,
    E_STABLE,
    E_STIFFNESS,
    L_ALPHA,
    L_DISTANCE,
    L_EPISODES,
    L_STIFFNESS,
    N_LIFE,
    N_LOG,
    N_OUT,
    N_RULE,
)
from .kernels.learning import lifetime as _lifetime
from .kernels.learning import new_cache
from .params import SLIPParams, check_alpha, check_stiffness
from .rules import RuleSet
from .status import LifetimeEnd


def as_rule(rule: RuleSet | str | None) -> RuleSet | None:
    """Accept a :class:`RuleSet`, its text form, or None (no adaptation of that parameter)."""
    if rule is None or isinstance(rule, RuleSet):
        return rule
    return RuleSet.parse(rule)


def rule_arrays(angle_rule: RuleSet | None, stiffness_rule: RuleSet | None) -> tuple[np.ndarray, np.ndarray]:
    """Kernel arrays of one rule pair; a missing rule becomes zeros (never read)."""
    zero = np.zeros(N_RULE)
    return (angle_rule.as_array() if angle_rule else zero,
            stiffness_rule.as_array() if stiffness_rule else zero)


@dataclass(frozen=True)
class LifetimeResult:
    """Outcome of one lifetime.

    Attributes
    ----------
    alpha0, stiffness0 : float
        Start attack angle (°) and stiffness (N/m).
    end : LifetimeEnd
    episodes : int
        Episodes run.
    alpha, stiffness : float
        Parameters at the end (°, N/m); for an unsuitable lifetime, the out-of-range values.
    log : numpy.ndarray, shape (episodes, 5)
        Per episode: α (°), k (N/m), D (m), ΔD (m; NaN where undefined), stable (0/1).
    angle_rule, stiffness_rule : RuleSet or None
    interpretation : Interpretation
    """

    alpha0: float
    stiffness0: float
    end: LifetimeEnd
    episodes: int
    alpha: float
    stiffness: float
    distance: float
    log: np.ndarray = field(repr=False)
    angle_rule: RuleSet | None
    stiffness_rule: RuleSet | None
    interpretation: Interpretation = field(repr=False)

    @property
    def success(self) -> bool:
        """True if the lifetime reached stable locomotion."""
        return self.end is LifetimeEnd.SUCCESS

    def summary(self) -> dict:
        """JSON-ready form with stable keys."""
        return {
            "alpha0": self.alpha0, "stiffness0": self.stiffness0,
            "angle_rule": str(self.angle_rule) if self.angle_rule else None,
            "stiffness_rule": str(self.stiffness_rule) if self.stiffness_rule else None,
            "outcome": self.end.label, "success": self.success, "episodes": self.episodes,
            "alpha": self.alpha, "stiffness": self.stiffness,
            "episode_log": [
                {"episode": i + 1, "alpha_deg": row[E_ALPHA], "stiffness": row[E_STIFFNESS],
                 "distance": row[E_DISTANCE],
                 "delta_distance": None if np.isnan(row[E_DELTA]) else row[E_DELTA],
                 "stable": bool(row[E_STABLE])}
                for i, row in enumerate(self.log)
            ],
            "interpretation": self.interpretation.to_dict(),
        }


def run_lifetime(alpha_deg: float, stiffness: float, angle_rule: RuleSet | str | None = None,
                 stiffness_rule: RuleSet | str | None = None,
                 interpretation: Interpretation | None = None,
                 params: SLIPParams | None = None) -> LifetimeResult:
    """Run one lifetime from (α in degrees, k in N/m), adapting α and/or k (§2.2, §3.2–3.4).

    With neither rule it is the non-learning SLIP of §3.1 repeated.
    """
    alpha_deg = check_alpha(alpha_deg)
    stiffness = check_stiffness(stiffness)
    angle_rule, stiffness_rule = as_rule(angle_rule), as_rule(stiffness_rule)
    interp = Interpretation() if interpretation is None else interpretation
    if not interp.alpha_min <= alpha_deg <= interp.alpha_max:
        raise InputError(f"start angle {alpha_deg}° lies outside the learning range "
                         f"[{interp.alpha_min}, {interp.alpha_max}]°")
    params = SLIPParams() if params is None else params
    ar, sr = rule_arrays(angle_rule, stiffness_rule)
    out = np.full(N_LIFE, np.nan)
    log = np.full((interp.max_episodes, N_LOG), np.nan)
    status = _lifetime(alpha_deg, stiffness, ar, sr, angle_rule is not None, stiffness_rule is not None,
                       interp.as_array(), params.as_array(), params.n_steps, -1, np.empty(N_OUT), out, log,
                       *new_cache(0))
    n = int(out[L_EPISODES])
    return LifetimeResult(
        alpha0=alpha_deg, stiffness0=stiffness, end=LifetimeEnd(int(status)), episodes=n,
        alpha=float(out[L_ALPHA]), stiffness=float(out[L_STIFFNESS]), distance=float(out[L_DISTANCE]),
        log=log[:n], angle_rule=angle_rule, stiffness_rule=stiffness_rule, interpretation=interp,
    )
