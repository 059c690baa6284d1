"""What each command does, as one function: compute, store, draw (``slipadapt <command>``).

Each command of :mod:`slipadapt.cli` parses its options, calls one function
here and prints what it returns. They compute the grid's first episodes
(the baseline) once and hand them to every experiment and figure that needs
them, and write every file atomically.
"""

from __future__ import annotations

import time
from pathlib import Path

from ..experiments.baseline import baseline_map
from ..experiments.calibrate import calibrate, candidates
from ..experiments.combine import combine_from_sweeps
from ..experiments.success import success_map
from ..experiments.sweep import run_sweep
from ..model import paper
from ..model.grid import Grid
from ..model.integrators import DEFAULT_INTEGRATOR
from ..model.interpretation import Interpretation
from ..model.params import SLIPParams
from ..model.rules import RuleSet
from ..results.baseline import BaselineMap, save_baseline
from ..results.calibration import save_calibration
from ..results.combine import CombineResult, save_combinations
from ..results.episode import EpisodeResult, save_trajectory
from ..results.lock import locked
from ..results.provenance import provenance
from ..results.store import check_table_path
from ..results.study_dir import COMBINE_DIR, SWEEP_DIRS
from ..results.success import SuccessMap
from ..results.sweep import SweepResult
from ..simulation.engine import FirstEpisodes
from ..simulation.episode import run_episode
from ..simulation.userrule import UserRule


def _save(ax, path: Path) -> Path:
    from .figures import save_figure

    save_figure(ax, path)
    return path


def episode(alpha_deg: float, stiffness: float, params: SLIPParams, integrator: str = DEFAULT_INTEGRATOR,
            trajectory: Path | None = None) -> EpisodeResult:
    """One episode (§2.1); with ``trajectory`` (.csv or .parquet) its time series is written there."""
    if trajectory is not None:
        check_table_path(trajectory)
    res = run_episode(alpha_deg, stiffness, params, integrator=integrator, trajectory=trajectory is not None)
    if trajectory is not None:
        save_trajectory(res, trajectory)
    return res


def baseline(grid: Grid, params: SLIPParams, integrator: str = DEFAULT_INTEGRATOR,
             out: Path | None = None) -> tuple[BaselineMap, float]:
    """The baseline map (§3.1) and the seconds it took; with ``out``, ``baseline.parquet`` and Fig. 3 there."""
    t0 = time.perf_counter()
    bmap = baseline_map(grid, params, integrator)
    seconds = time.perf_counter() - t0
    if out is not None:
        from .figures import plot_baseline

        with locked(out):
            save_baseline(bmap, out)
            _save(plot_baseline(bmap), Path(out) / "baseline.png")
    return bmap, seconds


def success(angle_rule: RuleSet | None, stiffness_rule: RuleSet | None, grid: Grid, interpretation: Interpretation,
            params: SLIPParams, integrator: str = DEFAULT_INTEGRATOR, rule: UserRule | None = None,
            out: Path | None = None, preset: str | None = None) -> tuple[SuccessMap, float]:
    """One learner's success map over the grid and the seconds its lifetimes took; with ``out``, its map
    as a figure in the style of Figs. 4B/6B/7."""
    first = FirstEpisodes.run(grid, params, integrator)
    t0 = time.perf_counter()
    smap = success_map(angle_rule, stiffness_rule, grid, interpretation, params, first, integrator, rule,
                       preset=preset)
    seconds = time.perf_counter() - t0
    if out is not None:
        from .figures import plot_learning_map

        with locked(out):
            _save(plot_learning_map(smap, first.baseline().distance), Path(out) / "success_map.png")
    return smap, seconds


def success_on(angle_rule: RuleSet | None, stiffness_rule: RuleSet | None, starts, interpretation: Interpretation,
               params: SLIPParams, integrator: str = DEFAULT_INTEGRATOR, rule: UserRule | None = None,
               preset: str | None = None) -> tuple[dict, float]:
    """One learner's outcomes from every start of ``starts`` (:class:`~slipadapt.model.startset.StartSet`),
    and the seconds they took."""
    from ..experiments.evaluate import success_on as outcomes
    from ..model.presets import preset as preset_values
    from ..simulation.engine import RulePairs
    from ..simulation.families import learner_for

    if preset is not None:
        name, values = preset_values(preset)
        learner = learner_for(name, [values], interpretation)
    else:
        learner = rule if rule is not None else RulePairs.of(angle_rule, stiffness_rule)
    t0 = time.perf_counter()
    summary = outcomes(learner, starts, interpretation, params, integrator)
    return summary, time.perf_counter() - t0


def optimize(settings, budget: int, out: Path, workers: int | None = None, scheduler: str | None = None,
             progress: bool = False):
    """One optimisation run (:func:`~slipadapt.experiments.optimize.optimize`) into ``out``, resumed or
    extended if ``out`` holds one with the same settings; on ``workers`` local Dask processes or the
    cluster at ``scheduler``."""
    from tqdm import tqdm

    from ..errors import InputError
    from ..experiments.optimize import optimize as run

    if workers is not None and scheduler is not None:
        raise InputError("give --workers or --scheduler, not both")
    bar = tqdm(total=budget, desc=f"{settings.family}/{settings.method}", unit="candidate",
               disable=None if progress else True)

    def tick(done, total, best):
        bar.n = done
        bar.set_postfix_str(f"best {best:.2f}%")
        bar.refresh()

    try:
        with locked(out):
            if workers is None and scheduler is None:
                return run(settings, budget, out, progress=tick)
            from ..experiments.distributed import DaskExecutor

            with DaskExecutor(scheduler=scheduler, workers=workers) as executor:
                parts = workers or len(executor.client.scheduler_info().get("workers", {})) or 1
                return run(settings, budget, out, workers=parts, executor=executor, progress=tick)
    finally:
        bar.close()


def sweep(parameter: str, out: Path, grid: Grid, interpretation: Interpretation, params: SLIPParams,
          integrator: str = DEFAULT_INTEGRATOR, progress: bool = False) -> tuple[SweepResult, BaselineMap]:
    """All 800 rule sets of ``parameter`` (Figs. 4, 6) into ``out``, with Figs. 4A/6A and 4B/6B there."""
    from .figures import plot_learning_map, plot_rule_sweep

    first = FirstEpisodes.run(grid, params, integrator)
    base = first.baseline()
    with locked(out):
        result = run_sweep(parameter, out, interpretation, params, grid, progress=progress,
                           integrator=integrator, first=first)
        published = paper.TABLE1 if parameter == "angle" else paper.TABLE2
        fig = "fig4" if parameter == "angle" else "fig6"
        _save(plot_rule_sweep(result, base.success_rate, paper_top=[r for r, _ in published]),
              Path(out) / f"{fig}a_{parameter}_sweep.png")
        _save(plot_learning_map(result.success_map(int(result.ranking()[0])), base.distance),
              Path(out) / f"{fig}b_{parameter}_map.png")
    return result, base


def combine(out: Path, grid: Grid, interpretation: Interpretation, params: SLIPParams,
            integrator: str = DEFAULT_INTEGRATOR, progress: bool = False) -> CombineResult:
    """Both sweeps into ``out/sweep-*``, then Fig. 7 and Table 3 from their top fives into ``out/combine``."""
    from .figures import plot_combination

    first = FirstEpisodes.run(grid, params, integrator)
    with locked(out):
        sweeps = {p: run_sweep(p, Path(out) / d, interpretation, params, grid, progress=progress,
                               integrator=integrator, first=first) for p, d in SWEEP_DIRS.items()}
        result = combine_from_sweeps(sweeps["angle"], sweeps["stiffness"], first)
        save_combinations(result, Path(out) / COMBINE_DIR)
        distance = first.baseline().distance
        for source in ("ours", "paper"):
            _save(plot_combination(result, result.best_pair(source), distance),
                  Path(out) / COMBINE_DIR / f"fig7_{source}.png")
    return result


def calibrate_readings(out: Path | None, params: SLIPParams, grid: Grid, integrator: str = DEFAULT_INTEGRATOR,
                       full: int = 0, progress: bool = False, first: FirstEpisodes | None = None) -> list:
    """Score the default candidate readings of the open choices (best first); with ``out``, store them
    in ``out/calibrate.json`` with their provenance."""
    scores = calibrate(candidates(integrator=integrator), params, grid, progress=progress, full=full,
                       integrator=integrator, first=first)
    if out is not None:
        with locked(out):
            save_calibration([s.summary() for s in scores], out,
                             provenance(params=params, grid=grid, integrator=integrator))
    return scores


def factorial_readings(out: Path | None, params: SLIPParams, grid: Grid, integrator: str = DEFAULT_INTEGRATOR,
                       full: int = 10, progress: bool = False) -> dict:
    """Score every reading of the open choices (:func:`~slipadapt.experiments.factorial.run_factorial`);
    with ``out``, store the result in ``out/factorial.json`` with its provenance."""
    from ..experiments.factorial import run_factorial
    from ..results.calibration import save_factorial

    result = run_factorial(params, grid, integrator, full=full, progress=progress)
    if out is not None:
        with locked(out):
            save_factorial(result, out, provenance(params=params, grid=grid, integrator=integrator))
    return result


def search_combined(out: Path, grid: Grid, interpretation: Interpretation, params: SLIPParams,
                    integrator: str = DEFAULT_INTEGRATOR, sample: int | None = None, seed: int = 0,
                    chunk_pairs: int = 200, workers: int | None = None, scheduler: str | None = None,
                    progress: bool = False):
    """The combined search (all 640,000 pairs, or a sample) into ``out``: here, on ``workers`` local Dask
    processes, or on the Dask cluster at ``scheduler``."""
    from ..errors import InputError
    from ..experiments.search import run_search

    if workers is not None and scheduler is not None:
        raise InputError("give --workers or --scheduler, not both")
    if workers is None and scheduler is None:
        return run_search(out, interpretation, params, grid, sample, seed, chunk_pairs, progress=progress,
                          integrator=integrator)
    from ..experiments.distributed import DaskExecutor

    with DaskExecutor(scheduler=scheduler, workers=workers) as executor:
        return run_search(out, interpretation, params, grid, sample, seed, chunk_pairs, executor=executor,
                          progress=progress, integrator=integrator)


def report(out: Path) -> tuple[Path, Path]:
    """Rewrite ``report.md`` and ``report.html`` of a finished reproduce directory from its stored results."""
    from ..errors import InputError
    from ..results.study_dir import missing_parts
    from .report import write_report

    missing = missing_parts(out)
    if missing:
        raise InputError(f"{str(out)[:80]} is not a finished `slipadapt reproduce` directory "
                         f"(missing: {', '.join(missing)})")
    with locked(out):
        return write_report(out)


def robustness(out: Path, conditions: list, readings: list[str], grid: Grid, progress: bool = False,
               seeds: int = 10, workers: int | None = None) -> dict:
    """The robustness study (:func:`~slipadapt.experiments.robustness.run_robustness`) into ``out``, with a
    figure of the success maps under ``exact`` beside Euler's for each reading that ran both
    (``out/maps_READING.png``)."""
    from ..experiments.robustness import run_robustness
    from ..results.baseline import load_baseline
    from ..results.combine import load_combinations
    from ..results.robustness import condition_dir
    from ..results.study_dir import BASELINE_DIR
    from ..results.sweep import load_sweep
    from .figures import plot_condition_maps, plot_condition_summary

    with locked(out):
        result = run_robustness(out, conditions, readings, grid, progress=progress, seeds=seeds, workers=workers)
        names = {c.name for c in conditions} | {"paper"}
        for reading in readings:
            mine = [s for s in result["conditions"] if s["reading"] == reading]
            if mine:
                _save(plot_condition_summary(mine, reading=reading), Path(out) / f"summary_{reading}.png")
            if {"paper", "exact"} <= names:
                rows = []
                for name, label in (("paper", "Euler, Δt = 1 ms"), ("exact", "exact")):
                    where = condition_dir(out, reading, name)
                    rows.append((f"{label} ({reading})", load_sweep(where / SWEEP_DIRS["angle"]),
                                 load_sweep(where / SWEEP_DIRS["stiffness"]), load_combinations(where / COMBINE_DIR),
                                 load_baseline(where / BASELINE_DIR).distance))
                _save(plot_condition_maps(rows), Path(out) / f"maps_{reading}.png")
    return result


ENVIRONMENT_FIGURES = {"rough ground": "environment_roughness.png", "one step": "environment_steps.png",
                       "ageing legs": "environment_wear.png", "changes in mid-life": "environment_recovery.png"}
"""The environment study's figures in its directory."""


def environment(out: Path, grid: Grid, interpretation: Interpretation, params: SLIPParams, seeds: int = 10,
                rule: UserRule | None = None, progress: bool = False) -> dict:
    """The environment study (:func:`~slipadapt.experiments.environment.run_environment`) into ``out``.

    Each run (condition, seed) is stored in ``out/runs/`` as it finishes, so
    an interrupted study resumes where it stopped; ``out/environment.json``
    holds the summary, the figures and ``out/environment.md`` the report
    section. A directory made with other options is refused.
    """
    from ..errors import InputError
    from ..experiments.environment import default_conditions, run_environment
    from ..results.store import read_json, write_bytes, write_json
    from .figures import plot_environment, plot_recovery
    from .report import environment_section

    if not params.environment.is_default:
        raise InputError("the environment study sets the ground, wear and load itself; give no --ground, "
                         "--wear or --load options")
    setup = {"grid": grid.to_dict(), "interpretation": interpretation.to_dict(), "params": params.to_dict(),
             "seeds": seeds, "rule": rule.name if rule is not None else None}
    with locked(out):
        manifest = Path(out) / "manifest.json"
        if manifest.is_file() and read_json(manifest).get("setup") != setup:
            raise InputError(f"{str(out)[:80]} holds an environment study with other options; "
                             "use another --out or remove it")
        write_json(manifest, {"setup": setup})
        runs_dir = Path(out) / "runs"
        previous = {}
        for path in sorted(runs_dir.glob("*/seed-*.json")) if runs_dir.is_dir() else ():
            run = read_json(path)
            previous[(run["condition"], run["seed"])] = run

        def done(run: dict) -> None:
            write_json(runs_dir / run["condition"] / f"seed-{run['seed']}.json", run)

        summary = run_environment(grid, interpretation, params, rule, default_conditions(seeds), progress, done,
                                  previous)
        record = dict(summary, provenance=provenance(params=params, grid=grid, interpretation=interpretation,
                                                     seeds=seeds, rule=setup["rule"]))
        write_json(Path(out) / "environment.json", record)
        for family, name in zip(("roughness", "step", "wear"), list(ENVIRONMENT_FIGURES.values())[:3]):
            _save(plot_environment(summary, family), Path(out) / name)
        _save(plot_recovery(summary), Path(out) / ENVIRONMENT_FIGURES["changes in mid-life"])
        text = "\n".join(environment_section(summary, ENVIRONMENT_FIGURES)) + "\n"
        write_bytes(Path(out) / "environment.md", text.encode())
    return record


def learners(out: Path, families=None, methods=None, seeds: int = 5, budget: int = 200, workers: int | None = None,
             progress: bool = False) -> dict:
    """:func:`learner_campaign` in a directory of its own, locked while it runs."""
    with locked(out):
        return learner_campaign(out, families, methods, seeds, budget, workers, progress)


def learner_campaign(out: Path, families=None, methods=None, seeds: int = 5, budget: int = 200,
                     workers: int | None = None, progress: bool = False) -> dict:
    """The learner campaign (:func:`~slipadapt.experiments.learners.run_learners`) into ``out`` (which the
    caller holds locked): every run resumable in ``out/runs``, ``learners.json``, the figures and
    ``learners.md`` (the report section)."""
    from tqdm import tqdm

    from ..experiments.learners import run_learners
    from ..experiments.optimize import METHODS
    from ..model.families import FAMILIES
    from ..results.store import write_bytes
    from .document import to_markdown
    from .figures import plot_convergence, plot_held_out
    from .report import LEARNER_FIGURES, learner_blocks

    families = tuple(families or FAMILIES)
    methods = tuple(methods or METHODS)
    bar = tqdm(total=len(families) * len(methods) * seeds, desc="learners", unit="run",
               disable=None if progress else True)

    def tick(label):
        if not label.startswith("judging"):
            bar.update(1)
        bar.set_postfix_str(label)

    try:
        if workers is None:
            summary = run_learners(out, families, methods, seeds, budget, progress=tick)
        else:
            from ..experiments.distributed import DaskExecutor

            with DaskExecutor(workers=workers) as executor:
                summary = run_learners(out, families, methods, seeds, budget, workers, executor, progress=tick)
        _save(plot_held_out(summary), Path(out) / LEARNER_FIGURES["held out"])
        for fam in families:
            _save(plot_convergence(summary, fam), Path(out) / LEARNER_FIGURES[fam])
        write_bytes(Path(out) / "learners.md", to_markdown(learner_blocks(summary)).encode())
    finally:
        bar.close()
    return summary
