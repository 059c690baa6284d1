"""Every reading of the paper's open choices, scored on its published rule sets (issue 12; §2.2–3.4).

:func:`~slipadapt.experiments.calibrate.candidates` picks 32 readings by
changing a few options at a time. The space is small enough to cover whole:
:func:`all_readings` is the full factorial of the :class:`Interpretation`
options (9 choices, 1,920 readings; the numbers the paper prints, 10^4 for
stiffness amounts, 100 episodes and 20°–90°, stay fixed). Each reading is
scored on what the paper publishes about its 16 rule sets and pairs, which
needs only their lifetimes from the 1600 starts, not whole sweeps:

* the numbers: the rates of Table 1's 5 angle rule sets, Table 2's 5
  stiffness rule sets and Table 3's 5 pairs (Fig. 7's is its last), as the
  mean absolute gap in points (:func:`~slipadapt.experiments.calibrate.gaps`);
* the claims of the text that those lifetimes can check (:data:`SMALL_CLAIMS`).

All readings that share a meaning of D run in one kernel call per kind of
learner, each rule pair under its own reading
(:class:`~slipadapt.simulation.engine.RulePairs` ``readings``), so the
episode memo serves every reading from a start. The best readings then get
both 800-rule sweeps (:func:`sweep_claims`), which check the claims that need
them.
"""

from __future__ import annotations

import itertools
import time
from dataclasses import fields

import numpy as np

from ..model import paper
from ..model.grid import Grid
from ..model.integrators import DEFAULT_INTEGRATOR, EULER
from ..model.interpretation import DEFAULT, PAPER_LITERAL, Distance, Interpretation
from ..model.params import SLIPParams
from ..model.rules import RuleSet, all_rule_sets, rules_array
from ..model.status import LifetimeEnd
from ..simulation.engine import FirstEpisodes, RulePairs, matching_first, run_lifetimes
from .calibrate import gaps, zigzags_away

CHOICES: tuple[str, ...] = tuple(f.name for f in fields(Interpretation) if f.name not in
                                 ("stiffness_factor", "max_episodes", "alpha_min", "alpha_max"))
"""The open choices the factorial varies: every enumerated option of :class:`Interpretation`."""

SMALL_CLAIMS = {
    "zigzag_right": "Fig. 5B: from a start right of the J the best angle rule set zig-zags away (§3.2)",
    "oscillation_unique_to_top": "only the best angle rule set oscillates without settling (§3.2: 'unique to "
                                 "the top rule set')",
    "angle_beats_both_beats_stiffness": "the best of Table 1's rates > the best of Table 3's pairs > the best of "
                                        "Table 2's (§3.4)",
}
"""The text's claims each reading is checked against from its 16 rule sets' lifetimes, by key."""

SWEEP_CLAIMS = {
    "every_angle_rule_beats_baseline": "every angle rule set beats the baseline (§3.2, Fig. 4A)",
    "every_stiffness_rule_beats_baseline": "every stiffness rule set beats the baseline (§3.3)",
    "top5_angle_share_first_three": "the top 5 angle rule sets share their first three rules (Table 1)",
    "top5_stiffness_share_first_three": "the top 5 stiffness rule sets share their first three rules (Table 2)",
    "paper_best_angle_is_ours": "Table 1's best angle rule set is the sweep's best",
    "paper_best_stiffness_is_ours": "Table 2's best stiffness rule set is the sweep's best",
    "redundant_columns_alike": "Figs. 4A and 6A: R5 is redundant (changes no rate) in columns 1, 4, 6 and 8 and "
                               "only there",
    "best_pairs_use_best_angle_rule": "the 5 best of the 25 pairs of the sweeps' top fives all use the best angle "
                                      "rule set (Table 3)",
}
"""The claims each of the best readings is checked against with both sweeps, by key."""

BATCH_READINGS = 128
"""Readings per kernel call (Table 3's 5 pairs under 128 readings from 1600 starts: a million lifetimes,
about 40 MB of results); readings in a call share each start's episode memo."""

OSCILLATION_SHARE = 0.2
"""``oscillation_unique_to_top``: each of Table 1's ranks 2–5 may have at most this share of rank 1's
lifetimes that run out of episodes inside the range (the oscillation of §3.2 neither settles nor leaves)."""
OSCILLATION_MIN = 5
"""… and rank 1 must have at least this many of them."""


def all_readings() -> list[Interpretation]:
    """The full factorial of the open choices (:data:`CHOICES`), every other field as the literal reading's."""
    options = [list(type(getattr(PAPER_LITERAL, c))) for c in CHOICES]
    return [PAPER_LITERAL.replace(**dict(zip(CHOICES, combo))) for combo in itertools.product(*options)]


def _rates(end: np.ndarray) -> np.ndarray:
    return 100.0 * (end == int(LifetimeEnd.SUCCESS)).mean(axis=1)


def relevant_choices(angle_rules: list[RuleSet] | None, stiffness_rules: list[RuleSet] | None) -> set[str]:
    """The choices of :data:`CHOICES` that can change a lifetime of these rule sets (None: that parameter is not
    adapted), read off the learning step (:func:`slipadapt.kernels.learning.after_episode`):

    * ``joint_update`` only when both parameters adapt;
    * ``angle_unit`` only when the angle adapts;
    * ``unfixed_scaling`` only when a stiffness rule set has an Unfixed amount;
    * ``eq1_denominator`` only when some rule set has an Unfixed amount (Eq. 1);
    * ``amount_pairing`` only when some rule set is a Decrease with a Fixed amount (for an Increase, an
      improvement is an increase, so both pairings give R4 after it).

    Readings that differ only in the others are the same learning problem for these rule sets; the
    factorial runs each problem once (``tests/test_factorial.py`` checks the equivalence).
    """
    adapted = [*(angle_rules or ()), *(stiffness_rules or ())]
    keep = {"first_delta", "zero_delta", "success", "distance"}
    if angle_rules and stiffness_rules:
        keep.add("joint_update")
    if angle_rules:
        keep.add("angle_unit")
    if any(not (r.increase_fixed and r.decrease_fixed) for r in stiffness_rules or ()):
        keep.add("unfixed_scaling")
    if any(not (r.increase_fixed and r.decrease_fixed) for r in adapted):
        keep.add("eq1_denominator")
    if any(not r.increase and (r.increase_fixed or r.decrease_fixed) for r in adapted):
        keep.add("amount_pairing")
    return keep


def canonical(reading: Interpretation, relevant: set[str]) -> Interpretation:
    """``reading`` with every choice outside ``relevant`` set to the literal reading's."""
    return reading.replace(**{c: getattr(PAPER_LITERAL, c) for c in CHOICES if c not in relevant})


def _batch(kind: str, readings: list[Interpretation], rules_a, rules_s, first):
    """Run one kind of learner (``angle``, ``stiffness`` or ``pairs``) under every reading (all with one
    meaning of D); ends shaped (readings, rows of the kind, starts)."""
    n = len(readings)
    per = rules_a.shape[0]
    learner = RulePairs(np.tile(rules_a, (n, 1)), np.tile(rules_s, (n, 1)), kind != "stiffness", kind != "angle",
                        readings=[r for r in readings for _ in range(per)])
    return run_lifetimes(learner, first, readings[0]).end.reshape(n, per, -1)


def _ends(kind: str, readings: list[Interpretation], angle_rules, stiffness_rules, first, bar) -> dict:
    """Ends of every distinct learning problem of ``readings`` for one kind of learner, by canonical reading,
    in calls of at most :data:`BATCH_READINGS` readings that share a meaning of D."""
    relevant = relevant_choices(angle_rules, stiffness_rules)
    rows_a = rules_array(angle_rules) if angle_rules else np.zeros((len(stiffness_rules), 5))
    rows_s = rules_array(stiffness_rules) if stiffness_rules else np.zeros_like(rows_a)
    distinct = list(dict.fromkeys(canonical(r, relevant) for r in readings))
    out = {}
    for d in dict.fromkeys(r.distance for r in distinct):
        group = [r for r in distinct if r.distance == d]
        for i in range(0, len(group), BATCH_READINGS):
            part = group[i:i + BATCH_READINGS]
            out.update(zip(part, _batch(kind, part, rows_a, rows_s, first)))
            bar.update(len(part))
    return {r: out[canonical(r, relevant)] for r in readings}


def score_readings(readings: list[Interpretation] | None = None, params: SLIPParams | None = None,
                   grid: Grid | None = None, integrator: str = DEFAULT_INTEGRATOR,
                   first: FirstEpisodes | None = None, progress: bool = False) -> list[dict]:
    """Score every reading on the 15 published rule sets and pairs and Fig. 5B (module docstring); best first.

    Each row: ``interpretation``, ``label``, ``table1``, ``table2``, ``table3`` and ``fig7`` rates (%),
    ``errors`` (mean |gap| in points per group and ``all``), ``claims`` (:data:`SMALL_CLAIMS`: bool),
    ``claims_held`` and ``rank``. Ranked by claims held (most first), then by the mean gap over all 15
    numbers: a reading that contradicts the text is not preferred for a closer number.
    """
    from tqdm import tqdm

    readings = all_readings() if readings is None else list(readings)
    grid = Grid() if grid is None else grid
    first = matching_first(first, grid, params, integrator)
    if first.integrator != EULER:
        readings = [r for r in readings if r.distance is not Distance.PATH_LENGTH]
    t1 = [r for r, _ in paper.TABLE1]
    t2 = [r for r, _ in paper.TABLE2]
    t0 = time.perf_counter()
    kinds = {"angle": (t1, None), "stiffness": (None, t2),
             "pairs": ([t1[a - 1] for a, _, _ in paper.TABLE3], [t2[s - 1] for _, s, _ in paper.TABLE3])}
    total = sum(len({canonical(r, relevant_choices(*rules)) for r in readings}) for rules in kinds.values())
    bar = tqdm(total=total, desc="factorial", unit="problem", disable=None if progress else True)
    ends = {kind: _ends(kind, readings, *rules, first, bar) for kind, rules in kinds.items()}
    bar.close()
    angle_relevant = relevant_choices(t1, None)
    zigzag = {}
    rows = []
    for reading in readings:
        a_rates, s_rates = _rates(ends["angle"][reading]), _rates(ends["stiffness"][reading])
        table3 = _rates(ends["pairs"][reading]).tolist()
        exhausted = (ends["angle"][reading] == int(LifetimeEnd.EXHAUSTED)).sum(axis=1)
        key = canonical(reading, angle_relevant)
        if key not in zigzag:
            zigzag[key] = zigzags_away(key, first.params, integrator=first.integrator)
        claims = {
            "zigzag_right": zigzag[key],
            "oscillation_unique_to_top": bool(exhausted[0] >= OSCILLATION_MIN
                                              and (exhausted[1:] <= OSCILLATION_SHARE * exhausted[0]).all()),
            "angle_beats_both_beats_stiffness": bool(a_rates.max() > max(table3) > s_rates.max()),
        }
        rows.append({"interpretation": reading.to_dict(), "label": reading.label(),
                     "is_default": reading == DEFAULT, "is_literal": reading == PAPER_LITERAL,
                     "table1": a_rates.tolist(), "table2": s_rates.tolist(), "table3": table3,
                     "fig7": table3[-1], "exhausted_table1": exhausted.tolist(),
                     "errors": gaps(a_rates, s_rates, table3), "claims": claims,
                     "claims_held": sum(claims.values())})
    ranked = sorted(rows, key=lambda row: (-row["claims_held"], row["errors"]["all"]))
    for n, row in enumerate(ranked):
        row["rank"] = n + 1
    seconds = time.perf_counter() - t0
    for row in ranked:
        row["seconds"] = seconds / len(ranked)
    return ranked


CAPTION_COLUMNS = (0, 3, 5, 7)
"""Figs. 4A and 6A's "1st, 4th, 6th and 8th columns", 0-based in the order of
:func:`~slipadapt.model.rules.all_rule_sets`."""


def redundant_columns(rates) -> list[int]:
    """The columns (0-based; 100 rule sets each, by R4 then R5, as :func:`~slipadapt.model.rules.all_rule_sets`
    orders them) in which R5 changes no rate: for every R4, the 10 rule sets that differ only in R5 succeed
    equally often. The captions of Figs. 4A and 6A put "areas of similar success rates" there, "due to the
    redundancy of Rule A5"."""
    blocks = np.asarray(rates, dtype=np.float64).reshape(8, 10, 10)
    return [c for c in range(8) if (np.ptp(blocks[c], axis=1) == 0).all()]


def sweep_claims(reading: Interpretation, first: FirstEpisodes) -> dict:
    """Both 800-rule sweeps of ``reading`` in memory: the claims of :data:`SWEEP_CLAIMS` (bool) and the
    headline numbers (best rates, the baseline rate, how many rule sets beat it)."""
    rules = all_rule_sets()
    r = rules_array(rules)
    base = first.baseline().success_rate
    out, claims, tops = {}, {}, {}
    t0 = time.perf_counter()
    for name, published in (("angle", paper.TABLE1), ("stiffness", paper.TABLE2)):
        rates = _rates(run_lifetimes(RulePairs.one_parameter(name, r), first, reading).end)
        order = np.lexsort((np.arange(rates.size), -rates))
        top = [rules[i] for i in order[:5]]
        tops[name] = top
        claims[f"every_{name}_rule_beats_baseline"] = bool((rates > base).all())
        claims[f"top5_{name}_share_first_three"] = len({t.column for t in top}) == 1
        claims[f"paper_best_{name}_is_ours"] = top[0] == published[0][0]
        out[name] = {"best": str(top[0]), "best_rate": float(rates[order[0]]),
                     "beat_baseline": int((rates > base).sum()), "r5_redundant_columns": redundant_columns(rates),
                     "top": [{"rule": str(t), "success_rate": float(rates[i])} for t, i in zip(top, order[:5])]}
    claims["redundant_columns_alike"] = all(out[p]["r5_redundant_columns"] == list(CAPTION_COLUMNS)
                                            for p in ("angle", "stiffness"))
    ai, si = np.repeat(np.arange(5), 5), np.tile(np.arange(5), 5)
    pairs = _rates(run_lifetimes(RulePairs(rules_array(tops["angle"])[ai], rules_array(tops["stiffness"])[si],
                                           True, True), first, reading).end)
    best = np.lexsort((np.arange(25), -pairs))[:5]
    claims["best_pairs_use_best_angle_rule"] = bool((ai[best] == 0).all())
    out["pairs"] = {"best_rate": float(pairs.max()), "best_pairs": [[int(ai[i]) + 1, int(si[i]) + 1] for i in best]}
    return {"claims": claims, "sweeps": out, "baseline_rate": base, "seconds": time.perf_counter() - t0}


def run_factorial(params: SLIPParams | None = None, grid: Grid | None = None,
                  integrator: str = DEFAULT_INTEGRATOR, full: int = 10, progress: bool = False,
                  readings: list[Interpretation] | None = None) -> dict:
    """Score every reading (:func:`score_readings`), then run both sweeps for the ``full`` best.

    Returns ``{readings: [...], full: [{rank, label, interpretation, claims, sweeps}], held_under_all_full,
    best, default, summary}``: which claims (of both kinds) hold under every one of the ``full`` best
    readings, the best reading's gaps and whether it is the default.
    """
    from tqdm import tqdm

    grid = Grid() if grid is None else grid
    first = matching_first(None, grid, params, integrator)
    t0 = time.perf_counter()
    ranked = score_readings(readings, first.params, grid, first.integrator, first, progress)
    scored = time.perf_counter() - t0
    checked = []
    for row in tqdm(ranked[:full], desc="full sweeps", unit="reading", disable=None if progress and full else True):
        reading = Interpretation.from_dict(row["interpretation"])
        checked.append({"rank": row["rank"], "label": row["label"], "interpretation": row["interpretation"],
                        "errors": row["errors"], **sweep_claims(reading, first),
                        "small_claims": row["claims"]})
    keys = list(SMALL_CLAIMS) + list(SWEEP_CLAIMS)
    held_all = {k: all((c["small_claims"] | c["claims"])[k] for c in checked) for k in keys} if checked else {}
    default_row = next((row for row in ranked if row["is_default"]), None)
    best = ranked[0]
    return {"readings": ranked, "full": checked, "held_under_all_full": held_all, "best": best,
            "default": default_row, "n_readings": len(ranked), "choices": list(CHOICES),
            "claims_text": {"small": SMALL_CLAIMS, "sweep": SWEEP_CLAIMS},
            "seconds": {"score": scored, "full": time.perf_counter() - t0 - scored}}
