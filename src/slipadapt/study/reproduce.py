"""The whole study of the paper in one call: baseline, both sweeps, combinations, Fig. 5,
calibration of the open choices, and the report (``slipadapt reproduce``).

Every part stores its results under one directory
(:mod:`slipadapt.results.study_dir`); the report reads them back. The grid's
first episodes, which are the baseline, run once and serve every part.
Sweeps resume where an interrupted run stopped.
"""

from __future__ import annotations

import time
import warnings
from pathlib import Path

from ..errors import SlipadaptWarning
from ..experiments.combine import combine_from_sweeps
from ..experiments.landscape import fig5
from ..experiments.sweep import run_sweep
from ..model import paper
from ..model.grid import Grid
from ..model.integrators import DEFAULT_INTEGRATOR, EULER
from ..model.interpretation import Interpretation
from ..model.params import SLIPParams
from ..results.baseline import save_baseline
from ..results.combine import save_combinations
from ..results.fig5 import save_fig5
from ..results.lock import locked
from ..results.provenance import provenance
from ..results.store import write_json
from ..results.study_dir import (
    BASELINE_DIR,
    CALIBRATE_DIR,
    COMBINE_DIR,
    DYNAMICS_DIR,
    FIG5_DIR,
    LEARNERS_DIR,
    ROBUSTNESS_DIR,
    SEARCH_DIR,
    SWEEP_DIRS,
    TIMINGS,
)
from ..simulation.engine import FirstEpisodes
from .jobs import calibrate_readings

QUICK_CAMPAIGN = {"seeds": 1, "budget": 60}
"""The short learner campaign of ``reproduce --optimize``: every family × every method, one seed of 60 candidates."""


def reproduce(out_dir: Path, interpretation: Interpretation | None = None,
              params: SLIPParams | None = None, grid: Grid | None = None,
              calibrate: bool = True, search: bool = False, progress: bool = False,
              integrator: str = DEFAULT_INTEGRATOR, robustness: bool = False,
              robustness_seeds: int = 10, optimize: bool = False, dynamics: bool = False) -> dict:
    """Run every part of the study into ``out_dir`` and write ``report.md``/``report.html``.

    ``robustness`` also runs (or resumes) the default robustness study (every
    condition, ``robustness_seeds`` seeds of each noisy one, the default
    readings; :mod:`~slipadapt.experiments.robustness`) into ``out_dir/robustness``
    and, on the paper's grid, scores every reading of the open choices
    (:mod:`~slipadapt.experiments.factorial`) into ``out_dir/calibrate/factorial.json``.

    ``search`` also runs (or resumes) the combined search over all 640,000
    pairs (:func:`~slipadapt.experiments.search.run_search`, about an hour on
    2 cores), which the report then includes. ``integrator`` runs the whole
    study under another integrator than the paper's Euler.

    ``optimize`` also runs (or resumes) a short learner campaign
    (:data:`QUICK_CAMPAIGN`: every family with every method, judged on
    held-out starts; :mod:`~slipadapt.experiments.learners`) into ``out_dir/learners``.

    ``dynamics`` also computes the apex return map's periodic gaits over the
    paper's box at 200 × 200, their overlay on the 10-s maps of ``grid``
    under both integrators, and viability kernels
    (:func:`~slipadapt.study.dynamics.dynamics`) into ``out_dir/dynamics``.

    Last, it writes ``explorer.html`` (:func:`~slipadapt.study.explore.write_explorer`), the interactive
    page of every stored result, and the report, which links to it.

    Returns the seconds each part took (also stored in ``timings.json``).
    """

    interp = Interpretation() if interpretation is None else interpretation
    params = SLIPParams() if params is None else params
    grid = Grid() if grid is None else grid
    out_dir = Path(out_dir)
    with locked(out_dir):
        return _reproduce(out_dir, interp, params, grid, calibrate, search, progress, integrator, robustness,
                          robustness_seeds, optimize, dynamics)


def _reproduce(out_dir: Path, interp: Interpretation, params: SLIPParams, grid: Grid, calibrate: bool,
               search: bool, progress: bool, integrator: str, robustness: bool = False,
               robustness_seeds: int = 10, optimize: bool = False, dynamics: bool = False) -> dict:
    from .report import write_report

    timings: dict[str, float] = {}

    def timed(name, fn):
        t0 = time.perf_counter()
        value = fn()
        timings[name] = time.perf_counter() - t0
        return value

    def baseline():
        first = FirstEpisodes.run(grid, params, integrator)
        save_baseline(first.baseline(), out_dir / BASELINE_DIR)
        return first

    first = timed("baseline", baseline)
    sweeps = {p: timed(f"sweep {p}", lambda p=p: run_sweep(p, out_dir / d, interp, params, grid,
                                                           progress=progress, integrator=integrator, first=first))
              for p, d in SWEEP_DIRS.items()}
    timed("combine", lambda: save_combinations(combine_from_sweeps(sweeps["angle"], sweeps["stiffness"], first),
                                               out_dir / COMBINE_DIR))
    meta = provenance(params=params, grid=grid, interpretation=interp, integrator=integrator)
    f5 = timed("fig5", lambda: fig5(paper.TABLE1[0][0], interp, params, grid, integrator=integrator))
    save_fig5(f5, out_dir / FIG5_DIR, meta)
    if integrator == EULER or params.environment.ground.is_flat:
        from .animate import fig5_animations

        timed("fig5 animations", lambda: fig5_animations(out_dir / FIG5_DIR, f5, params, integrator))
    if calibrate:
        timed("calibrate", lambda: calibrate_readings(out_dir / CALIBRATE_DIR, params, grid, integrator,
                                                      progress=progress, first=first))
    if search:
        from ..experiments.search import run_search

        timed("search combined", lambda: run_search(out_dir / SEARCH_DIR, interp, params, grid,
                                                    progress=progress, integrator=integrator))
    if robustness:
        from ..model.conditions import CONDITIONS, DEFAULT_READINGS, parse_readings
        from .jobs import robustness as run_robustness

        timed("robustness", lambda: run_robustness(out_dir / ROBUSTNESS_DIR, list(CONDITIONS.values()),
                                                   parse_readings(DEFAULT_READINGS), grid, progress=progress,
                                                   seeds=robustness_seeds))
        if grid == Grid():
            from .jobs import factorial_readings

            timed("factorial readings", lambda: factorial_readings(out_dir / CALIBRATE_DIR, params, grid,
                                                                   integrator, progress=progress))
    if optimize:
        from .jobs import learner_campaign

        timed("learners", lambda: learner_campaign(out_dir / LEARNERS_DIR, progress=progress, **QUICK_CAMPAIGN))
    if dynamics:
        from .dynamics import dynamics as run_dynamics

        timed("dynamics", lambda: run_dynamics(out_dir / DYNAMICS_DIR, grid, params, progress=progress))
    from .explore import Disagreement, write_explorer

    def explorer():
        try:
            write_explorer(out_dir)
        except Disagreement as e:  # a bug, but no reason to withhold the report of the results just stored
            warnings.warn(f"explorer.html was not written: {e}", SlipadaptWarning, stacklevel=2)

    timed("explorer", explorer)
    write_json(out_dir / TIMINGS, timings)
    timed("report", lambda: write_report(out_dir))
    write_json(out_dir / TIMINGS, timings)
    return timings
