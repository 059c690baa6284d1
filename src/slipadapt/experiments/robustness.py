"""Do the paper's conclusions survive other integrators, noise and readings? (issue 12; paper §2.1, §3)

Under each condition (:mod:`slipadapt.model.conditions`) and reading, the
core of the study is rerun: the baseline (§3.1), both 800-rule sweeps
(§3.2–3.3), the Fig. 7 pair and the 25 pairs of Table 3 (§3.4). A noisy
condition runs once per seed (``READING/CONDITION/seed-N/``). Each run is
summarised by the numbers the paper reports and by its claims, marked held
or failed (:func:`claims`); rank correlations compare all 800 rates of each
parameter with those of the paper's own condition under the same reading. A
noisy condition's summary gives each number's mean over the seeds with a
95% interval (:func:`spread`), ranks rule sets by their mean rate, and marks
a claim held only if it held under every seed. The sweeps are resumable, so
the study is too; ``workers`` runs the runs in parallel processes, with the
same results.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ..model import limits, paper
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
                  reference: dict | None = None, progress: bool = False, seed: int | None = None) -> tuple[dict, dict]:
    """Run (or resume) one condition under one reading into ``out_dir/READING/CONDITION`` (with ``seed``, a
    noisy condition's seed, into ``…/CONDITION/seed-N``).

    Returns its summary and its 800 rates per parameter (the reference for the
    other conditions when this is the paper's, which is compared with itself).
    """
    grid = Grid() if grid is None else grid
    if condition.noisy and seed is None:
        raise ValueError("a noisy condition runs with a seed")
    interp = READINGS[reading]
    params = condition.params()
    where = condition_dir(out_dir, reading, condition.name, seed if condition.noisy else None)
    start_noise = condition.start_noise(seed) if condition.noisy else None
    sensing = condition.sensing(seed) if condition.noisy else None
    apex = None if start_noise is None else start_noise.draw(grid.size, params)
    first = FirstEpisodes.run(grid, params, condition.integrator, apex)
    with locked(where):
        sweeps = {p: run_sweep(p, where / d, interp, params, grid, progress=progress,
                               integrator=condition.integrator, first=first, sensing=sensing)
                  for p, d in SWEEP_DIRS.items()}
        comb = combine_from_sweeps(sweeps["angle"], sweeps["stiffness"], first, sensing)
        save_combinations(comb, where / COMBINE_DIR)
        save_baseline(first.baseline(), where / BASELINE_DIR)
        rates = {p: s.success_rates for p, s in sweeps.items()}
        if reference is None and condition.name == "paper":
            reference = rates
        summary = summarise(condition, reading, first, sweeps["angle"], sweeps["stiffness"], comb, reference)
        summary["seed"] = seed if condition.noisy else None
        save_condition(summary, where)
    return summary, rates


def spread(values) -> dict:
    """Mean of ``values`` (one per seed) with a 95% interval: Student's t interval of the mean (None for one
    value), and the smallest and largest value."""
    from scipy import stats

    v = np.asarray([x for x in values if x is not None], dtype=np.float64)
    if v.size == 0:
        return {"mean": None, "ci95": None, "min": None, "max": None, "n": 0}
    mean = float(v.mean())
    ci = None
    if v.size > 1:
        half = float(stats.t.ppf(0.975, v.size - 1) * v.std(ddof=1) / np.sqrt(v.size))
        ci = [mean - half, mean + half]
    return {"mean": mean, "ci95": ci, "min": float(v.min()), "max": float(v.max()), "n": int(v.size)}


SPREAD_KEYS = ("baseline_stable", "best_angle_rate", "best_stiffness_rate", "fig7_success_rate",
               "spearman_angle", "spearman_stiffness", "kendall_angle", "kendall_stiffness")
"""The numbers of a noisy condition whose spread over seeds is reported."""


def _headline(summary: dict, key: str):
    if key == "best_angle_rate":
        return summary["top_angle"][0]["success_rate"]
    if key == "best_stiffness_rate":
        return summary["top_stiffness"][0]["success_rate"]
    return summary[key]


def aggregate(condition: Condition, reading: str, runs: list[tuple[dict, dict]], reference: dict | None) -> dict:
    """One noisy condition's summary from its seeds' ``(summary, rates)``: the keys of :func:`summarise`
    with means over the seeds, plus ``spread`` (:func:`spread` of :data:`SPREAD_KEYS`), ``claims_seeds``
    (seeds under which each claim held) and ``per_seed``.

    Rule sets are ranked by their mean rate; a claim is held if it held under every seed.
    """
    from ..model.rules import all_rule_sets

    summaries = [s for s, _ in runs]
    rules = [str(r) for r in all_rule_sets()]
    index = {r: i for i, r in enumerate(rules)}
    mean_rates = {p: np.mean([r[p] for _, r in runs], axis=0) for p in ("angle", "stiffness")}
    per_rule = {p: np.array([r[p] for _, r in runs]) for p in ("angle", "stiffness")}

    def top(p):
        order = np.lexsort((np.arange(len(rules)), -mean_rates[p]))[:5]
        return [{"rule": rules[i], "success_rate": float(mean_rates[p][i]),
                 "ci95": spread(per_rule[p][:, i])["ci95"]} for i in order]

    def published(p, table):
        return [{"rule": str(r), "paper": v, "success_rate": float(mean_rates[p][index[str(r)]]),
                 "ci95": spread(per_rule[p][:, index[str(r)]])["ci95"]} for r, v in table]

    corr = {f"{kind}_{p}": float(np.mean([s[f"{kind}_{p}"] for s in summaries]))
            if all(s[f"{kind}_{p}"] is not None for s in summaries) else None
            for kind in ("spearman", "kendall") for p in ("angle", "stiffness")}
    claims_seeds = {k: sum(s["claims"][k] for s in summaries) for k in CLAIMS}
    first = summaries[0]
    return {
        "name": condition.name, "reading": reading, "integrator": condition.integrator, "dt": condition.dt,
        "noise": condition.noise(), "seeds": len(runs), "seed": None,
        "baseline_stable": float(np.mean([s["baseline_stable"] for s in summaries])),
        "baseline_rate": float(np.mean([s["baseline_rate"] for s in summaries])), "starts": first["starts"],
        "top_angle": top("angle"), "top_stiffness": top("stiffness"),
        "table1": published("angle", paper.TABLE1), "table2": published("stiffness", paper.TABLE2),
        "fig7_success_rate": float(np.mean([s["fig7_success_rate"] for s in summaries])),
        "table3": None, **corr,
        "claims": {k: n == len(runs) for k, n in claims_seeds.items()},
        "claims_seeds": claims_seeds,
        "mean_rates_spearman": {p: rank_correlations(mean_rates[p], None if reference is None else reference[p])
                                ["spearman"] for p in ("angle", "stiffness")},
        "spread": {k: spread([_headline(s, k) for s in summaries]) for k in SPREAD_KEYS},
        "per_seed": [{"seed": s["seed"], "baseline_stable": s["baseline_stable"],
                      "best_angle_rate": _headline(s, "best_angle_rate"),
                      "best_stiffness_rate": _headline(s, "best_stiffness_rate"),
                      "fig7_success_rate": s["fig7_success_rate"], "claims": s["claims"]} for s in summaries],
    }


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
    seeds_failed = {}  # (claim text, "name (reading)") of a noisy condition -> "n of N seeds" it failed under
    for key, text in CLAIMS.items():
        for s in summaries:
            if s.get("seeds") and not s["claims"][key]:
                n = s["seeds"] - s["claims_seeds"][key]
                seeds_failed[(text, f"{s['name']} ({s['reading']})")] = f"{n} of {s['seeds']} seeds"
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
            shown = [f"{w[:-1]}, {seeds_failed[(text, w)]})" if (text, w) in seeds_failed else w for w in others]
            parts.append(f"{'and ' if parts else ''}under {', '.join(shown)}"
                         + ("" if at_paper or whole else ", though it holds under the paper's condition"))
        words.append(f"Failed {'; '.join(parts)}: {text}.")
    flipped = list(dict.fromkeys(w for where in failed.values() for w in where
                                 if not any(f"paper ({w.rsplit('(', 1)[1]}" == x for x in where)))
    if failed and not flipped and len(runs_of) and any(len(r) > 1 for r in runs_of.values()):
        words.append("No claim that holds under the paper's own condition fails under another one: every "
                     "failure above is already there at Euler, 1 ms.")
    means = "; for a noisy condition, its mean over the seeds" if any(s.get("seeds") for s in summaries) else ""
    words.append(f"The Fig. 7 pair succeeds from {min(fig7):.2f}% to {max(fig7):.2f}% of the starts "
                 f"(paper: {paper.FIG7_RATE}%); the baseline holds {min(base):g} to {max(base):g} stable starts "
                 f"(paper: {paper.BASELINE_STABLE}){means}.")
    for s in summaries:
        if s.get("seeds"):
            f7, b0 = s["spread"]["fig7_success_rate"], s["spread"]["baseline_stable"]
            words.append(f"{s['name']} ({s['reading']}), {s['seeds']} seeds: Fig. 7 pair {f7['mean']:.2f}% "
                         f"({_interval(f7)}), baseline {b0['mean']:.1f} ({_interval(b0, '.1f')}).")
    if rho:
        words.append(f"Against the paper's condition under the same reading, the 800 rates of each parameter keep "
                     f"their order with Spearman's ρ ≥ {min(rho):.3f}.")
    return {"held": held, "failed": failed, "flipped": flipped, "fig7_range": [min(fig7), max(fig7)],
            "baseline_range": [min(base), max(base)], "min_spearman": min(rho) if rho else None,
            "text": " ".join(words)}


def _interval(sp: dict, fmt: str = ".2f") -> str:
    """A :func:`spread` as words: its 95% interval, or its one value."""
    if sp["ci95"] is None:
        return "one seed"
    return f"95% interval {sp['ci95'][0]:{fmt}} to {sp['ci95'][1]:{fmt}}"


DEFAULT_SEEDS = 10
"""Seeds of each noisy condition unless told otherwise (the issue asks for at least 10)."""


def _unit_task(unit, out_dir, grid, references):
    """A worker's run of one (reading, condition, seed) unit: what :func:`run_condition` returns, and its
    seconds."""
    reading, cond, seed = unit
    t = time.perf_counter()
    result = run_condition(cond, reading, Path(out_dir), grid, references.get(reading), seed=seed)
    return result, time.perf_counter() - t


def run_robustness(out_dir: Path, conditions: list[Condition] | None = None, readings: list[str] | None = None,
                   grid: Grid | None = None, progress: bool = False, convergence: bool = True,
                   seeds: int = DEFAULT_SEEDS, workers: int | None = None) -> dict:
    """Run (or resume) every condition under every reading into ``out_dir``; returns ``robustness.json``.

    Noisy conditions run under seeds 0 … ``seeds`` − 1. The paper's condition
    runs first under each reading, since the others' rank correlations compare
    with it; it is run (or reused) even when not asked for, but reported only
    if asked for. With ``workers``, the other runs go to a local Dask cluster
    of that many single-threaded processes (:mod:`~slipadapt.experiments.distributed`);
    every run is a pure function of its settings, so the results are the same.
    ``seconds`` gives each reading/condition's seconds summed over its seeds
    (with workers, runs overlap; ``parallel runs (wall)`` is their wall time).
    """
    from tqdm import tqdm

    grid = Grid() if grid is None else grid
    conditions = list(CONDITIONS.values()) if conditions is None else list(conditions)
    readings = list(READINGS) if readings is None else list(readings)
    seeds = limits.SEEDS.check(seeds)
    if workers is not None:
        workers = limits.WORKERS.check(workers)
    out_dir = Path(out_dir)
    t0 = time.perf_counter()
    paper_cond = CONDITIONS["paper"]
    others = [c for c in conditions if c.name != "paper"]
    units = [(r, c, s) for r in readings for c in others for s in (range(seeds) if c.noisy else [None])]
    done, seconds, reference = {}, {}, {}
    with locked(out_dir):
        bar = tqdm(total=len(readings) + len(units), desc="robustness", unit="run",
                   disable=None if progress else True)
        for reading in readings:
            t = time.perf_counter()
            done[(reading, "paper", None)] = run_condition(paper_cond, reading, out_dir, grid, None, progress)
            reference[reading] = done[(reading, "paper", None)][1]
            seconds[f"{reading}/paper"] = time.perf_counter() - t
            bar.update()
        if workers is None:
            for reading, cond, seed in units:
                t = time.perf_counter()
                done[(reading, cond.name, seed)] = run_condition(cond, reading, out_dir, grid, reference[reading],
                                                                 progress, seed)
                key = f"{reading}/{cond.name}"
                seconds[key] = seconds.get(key, 0.0) + time.perf_counter() - t
                bar.update()
        else:
            from .distributed import DaskExecutor

            t = time.perf_counter()
            with DaskExecutor(workers=workers) as executor:
                for i, (result, took) in executor.map_unordered(_unit_task, enumerate(units),
                                                                (str(out_dir), grid, reference)):
                    reading, cond, seed = units[i]
                    done[(reading, cond.name, seed)] = result
                    key = f"{reading}/{cond.name}"
                    seconds[key] = seconds.get(key, 0.0) + took
                    bar.update()
            seconds["parallel runs (wall)"] = time.perf_counter() - t
        bar.close()
        summaries = []
        for reading in readings:
            for cond in conditions:
                if not cond.noisy:
                    summaries.append(done[(reading, cond.name, None)][0])
                    continue
                summary = aggregate(cond, reading, [done[(reading, cond.name, s)] for s in range(seeds)],
                                    reference[reading])
                save_condition(summary, condition_dir(out_dir, reading, cond.name))
                summaries.append(summary)
        result = {"conditions": summaries, "verdict": verdict(summaries), "seconds": seconds,
                  "convergence": baseline_convergence(grid) if convergence else None,
                  "metadata": provenance(grid=grid, readings=readings, seeds=seeds,
                                         conditions=[c.to_dict() for c in conditions])}
        result["seconds"]["total"] = time.perf_counter() - t0
        save_robustness(result, out_dir)
    return result
