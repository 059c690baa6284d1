"""The whole study of the paper in one call: baseline, both sweeps, combinations, Fig. 5,
calibration of the open choices, and the report (``slipadapt reproduce``).

Every part stores its results under one directory; the report reads them back.
Sweeps resume where an interrupted run stopped.
"""

from __future__ import annotations

import time
from pathlib import Path

from . import paper
from .baseline import baseline_map, save_baseline
from .combine import run_combinations, save_combinations
from .grid import Grid
from .interpretation import Interpretation
from .landscape import fig5, save_fig5
from .params import SLIPParams
from .provenance import provenance
from .store import write_json
from .study import (
    BASELINE_DIR,
    CALIBRATE_DIR,
    CALIBRATE_FILE,
    COMBINE_DIR,
    FIG5_DIR,
    SEARCH_DIR,
    SWEEP_DIRS,
    TIMINGS,
)
from .sweep import run_sweep


def run_calibration(out_dir: Path, params: SLIPParams, grid: Grid, full: int = 0,
                    progress: bool = False) -> list:
    """Score the default candidate readings and store them in ``out_dir/calibrate.json``."""
    from .calibrate import calibrate, candidates

    scores = calibrate(candidates(), params, grid, progress=progress, full=full)
    write_json(Path(out_dir) / CALIBRATE_FILE, {
        "scores": [s.summary() for s in scores],
        "metadata": provenance(params=params, grid=grid, integrator="euler"),
    })
    return scores


def combine_from_sweeps(out_dir: Path, angle_sweep, stiffness_sweep, interp, params, grid):
    """Table 3 / Fig. 7 from the top five of two sweeps; stored in ``out_dir``."""
    result = run_combinations([r for r, _ in angle_sweep.top(5)], [r for r, _ in stiffness_sweep.top(5)],
                              interp, params, grid)
    save_combinations(result, out_dir)
    return result


def reproduce(out_dir: Path, interpretation: Interpretation | None = None,
              params: SLIPParams | None = None, grid: Grid | None = None,
              calibrate: bool = True, search: bool = False, progress: bool = False) -> dict:
    """Run every part of the study into ``out_dir`` and write ``report.md``/``report.html``.

    ``search`` also runs (or resumes) the combined search over all 640,000
    pairs (:func:`~slipadapt.search.run_search`, hours), which the report then includes.

    Returns the seconds each part took (also stored in ``timings.json``).
    """
    from .report import write_report

    interp = Interpretation() if interpretation is None else interpretation
    params = SLIPParams() if params is None else params
    grid = Grid() if grid is None else grid
    out_dir = Path(out_dir)
    timings: dict[str, float] = {}

    def timed(name, fn):
        t0 = time.perf_counter()
        value = fn()
        timings[name] = time.perf_counter() - t0
        return value

    timed("baseline", lambda: save_baseline(baseline_map(grid, params), out_dir / BASELINE_DIR))
    sweeps = {p: timed(f"sweep {p}", lambda p=p: run_sweep(p, out_dir / d, interp, params, grid,
                                                           progress=progress))
              for p, d in SWEEP_DIRS.items()}
    timed("combine", lambda: combine_from_sweeps(out_dir / COMBINE_DIR, sweeps["angle"],
                                                 sweeps["stiffness"], interp, params, grid))
    meta = provenance(params=params, grid=grid, interpretation=interp, integrator="euler")
    timed("fig5", lambda: save_fig5(fig5(paper.TABLE1[0][0], interp, params, grid),
                                    out_dir / FIG5_DIR, meta))
    if calibrate:
        timed("calibrate", lambda: run_calibration(out_dir / CALIBRATE_DIR, params, grid, progress=progress))
    if search:
        from .search import run_search

        timed("search combined", lambda: run_search(out_dir / SEARCH_DIR, interp, params, grid,
                                                    progress=progress))
    write_json(out_dir / TIMINGS, timings)
    timed("report", lambda: write_report(out_dir))
    write_json(out_dir / TIMINGS, timings)
    return timings
