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


def paper_values(angle: str | None, stiffness: str | None) -> dict:
    """The ``paper``-family candidate of the paper's angle and/or stiffness rule set (text; None: not adapted)."""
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
    "paper-table1": {"family": "paper", "values": paper_values(TABLE1_BEST, None),
                     "source": "Table 1's best angle rule set (78.93% in the paper)"},
    "paper-table2": {"family": "paper", "values": paper_values(None, TABLE2_BEST),
                     "source": "Table 2's best stiffness rule set (51.0% in the paper)"},
    "paper-fig7": {"family": "paper", "values": paper_values(TABLE1_BEST, TABLE2_BEST),
                   "source": "Fig. 7: the two best rule sets together (75.56% in the paper)"},
    "search-best": {"family": "paper", "values": paper_values(*SEARCH_BEST),
                    "source": "the best pair of the 640,000-pair search (94.94% on the grid, default reading)"},
    "best-paper": {
        "family": "paper",
        "values": {
            "adapt": "both",
            "angle_r1": "Decrease",
            "angle_r2": "Fixed",
            "angle_r3": "Unfixed",
            "angle_r4": 0.04003590911222228,
            "angle_r5": 0.052603226189206126,
            "joint_update": "simultaneous",
            "stiffness_r1": "Increase",
            "stiffness_r2": "Fixed",
            "stiffness_r3": "Fixed",
            "stiffness_r4": 0.10351070231031408,
            "stiffness_r5": 0.00274326289079469,
        },
        "source": "slipadapt learners, 2026-12-17 (5 seeds × 200 candidates): paper/cmaes seed 4, "
                  "97.19% on the training grid",
        "rates": {
            "euler": {"training": 97.1875, "midpoints": 99.34253780407627, "random": 98.7,
                       "held_out": 98.87701503350843},
            "exact": {"training": 97.1875, "midpoints": 99.27679158448389, "random": 98.625,
                       "held_out": 98.80456439050897},
        },
    },
    "best-direction": {
        "family": "direction",
        "values": {
            "first_alpha": "decrease",
            "first_stiffness": "increase",
            "step_alpha": 1.7254670035066415,
            "step_stiffness": 232.15726444144798,
        },
        "source": "slipadapt learners, 2026-12-17 (5 seeds × 200 candidates): direction/cmaes seed 0, "
                  "78.44% on the training grid",
        "rates": {
            "euler": {"training": 78.4375, "midpoints": 78.10650887573965, "random": 80.225,
                       "held_out": 79.6413693171527},
            "exact": {"training": 79.5, "midpoints": 79.75016436554898, "random": 81.375,
                       "held_out": 80.92736823039304},
        },
    },
    "best-adaptive": {
        "family": "adaptive",
        "values": {
            "eta_minus": 0.8303313813240892,
            "eta_plus": 1.4240459800214633,
            "first_alpha": "decrease",
            "first_stiffness": "increase",
            "step_alpha": 0.8525729017848781,
            "step_stiffness": 202.67571177228282,
        },
        "source": "slipadapt learners, 2026-12-17 (5 seeds × 200 candidates): adaptive/tpe seed 2, "
                  "92.62% on the training grid",
        "rates": {
            "euler": {"training": 92.625, "midpoints": 95.20052596975674, "random": 94.65,
                       "held_out": 94.80166636478899},
            "exact": {"training": 93.0625, "midpoints": 94.93754109138725, "random": 95.275,
                       "held_out": 95.18203224053613},
        },
    },
    "best-fall": {
        "family": "fall",
        "values": {
            "backward_alpha": 4.268348659809238,
            "backward_stiffness": -844.8159406583145,
            "forward_alpha": -0.3580430590366781,
            "forward_stiffness": 8070.154051338868,
            "gamma": 0.979059395276944,
        },
        "source": "slipadapt learners, 2026-12-17 (5 seeds × 200 candidates): fall/random seed 4, "
                  "99.25% on the training grid",
        "rates": {
            "euler": {"training": 99.25, "midpoints": 100.0, "random": 99.85,
                       "held_out": 99.89132403550082},
            "exact": {"training": 99.25, "midpoints": 100.0, "random": 99.85,
                       "held_out": 99.89132403550082},
        },
    },
}
"""Every preset: its family, its parameter values and where it comes from. The ``best-FAMILY`` presets also
hold the success rates (%) they scored in the campaign, on the training grid and the held-out starts under
each integrator; ``tests/test_cli_learners.py`` reruns every one."""


def preset(name: str) -> tuple[str, dict]:
    """(family name, checked values) of preset ``name``, or :class:`InputError` naming the presets."""
    if not isinstance(name, str) or name not in PRESETS:
        raise InputError(f"preset must be one of {', '.join(PRESETS)}, got {limits.shown(name)}")
    entry = PRESETS[name]
    return entry["family"], family(entry["family"]).check(entry["values"])
