"""Periodic gaits over (α, k), and why the paper's J has its shape (issue 15; Fig. 3, §3.1).

For every (α, k) of a grid the apex return map (exact model, fixed energy)
is sampled, its fixed points found (:mod:`~slipadapt.experiments.returnmap`)
and the basin of attraction of each stable one measured on the samples:
the orbit of the map from each sample cell's midpoint
(:func:`~slipadapt.experiments.returnmap.sample_heights`) is iterated until
it comes within :data:`~slipadapt.experiments.returnmap.TARGET_TOL` of the
gait, fails, settles elsewhere or has run :data:`BASIN_STRIDES` strides. The
basin's measure is the summed width (m) of the cells whose midpoint reaches
the gait, so each of its edges is resolved to about one cell. Whether the
paper's start lies in the basin is decided by its own orbit, exactly.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..model.grid import Grid
from ..model.integrators import EXACT
from ..model.params import SLIPParams
from ..results.gaits import GaitMap
from ..results.provenance import provenance
from ..simulation.stride import default_energy, strides
from .returnmap import (
    ORBIT_ELSEWHERE,
    ORBIT_FAILED,
    ORBIT_RUNNING,
    cell_edges,
    find_fixed_points,
    orbits,
    sample_heights,
)

GAIT_SAMPLES = 100
"""Apex heights sampled per (α, k) by default."""

BASIN_STRIDES = 1000
"""Strides an orbit may take to reach its gait before it counts as outside the basin."""


def _reach(alpha, energy, params):
    y_td = params.rest_length * np.sin(np.radians(alpha))
    return y_td, energy / (params.mass * params.gravity)


def gait_map(grid: Grid, samples: int = GAIT_SAMPLES, energy: float | None = None,
             params: SLIPParams | None = None, start_height: float | None = None, max_strides: int = BASIN_STRIDES,
             progress: bool = False) -> GaitMap:
    """Fixed points, stability and basins of the exact return map over ``grid`` at energy ``energy`` (J).

    Rows α whose touchdown height the energy cannot reach have no gaits;
    :class:`InputError` if no row can.
    """
    from tqdm import tqdm

    params = SLIPParams() if params is None else params
    energy = default_energy(energy, params)
    start = params.y0 if start_height is None else float(start_height)
    alphas, ks = grid.alpha_deg, grid.stiffness
    low_all, high = _reach(alphas, energy, params)
    if not np.any(high > low_all):
        raise InputError(f"energy {energy:g} J is too low to reach touchdown anywhere on the grid: the highest "
                         f"apex, {high:.4g} m, is not above l0·sin(alpha) = {low_all.min():.4g} m")
    shape = grid.shape
    n_fixed = np.zeros(shape, np.int64)
    n_stable = np.zeros(shape, np.int64)
    stable_height = np.full(shape, np.nan)
    stable_slope = np.full(shape, np.nan)
    basin = np.zeros(shape)
    fraction = np.zeros(shape)
    in_basin = np.zeros(shape, bool)
    nk = ks.size
    for i in tqdm(range(alphas.size), desc="gaits", unit="angle", disable=None if progress else True):
        low = low_all[i]
        if not high > low:
            continue
        y = np.broadcast_to(sample_heights(low, high, samples), (nk, samples))
        run = strides(alphas[i], ks[:, None], y, energy, params, EXACT, check=False)
        roots = find_fixed_points(np.full(nk, alphas[i]), ks, y, run.next_height, energy, params, EXACT)
        n_fixed[i] = np.bincount(roots.cell, minlength=nk)
        stable = roots.stable
        n_stable[i] = np.bincount(roots.cell[stable], minlength=nk)
        if not stable.any():
            continue
        cells = roots.cell[stable]
        target = roots.height[stable]
        # Every sample's orbit, for every stable gait of the row, at once.
        basin_orbits = orbits(alphas[i], ks[cells][:, None], y[cells], energy, params, EXACT,
                              max_strides=max_strides, target=target[:, None])
        reach = basin_orbits.converged.reshape(cells.size, samples)
        width = np.diff(cell_edges(low, high, samples))
        size = reach @ width
        # The gait with the largest basin stands for its (α, k); ties go to the lowest apex.
        order = np.lexsort((-size, cells))
        first = order[np.r_[True, cells[order][1:] != cells[order][:-1]]]
        c = cells[first]
        stable_height[i, c] = target[first]
        stable_slope[i, c] = roots.slope[stable][first]
        basin[i, c] = size[first]
        fraction[i, c] = size[first] / (high - low)
        if low < start < high:
            from_start = orbits(alphas[i], ks[c], start, energy, params, EXACT, max_strides=max_strides,
                                target=target[first])
            in_basin[i, c] = from_start.converged
    return GaitMap(grid, energy, samples, start, n_fixed, n_stable, stable_height, stable_slope, basin, fraction,
                   in_basin, EXACT, params, provenance(params=params, grid=grid, integrator=EXACT, energy=energy))


AGREE_REACHED = "agree: a stable gait, and the start reaches it"
AGREE_TRANSIENT = "agree: a stable gait; the start does not reach it but is still up at the episode's end"
AGREE_NONE = "agree: no stable gait, and the start falls within the episode"
OUTSIDE_BASIN = "differ: a stable gait, but the start lies outside its basin"
LATE_FALL = "differ: no stable gait, and the start's orbit fails only after the episode's end"
NO_APEX = ("differ: no stable gait; the start's orbit loses its forward apex (backwards or downward lift-off) "
           "within the episode, but the body is still up at its end")
MISSED = "differ: no stable gait found, but the start's orbit settles at a gait between two samples"
NO_END = "differ: no stable gait found, and the start's orbit neither fails nor settles"
EULER_DRIFT = "differ: Euler's verdict is not the exact model's (Euler's energy drift)"
UNEXPLAINED = "differ: unexplained"
REASONS = (AGREE_REACHED, AGREE_TRANSIENT, AGREE_NONE, OUTSIDE_BASIN, LATE_FALL, NO_APEX, MISSED, NO_END,
           EULER_DRIFT, UNEXPLAINED)
"""Every verdict of :func:`overlay`, in the order of its codes; those from ``OUTSIDE_BASIN`` on are
disagreements."""


def overlay(gmap: GaitMap, baselines: dict, max_strides: int = BASIN_STRIDES) -> dict:
    """Set the gait map beside the 10-s simulation maps (Fig. 3) of each integrator, cell by cell.

    ``gmap`` and every baseline (:class:`~slipadapt.results.baseline.BaselineMap`,
    by integrator; ``exact`` must be among them) share one grid. The paper's
    start is an apex, so under ``exact`` an episode is the orbit of the map
    from it until a fall or the episode's end (``params.duration``, 10 s);
    each cell gets one of :data:`REASONS` from whether a stable gait exists,
    whether the start's orbit reaches it, and the episode's verdict. Euler's
    verdicts that differ from the exact model's are put down to Euler's
    energy drift, and the relative energy change of those
    Euler episodes is measured to show it.
    """
    from ..simulation.episode import run_episode

    grid, params = gmap.grid, gmap.params
    if "exact" not in baselines:
        raise InputError("the overlay needs the exact model's 10-s map")
    a, k = grid.pairs()
    start = orbits(a, k, gmap.start_height, gmap.energy, params, EXACT, max_strides=max_strides,
                   target=gmap.stable_height.ravel())
    gait = gmap.has_stable.ravel()
    reached = start.converged
    exact_up = baselines["exact"].stable.ravel()
    out = {"grid": grid.to_dict(), "start_height": gmap.start_height, "energy": gmap.energy,
           "reasons": list(REASONS), "integrators": {}}
    for name, bmap in baselines.items():
        if bmap.grid != grid:
            raise InputError(f"the {name} map's grid is not the gait map's")
        up = bmap.stable.ravel()
        code = np.full(grid.size, REASONS.index(UNEXPLAINED))
        code[gait & up & reached] = REASONS.index(AGREE_REACHED)
        code[gait & up & ~reached] = REASONS.index(AGREE_TRANSIENT)
        code[~gait & ~up] = REASONS.index(AGREE_NONE)
        code[gait & ~up & ~reached] = REASONS.index(OUTSIDE_BASIN)
        failed = start.state == ORBIT_FAILED
        late = start.failure_time > params.duration
        code[~gait & up & failed & late] = REASONS.index(LATE_FALL)
        code[~gait & up & failed & ~late] = REASONS.index(NO_APEX)
        code[~gait & up & (start.state == ORBIT_ELSEWHERE)] = REASONS.index(MISSED)
        code[~gait & up & (start.state == ORBIT_RUNNING)] = REASONS.index(NO_END)
        differs = code >= REASONS.index(OUTSIDE_BASIN)
        if name != EXACT:
            code[differs & (up != exact_up)] = REASONS.index(EULER_DRIFT)
        drift = np.nonzero(code == REASONS.index(EULER_DRIFT))[0]
        energy = [run_episode(a[i], k[i], params, name).energy_change for i in drift]
        counts = {r: int((code == j).sum()) for j, r in enumerate(REASONS)}
        out["integrators"][name] = {
            "stable_10s": int(up.sum()), "stable_gait": int(gait.sum()), "start_in_basin": int(reached.sum()),
            "agree": int((~differs).sum()), "differ": int(differs.sum()), "counts": counts,
            "code": code.reshape(grid.shape).tolist(), "stable": bmap.stable.tolist(),
            "energy_change_of_drift_cells": [float(e) for e in energy],
        }
    out["orbit"] = {"state": start.state.reshape(grid.shape).tolist(),
                    "failure_time": np.where(np.isfinite(start.failure_time), start.failure_time, -1.0)
                    .reshape(grid.shape).tolist()}
    return out
