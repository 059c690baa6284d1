"""The dynamics commands (issue 15): ``returnmap``, ``gaits``, ``viability`` and ``reproduce --dynamics``.

Each computes, stores (atomically, in a locked directory) and draws; the
report reads the stored files back (:mod:`~slipadapt.study.report_dynamics`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError
from ..model import paper
from ..model.grid import Grid
from ..model.integrators import EULER, EXACT
from ..model.interpretation import Interpretation
from ..model.params import SLIPParams
from ..results.lock import locked
from ..results.provenance import provenance
from ..results.returnmap import ReturnMap
from ..results.store import write_bytes, write_json

GAIT_GRID = Grid(n_alpha=200, n_stiffness=200)
"""The gait map's default grid: the paper's box (§2.2) at 200 × 200."""
DYNAMICS_FIGURES = {"gait maps": "gaits.png", "overlay on Fig. 3": "overlay.png",
                    "learners' paths": "paths.png", "return map": "returnmap.png"}
"""The figures of a gait directory."""
VIABILITY_STIFFNESSES = (20000.0, 10000.0, 40000.0)
"""The stiffnesses (N/m) of the viability figures: the paper's Fig. 5 stiffness and one either side."""
RETURN_MAP_EXAMPLE = (68.0, 20000.0)
"""The (α, k) of the gait directory's return-map figure: inside the J, where the issue's checks lie."""


def _save(ax, path: Path) -> Path:
    from .figures import save_figure

    save_figure(ax, path)
    return path


def _check_flat(params: SLIPParams) -> None:
    if not params.environment.is_default:
        raise InputError("the return map is defined on flat ground without wear or load")


def returnmap(alpha_deg: float, stiffness: float, samples: int, energy: float | None, params: SLIPParams,
              integrator: str = EXACT, out: Path | None = None) -> ReturnMap:
    """P over ``samples`` apex heights with its fixed points; with ``out`` (.png, .pdf or .svg) its figure
    there, with the orbit from the start state where the energy is the start's."""
    from ..experiments.returnmap import orbits, return_map
    from ..simulation.stride import paper_energy
    from .figures_dynamics import plot_return_map

    _check_flat(params)
    if out is not None and Path(out).suffix.lower() not in (".png", ".pdf", ".svg"):
        raise InputError(f"--out must end in .png, .pdf or .svg, got {str(out)[-20:]!r}")
    rmap = return_map(alpha_deg, stiffness, samples, energy, params, integrator)
    if out is not None:
        path = None
        if abs(rmap.energy - paper_energy(params)) <= 1e-9 * rmap.energy:
            path = _orbit_heights(alpha_deg, stiffness, params, rmap.energy, integrator, orbits)
        _save(plot_return_map(rmap, path), Path(out))
    return rmap


def _orbit_heights(alpha_deg, stiffness, params, energy, integrator, orbits, strides: int = 30) -> np.ndarray:
    heights = [params.y0]
    for _ in range(strides):
        o = orbits(alpha_deg, stiffness, heights[-1], energy, params, integrator, max_strides=1)
        if o.state[0] == "failed":
            break
        heights.append(float(o.height[0]))
    return np.array(heights)


def _paths(params: SLIPParams, grid: Grid) -> list[dict]:
    """Fig. 5's two lifetimes (the angle rule of Table 1's best row at k = 20,000 N/m) and the search's best
    pair from Fig. 5B's start, all under ``exact``, as paths through (α, k)."""
    from ..experiments.landscape import fig5
    from ..model.presets import SEARCH_BEST
    from ..simulation.lifetime import run_lifetime

    interp = Interpretation()
    f5 = fig5(paper.TABLE1[0][0], interp, params, grid, integrator=EXACT)
    paths = []
    for label, life in (("Fig. 5A (angle rule)", f5.successful), ("Fig. 5B (angle rule)", f5.unsuccessful)):
        if life is not None:
            paths.append({"label": f"{label} from α = {life.alpha0:.1f}°", "alpha": life.column("alpha_deg"),
                          "stiffness": life.column("stiffness"), "success": bool(life.success)})
    start = f5.unsuccessful or f5.successful
    if start is not None:
        life = run_lifetime(start.alpha0, start.stiffness0, SEARCH_BEST[0], SEARCH_BEST[1], interp, params, EXACT)
        paths.append({"label": f"search-best pair from α = {life.alpha0:.1f}°", "alpha": life.column("alpha_deg"),
                      "stiffness": life.column("stiffness"), "success": bool(life.success)})
    return paths


def gaits(out: Path, grid: Grid = GAIT_GRID, samples: int | None = None, energy: float | None = None,
          params: SLIPParams | None = None, overlay_grid: Grid | None = None, progress: bool = False,
          with_overlay: bool = True) -> dict:
    """The gait maps over ``grid`` into ``out`` (``gaits.parquet``), their overlay on the 10-s maps of
    ``overlay_grid`` (default the paper's) under both integrators, learners' paths, the figures,
    ``gaits.json`` and ``gaits.md``. The overlay needs the start state's energy; at another, or without
    ``with_overlay``, it and the learners' paths are left out."""
    from ..experiments.baseline import baseline_map
    from ..experiments.gaits import GAIT_SAMPLES, gait_map, overlay
    from ..results.gaits import save_gaits
    from ..simulation.stride import paper_energy
    from .document import to_markdown
    from .figures_dynamics import plot_gait_maps, plot_overlay, plot_paths_on_gaits, plot_return_map
    from .report_dynamics import gait_blocks

    params = SLIPParams() if params is None else params
    _check_flat(params)
    samples = GAIT_SAMPLES if samples is None else samples
    overlay_grid = Grid() if overlay_grid is None else overlay_grid
    start_energy = paper_energy(params)
    energy = start_energy if energy is None else energy
    with locked(out):
        # Everything is computed before anything is written, so a refused run leaves nothing behind.
        gmap = gait_map(grid, samples, energy, params, progress=progress)
        record = {"gaits": gmap.summary(), "start_energy": abs(energy - start_energy) <= 1e-9 * start_energy,
                  "provenance": provenance(params=params, grid=grid, energy=energy, samples=samples)}
        draw = {"gait maps": lambda: plot_gait_maps(gmap)}
        if record["start_energy"] and with_overlay:
            small = gmap if overlay_grid == grid else gait_map(overlay_grid, samples, energy, params)
            maps = {name: baseline_map(overlay_grid, params, integrator=name) for name in (EULER, EXACT)}
            record["overlay"] = overlay(small, maps)
            record["overlay_gaits"] = small.summary()
            paths = _paths(params, overlay_grid)
            record["paths"] = [dict(p, alpha=np.asarray(p["alpha"]).tolist(),
                                    stiffness=np.asarray(p["stiffness"]).tolist()) for p in paths]
            draw["overlay on Fig. 3"] = lambda: plot_overlay(gmap, record["overlay"])
            draw["learners' paths"] = lambda: plot_paths_on_gaits(gmap, paths)
        alpha, k = RETURN_MAP_EXAMPLE
        if energy / (params.mass * params.gravity) > params.touchdown_height(alpha):
            example = returnmap(alpha, k, 1000, energy, params, EXACT)
            record["example"] = {k: v for k, v in example.summary().items() if k not in ("samples", "reasons")}
            draw["return map"] = lambda: plot_return_map(example)
        record["figures"] = {caption: name for caption, name in DYNAMICS_FIGURES.items() if caption in draw}
        save_gaits(gmap, out)
        for caption, name in record["figures"].items():
            _save(draw[caption](), Path(out) / name)
        write_json(Path(out) / "gaits.json", record)
        write_bytes(Path(out) / "gaits.md", to_markdown(gait_blocks(record)).encode())
    return record


def viability(out: Path, stiffness: float, energy: float | None = None, params: SLIPParams | None = None,
              states: int | None = None, actions: int | None = None,
              alpha_range: tuple[float, float] | None = None) -> dict:
    """The transition map, viable set and kernel at ``stiffness`` into ``out``: ``viability.parquet``,
    ``viability.json`` and ``viability.png``."""
    from ..experiments import viability as via
    from ..results.viability import save_viability
    from .figures_dynamics import plot_viability

    params = SLIPParams() if params is None else params
    _check_flat(params)
    with locked(out):
        v = via.viability(stiffness, energy, params, states or via.VIABILITY_STATES,
                          actions or via.VIABILITY_ACTIONS, alpha_range or via.PAPER_ACTIONS)
        save_viability(v, out)
        summary = v.summary()
        write_json(Path(out) / "viability.json", summary)
        _save(plot_viability(v), Path(out) / "viability.png")
    return summary


def viability_dir(stiffness: float) -> str:
    """The directory of one stiffness's viability result inside a dynamics directory."""
    return f"viability-k{stiffness:g}"


def dynamics(out: Path, grid: Grid | None = None, params: SLIPParams | None = None, progress: bool = False) -> dict:
    """``reproduce --dynamics``: the gait maps (:data:`GAIT_GRID`) with their overlay on ``grid``'s 10-s maps,
    and viability at :data:`VIABILITY_STIFFNESSES`, into ``out``."""
    record = gaits(out, GAIT_GRID, params=params, overlay_grid=grid, progress=progress)
    for k in VIABILITY_STIFFNESSES:
        viability(Path(out) / viability_dir(k), k, params=params)
    return record
