"""Named learners shipped with the package (``--preset NAME``, issue 14).

Each preset is one candidate of a rule family (:mod:`slipadapt.model.families`):

* the paper's own learners, written in the ``paper`` family: Table 1's best
  angle rule set, Table 2's best stiffness rule set, their pair (Fig. 7),
  and the best pair of the 640,000-pair search (``docs/decisions.md``);
* ``best-FAMILY``: the best learner of each family found by
  ``slipadapt learners`` (the optimisation campaign: ``docs/learners.md``),
  with the run that found it.
"""

from __future__ import annotations

from ..errors import InputError
from . import limits
from .families import family
from .rules import RuleSet


def _paper(angle: str | None, stiffness: str | None) -> dict:
    values = {"joint_update": "simultaneous", "adapt": "both" if angle and stiffness else
              ("angle" if angle else "stiffness")}
    # a parameter that is not adapted copies the other's rule set, which is never read
    for prefix, text in (("angle", angle or stiffness), ("stiffness", stiffness or angle)):
        rule = RuleSet.parse(text)
        values.update({f"{prefix}_r1": "Increase" if rule.increase else "Decrease",
                       f"{prefix}_r2": "Fixed" if rule.increase_fixed else "Unfixed",
                       f"{prefix}_r3": "Fixed" if rule.decrease_fixed else "Unfixed",
                       f"{prefix}_r4": rule.r4, f"{prefix}_r5": rule.r5})
    return values


TABLE1_BEST = "Increase, Unfixed, Fixed, 0.67, 0.23"
TABLE2_BEST = "Increase, Fixed, Fixed, 0.89, 1.00"
SEARCH_BEST = ("Increase, Unfixed, Unfixed, 0.12, 0.01", "Increase, Unfixed, Fixed, 1.00, 0.01")
"""The best pair of the 640,000-pair search under the default reading (94.94% on the grid); the angle
rule set's R5 is never read."""

PRESETS: dict[str, dict] = {
    "paper-table1": {"family": "paper", "values": _paper(TABLE1_BEST, None),
                     "source": "Table 1's best angle rule set (78.93% in the paper)"},
    "paper-table2": {"family": "paper", "values": _paper(None, TABLE2_BEST),
                     "source": "Table 2's best stiffness rule set (51.0% in the paper)"},
    "paper-fig7": {"family": "paper", "values": _paper(TABLE1_BEST, TABLE2_BEST),
                   "source": "Fig. 7: the two best rule sets together (75.56% in the paper)"},
    "search-best": {"family": "paper", "values": _paper(*SEARCH_BEST),
                    "source": "the best pair of the 640,000-pair search (94.94% on the grid, default reading)"},
}
"""Every preset: its family, its parameter values and where it comes from."""


def preset(name: str) -> tuple[str, dict]:
    """(family name, checked values) of preset ``name``, or :class:`InputError` naming the presets."""
    if not isinstance(name, str) or name not in PRESETS:
        raise InputError(f"preset must be one of {', '.join(PRESETS)}, got {limits.shown(name)}")
    entry = PRESETS[name]
    return entry["family"], family(entry["family"]).check(entry["values"])
