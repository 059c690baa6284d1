"""Every number the paper publishes, in one place, with where it comes from.

These are the targets the reproduction report and ``slipadapt calibrate``
compare against. Nothing in the simulation reads them.
"""

from __future__ import annotations

from .rules import RuleSet

BASELINE_STABLE = 60
"""§3.1: "The success rate for the non-learning SLIP model was 3.75% (60 out 1600 parameter pairs were stable)"."""
BASELINE_TOTAL = 1600
BASELINE_RATE = 3.75

TABLE1: tuple[tuple[RuleSet, float], ...] = tuple((RuleSet.parse(r), v) for r, v in (
    ("Increase, Unfixed, Fixed, 0.67, 0.23", 78.93),
    ("Increase, Unfixed, Fixed, 0.78, 0.23", 73.91),
    ("Increase, Unfixed, Fixed, 0.45, 0.12", 71.12),
    ("Increase, Unfixed, Fixed, 0.34, 0.12", 71.12),
    ("Increase, Unfixed, Fixed, 0.56, 0.12", 69.31),
))
"""Table 1: top 5 angle rule sets and their success rates (%)."""

TABLE2: tuple[tuple[RuleSet, float], ...] = tuple((RuleSet.parse(r), v) for r, v in (
    ("Increase, Fixed, Fixed, 0.89, 1.00", 51.0),
    ("Increase, Fixed, Fixed, 0.78, 0.89", 50.5),
    ("Increase, Fixed, Fixed, 0.56, 0.67", 49.9),
    ("Increase, Fixed, Fixed, 0.45, 0.56", 49.3),
    ("Increase, Fixed, Fixed, 0.67, 0.78", 49.3),
))
"""Table 2: top 5 stiffness rule sets and their success rates (%)."""

FIG7_RATE = 75.56
"""§3.4, Fig. 7: best angle rule set (Table 1) with best stiffness rule set (Table 2).

The text writes the angle rule as "[Increase, Unfixed, Unfixed, 0.67, 0.23]"
in one place, but Fig. 7's caption and Table 1 give "Increase, Unfixed,
Fixed"; we use the latter.
"""

TABLE3: tuple[tuple[int, int, float], ...] = (
    (1, 4, 76.31),
    (1, 3, 76.31),
    (1, 2, 76.25),
    (1, 5, 75.81),
    (1, 1, 75.56),
)
"""Table 3: (angle rule rank in Table 1, stiffness rule rank in Table 2, success rate %)
for the top 5 of the 25 combinations of the two top-5 lists."""

TABLE4_NOTE = ("Figs. 4 and 6 refer to a 'Table 4' for the best rule sets; the paper has no Table 4 "
               "(Tables 1 and 2 hold them).")

CLAIMS: tuple[str, ...] = (
    "every one of the 800 angle rule sets beats the 3.75% baseline (§3.2)",
    "every one of the 800 stiffness rule sets beats the baseline (§3.3)",
    "the top 5 angle rule sets are all Increase, Unfixed, Fixed (Table 1)",
    "the top 5 stiffness rule sets are all Increase, Fixed, Fixed (Table 2)",
    "starting right of the J the best angle rule zig-zags away from the stable region (Fig. 5B)",
)


def attainable(rate_percent: float, decimals: int = 2, total: int = BASELINE_TOTAL) -> bool:
    """Whether a rate printed with ``decimals`` decimals can be 100·k/total for an integer k.

    78.93% and 73.91% (Table 1) cannot: no count out of 1600 rounds to them.
    """
    k = round(rate_percent * total / 100.0)
    return any(round(100.0 * j / total, decimals) == round(rate_percent, decimals)
               for j in (k - 1, k, k + 1))
