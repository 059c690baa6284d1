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
            out: Path | None = None) -> tuple[SuccessMap, float]:
    """One learner's success map over the grid and the seconds its lifetimes took; with ``out``, its map
    as a figure in the style of Figs. 4B/6B/7."""
    first = FirstEpisodes.run(grid, params, integrator)
    t0 = time.perf_counter()
    smap = success_map(angle_rule, stiffness_rule, grid, interpretation, params, first, integrator, rule)
    seconds = time.perf_counter() - t0
    if out is not None:
        from .figures import plot_learning_map

        with locked(out):
            _save(plot_learning_map(smap, first.baseline().distance), Path(out) / "success_map.png")
    return smap, seconds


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
