"""Do the paper's conclusions survive other integrators and readings? (issue 12; paper §2.1, §3)

Under each condition (:mod:`slipadapt.model.conditions`) and reading, the
core of the study is rerun: the baseline (§3.1), both 800-rule sweeps
(§3.2–3.3), the Fig. 7 pair and the 25 pairs of Table 3 (§3.4). Each
condition is summarised by the numbers the paper reports and by its claims,
marked held or failed (:func:`claims`); rank correlations compare all 800
rates of each parameter with those of the paper's own condition under the
same reading. The sweeps are resumable, so the study is too.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ..model import paper
from ..model.conditions import CONDITIONS, READINGS, Condition
from ..model.grid import Grid
from ..model.integrators import EXACT
from ..model.params import SLIPParams
from ..results.baseline import save_baseline
from ..results.combine import CombineResult, save_combinations
from ..results.lock import locked
from ..results.provenance import provenance
from ..results.robustness import condition_dir, save_condition, save_robustness
from ..results.study_dir import BASELINE_DIR, COMBINE_DIR, SWEEP_DIRS
from ..results.sweep import SweepResult
from ..simulation.engine import FirstEpisodes
from .combine import combine_from_sweeps
from .sweep import run_sweep

CLAIMS = {
    "every_angle_rule_beats_baseline": "every one of the 800 angle rule sets beats the baseline (§3.2)",
    "every_stiffness_rule_beats_baseline": "every one of the 800 stiffness rule sets beats the baseline (§3.3)",
    "top5_angle_share_first_three": "the top 5 angle rule sets share their first three rules (Table 1)",
    "top5_stiffness_share_first_three": "the top 5 stiffness rule sets share their first three rules (Table 2)",
    "angle_beats_both_beats_stiffness": "adapting the angle beats adapting both, which beats adapting the "
                                        "stiffness (§3.4)",
    "best_pairs_use_best_angle_rule": "the 5 best of the 25 top-5 pairs all use the best angle rule set "
                                      "(Table 3)",
}
"""The paper's claims each condition is checked against, by key."""

CONVERGENCE_DT = (0.001, 0.0005, 0.00025, 0.0001)
"""Euler steps (s) whose baseline maps are compared with the continuous-time (``exact``) one."""


def _first_three(rule) -> tuple[bool, bool, bool]:
    return (rule.increase, rule.increase_fixed, rule.decrease_fixed)


def claims(baseline_rate: float, angle: SweepResult, stiffness: SweepResult, comb: CombineResult) -> dict:
    """Each claim of :data:`CLAIMS` for one condition: True (held) or False (failed).

    "Adapting both" is the best of the 25 pairs of this condition's own top fives
    (the paper's procedure, §3.4), and so is Table 3's ranking.
    """
    ours = sorted((c for c in comb.combinations if c.source == "ours"),
                  key=lambda c: (-c.successes, c.angle_rank, c.stiffness_rank))
    best_both = ours[0].success_rate
    return {
        "every_angle_rule_beats_baseline": bool((angle.success_rates > baseline_rate).all()),
        "every_stiffness_rule_beats_baseline": bool((stiffness.success_rates > baseline_rate).all()),
        "top5_angle_share_first_three": len({_first_three(r) for r, _ in angle.top(5)}) == 1,
        "top5_stiffness_share_first_three": len({_first_three(r) for r, _ in stiffness.top(5)}) == 1,
        "angle_beats_both_beats_stiffness": bool(angle.success_rates.max() > best_both
                                                 > stiffness.success_rates.max()),
        "best_pairs_use_best_angle_rule": all(c.angle_rank == 1 for c in ours[:5]),
    }


def rank_correlations(rates: np.ndarray, reference: np.ndarray | None) -> dict:
    """Spearman's ρ and Kendall's τ of ``rates`` against ``reference`` (None if there is none, or if either is
    constant)."""
    from scipy import stats

    if reference is None or np.ptp(rates) == 0 or np.ptp(reference) == 0:
        return {"spearman": None, "kendall": None}
    return {"spearman": float(stats.spearmanr(rates, reference).statistic),
            "kendall": float(stats.kendalltau(rates, reference).statistic)}


def summarise(condition: Condition, reading: str, first: FirstEpisodes, angle: SweepResult,
              stiffness: SweepResult, comb: CombineResult, reference: dict | None) -> dict:
    """The numbers and claims of one condition (``condition.json``); ``reference`` holds the paper
    condition's 800 rates per parameter (``{"angle": …, "stiffness": …}``), or None."""
    base = first.baseline()

    def top(sweep):
        return [{"rule": str(r), "success_rate": v} for r, v in sweep.top(5)]

    def published(sweep, table):
        return [{"rule": str(r), "paper": v, "success_rate": float(sweep.success_rates[sweep.rules.index(r)])}
                for r, v in table]

    corr = {p: rank_correlations(s.success_rates, None if reference is None else reference[p])
            for p, s in (("angle", angle), ("stiffness", stiffness))}
    fig7 = comb.best_pair("paper")
    table3 = sorted((c for c in comb.combinations if c.source == "paper"),
                    key=lambda c: (-c.successes, c.angle_rank, c.stiffness_rank))
    return {
        "name": condition.name, "reading": reading, "integrator": condition.integrator, "dt": condition.dt,
        "noise": condition.noise(), "seeds": None,
        "baseline_stable": base.stable_count, "baseline_rate": base.success_rate, "starts": first.grid.size,
        "top_angle": top(angle), "top_stiffness": top(stiffness),
        "table1": published(angle, paper.TABLE1), "table2": published(stiffness, paper.TABLE2),
        "fig7_success_rate": fig7.success_rate,
        "table3": [{"angle_rank": c.angle_rank, "stiffness_rank": c.stiffness_rank, "success_rate": c.success_rate}
                   for c in table3[:5]],
        "spearman_angle": corr["angle"]["spearman"], "kendall_angle": corr["angle"]["kendall"],
        "spearman_stiffness": corr["stiffness"]["spearman"], "kendall_stiffness": corr["stiffness"]["kendall"],
        "claims": claims(base.success_rate, angle, stiffness, comb),
    }


def run_condition(condition: Condition, reading: str, out_dir: Path, grid: Grid | None = None,
                  reference: dict | None = None, progress: bool = False) -> tuple[dict, dict]:
    """Run (or resume) one condition under one reading into ``out_dir/READING/CONDITION``.

    Returns its summary and its 800 rates per parameter (the reference for the
    other conditions when this is the paper's, which is compared with itself).
    """
    grid = Grid() if grid is None else grid
    interp = READINGS[reading]
    params = condition.params()
    where = condition_dir(out_dir, reading, condition.name)
    first = FirstEpisodes.run(grid, params, condition.integrator)
    with locked(where):
        sweeps = {p: run_sweep(p, where / d, interp, params, grid, progress=progress,
                               integrator=condition.integrator, first=first) for p, d in SWEEP_DIRS.items()}
        comb = combine_from_sweeps(sweeps["angle"], sweeps["stiffness"], first)
        save_combinations(comb, where / COMBINE_DIR)
        save_baseline(first.baseline(), where / BASELINE_DIR)
        rates = {p: s.success_rates for p, s in sweeps.items()}
        if reference is None and condition.name == "paper":
            reference = rates
        summary = summarise(condition, reading, first, sweeps["angle"], sweeps["stiffness"], comb, reference)
        save_condition(summary, where)
    return summary, rates


def baseline_convergence(grid: Grid | None = None, dts: tuple[float, ...] = CONVERGENCE_DT) -> list[dict]:
    """Cells of the Euler baseline map (§3.1) that differ from the continuous-time map, for each Δt (s)."""
    grid = Grid() if grid is None else grid
    exact = FirstEpisodes.run(grid, SLIPParams(), EXACT).stable
    rows = []
    for dt in dts:
        euler = FirstEpisodes.run(grid, SLIPParams(dt=dt), "euler").stable
        rows.append({"dt": dt, "stable": int(euler.sum()), "exact_stable": int(exact.sum()),
                     "differing_cells": int((euler != exact).sum())})
    return rows


def verdict(summaries: list[dict]) -> dict:
    """Which claims hold under every condition and reading run, which do not (and where), and the spread of
    the headline numbers, in plain words and as data.

    A claim that fails under the paper's own condition (Euler, 1 ms) is a gap of the reproduction under that
    reading, not of robustness; the verdict says which is which.
    """
    held, failed = [], {}
    for key, text in CLAIMS.items():
        where = [f"{s['name']} ({s['reading']})" for s in summaries if not s["claims"][key]]
        (failed.__setitem__(text, where) if where else held.append(text))
    fig7 = [s["fig7_success_rate"] for s in summaries]
    base = [s["baseline_stable"] for s in summaries]
    rho = [v for s in summaries for v in (s["spearman_angle"], s["spearman_stiffness"])
           if v is not None and s["name"] != "paper"]
    everywhere = len(summaries)
    words = []
    if held:
        words.append("Held under every condition and reading run: " + "; ".join(held) + ".")
    runs_of = {r: [f"{s['name']} ({r})" for s in summaries if s["reading"] == r]
               for r in dict.fromkeys(s["reading"] for s in summaries)}
    for text, where in failed.items():
        whole = [r for r, runs in runs_of.items() if set(runs) <= set(where)]
        rest = [w for w in where if not any(w in runs_of[r] for r in whole)]
        at_paper = [w for w in rest if w.startswith("paper (")]
        if len(where) == everywhere:
            words.append(f"Failed under every condition and reading, the paper's own included: {text}.")
            continue
        parts = [f"under every condition of the {r} reading, the paper's own included" for r in whole]
        if at_paper:
            parts.append(f"under the paper's own condition ({', '.join(at_paper)})")
        others = [w for w in rest if w not in at_paper]
        if others:
            parts.append(f"{'and ' if parts else ''}under {', '.join(others)}"
                         + ("" if at_paper or whole else ", though it holds under the paper's condition"))
        words.append(f"Failed {'; '.join(parts)}: {text}.")
    flipped = [w for where in failed.values() for w in where
               if not any(f"paper ({w.rsplit('(', 1)[1]}" == x for x in where)]
    if failed and not flipped and len(runs_of) and any(len(r) > 1 for r in runs_of.values()):
        words.append("No claim that holds under the paper's own condition fails under another one: every "
                     "failure above is already there at Euler, 1 ms.")
    words.append(f"The Fig. 7 pair succeeds from {min(fig7):.2f}% to {max(fig7):.2f}% of the starts "
                 f"(paper: {paper.FIG7_RATE}%); the baseline holds {min(base)} to {max(base)} stable starts "
                 f"(paper: {paper.BASELINE_STABLE}).")
    if rho:
        words.append(f"Against the paper's condition under the same reading, the 800 rates of each parameter keep "
                     f"their order with Spearman's ρ ≥ {min(rho):.3f}.")
    return {"held": held, "failed": failed, "flipped": flipped, "fig7_range": [min(fig7), max(fig7)],
            "baseline_range": [min(base), max(base)], "min_spearman": min(rho) if rho else None,
            "text": " ".join(words)}


def run_robustness(out_dir: Path, conditions: list[Condition] | None = None, readings: list[str] | None = None,
                   grid: Grid | None = None, progress: bool = False, convergence: bool = True) -> dict:
    """Run (or resume) every condition under every reading into ``out_dir``; returns ``robustness.json``.

    The paper's condition runs first under each reading, since the others'
    rank correlations compare with it; it is run (or reused) even when not
    asked for, but reported only if asked for.
    """
    from tqdm import tqdm

    grid = Grid() if grid is None else grid
    conditions = [c for c in CONDITIONS.values() if not c.noisy] if conditions is None else list(conditions)
    readings = list(READINGS) if readings is None else list(readings)
    out_dir = Path(out_dir)
    t0 = time.perf_counter()
    summaries, seconds = [], {}
    with locked(out_dir):
        steps = [(r, c) for r in readings for c in [CONDITIONS["paper"]] + [c for c in conditions
                                                                              if c.name != "paper"]]
        reference = {}
        for reading, cond in tqdm(steps, desc="robustness", unit="condition", disable=None if progress else True):
            t = time.perf_counter()
            summary, rates = run_condition(cond, reading, out_dir, grid, reference.get(reading), progress)
            seconds[f"{reading}/{cond.name}"] = time.perf_counter() - t
            if cond.name == "paper":
                reference[reading] = rates
                if cond not in conditions:
                    continue
            summaries.append(summary)
        result = {"conditions": summaries, "verdict": verdict(summaries), "seconds": seconds,
                  "convergence": baseline_convergence(grid) if convergence else None,
                  "metadata": provenance(grid=grid, readings=readings,
                                         conditions=[c.to_dict() for c in conditions])}
        result["seconds"]["total"] = time.perf_counter() - t0
        save_robustness(result, out_dir)
    return result
