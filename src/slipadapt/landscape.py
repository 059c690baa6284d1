"""Fig. 5: the distance landscape D(α) at one stiffness, and lifetimes drawn on it (§3.2).

"The top figures shows how the rule adapts its angles over multiples steps
with respect to the underlying cost function landscape … (A) Shows results
for a successful starting angle. (B) Shows results for an unsuccessful
starting position … The stiffness in both cases is kept constant at 20,000 N/m."
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .grid import Grid
from .interpretation import Interpretation
from .kernels.euler import euler_episode
from .kernels.layout import N_OUT
from .kernels.learning import episode_distance
from .lifetime import LifetimeResult, run_lifetime
from .params import SLIPParams
from .rules import RuleSet
from .status import EpisodeEnd, LifetimeEnd
from .store import write_json

FIG5_STIFFNESS = 20000.0
"""Stiffness of Fig. 5, N/m."""
FIG5_FILE = "fig5.json"


@dataclass(frozen=True)
class Landscape:
    """D(α) of single episodes at fixed stiffness, as the learner measures D."""

    stiffness: float
    alpha_deg: np.ndarray
    distance: np.ndarray
    stable: np.ndarray


def distance_landscape(stiffness: float, alpha_deg: np.ndarray, interpretation: Interpretation,
                       params: SLIPParams) -> Landscape:
    """One episode per angle at ``stiffness`` (N/m); D as the interpretation defines it (choice 7)."""
    p, ia = params.as_array(), interpretation.as_array()
    rec = np.empty(N_OUT)
    distance = np.empty(alpha_deg.size)
    stable = np.empty(alpha_deg.size, bool)
    for i, a in enumerate(alpha_deg):
        status = euler_episode(float(a), stiffness, p, params.n_steps, rec)
        distance[i] = episode_distance(status, rec, ia, p)
        stable[i] = status == int(EpisodeEnd.TIME)
    return Landscape(stiffness, np.asarray(alpha_deg, float), distance, stable)


@dataclass(frozen=True)
class Fig5:
    """The landscape and the two lifetimes of Fig. 5 (A: a success, B: a failure)."""

    landscape: Landscape
    rule: RuleSet
    successful: LifetimeResult | None
    unsuccessful: LifetimeResult | None


def fig5(rule: RuleSet, interpretation: Interpretation, params: SLIPParams,
         grid: Grid | None = None, stiffness: float = FIG5_STIFFNESS) -> Fig5:
    """Compute Fig. 5 for ``rule``.

    The paper does not say which starts it drew. Ours: (A) the smallest grid
    angle whose lifetime succeeds; (B) of the failing grid angles right of
    the stable band (where §3.2 describes the zig-zag), the one whose
    lifetime lasted longest; any failing angle if none lies right of it.
    """
    grid = Grid() if grid is None else grid
    land = distance_landscape(stiffness, np.linspace(grid.alpha_min, grid.alpha_max, 561),
                              interpretation, params)
    lives = [run_lifetime(a, stiffness, rule, None, interpretation, params) for a in grid.alpha_deg]
    ok = [life for life in lives if life.success]
    bad = [life for life in lives if not life.success]
    if land.stable.any():
        right = [life for life in bad if life.alpha0 > land.alpha_deg[land.stable].max()]
        bad = right or bad
    worst = max(bad, key=lambda life: life.episodes) if bad else None
    return Fig5(land, rule, ok[0] if ok else None, worst)


def _life_dict(life: LifetimeResult | None):
    if life is None:
        return None
    return {"alpha0": life.alpha0, "stiffness0": life.stiffness0, "end": int(life.end),
            "episodes": life.episodes, "alpha": life.alpha, "stiffness": life.stiffness,
            "distance": life.distance, "log": life.log.tolist()}


def save_fig5(f: Fig5, out_dir: Path, metadata: dict) -> None:
    """Store Fig. 5's data as JSON in ``out_dir``."""
    write_json(Path(out_dir) / FIG5_FILE, {
        "stiffness": f.landscape.stiffness, "alpha_deg": f.landscape.alpha_deg,
        "distance": f.landscape.distance, "stable": f.landscape.stable.tolist(),
        "rule": str(f.rule), "successful": _life_dict(f.successful),
        "unsuccessful": _life_dict(f.unsuccessful), "metadata": metadata,
    })


def load_fig5(out_dir: Path) -> Fig5:
    """Read what :func:`save_fig5` stored."""
    d = json.loads((Path(out_dir) / FIG5_FILE).read_text())
    interp = Interpretation.from_dict(d["metadata"]["interpretation"])
    rule = RuleSet.parse(d["rule"])

    def life(x):
        if x is None:
            return None
        return LifetimeResult(x["alpha0"], x["stiffness0"], LifetimeEnd(x["end"]), x["episodes"],
                              x["alpha"], x["stiffness"], x["distance"], np.array(x["log"], float),
                              rule, None, interp)

    land = Landscape(d["stiffness"], np.array(d["alpha_deg"]), np.array(d["distance"]),
                     np.array(d["stable"], bool))
    return Fig5(land, rule, life(d["successful"]), life(d["unsuccessful"]))
