"""Fig. 5: the distance landscape D(α) at one stiffness and two lifetimes drawn on it (§3.2), and ``fig5.json``."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..model.integrators import EULER
from ..model.interpretation import Interpretation
from ..model.rules import RuleSet
from ..model.status import LifetimeEnd
from .lifetime import LifetimeResult
from .store import loader, read_json, write_json

FIG5_FILE = "fig5.json"


@dataclass(frozen=True)
class Landscape:
    """D(α) of single episodes at fixed stiffness (N/m), as the learner measures D (m); α in degrees."""

    stiffness: float
    alpha_deg: np.ndarray
    distance: np.ndarray
    stable: np.ndarray


@dataclass(frozen=True)
class Fig5:
    """The landscape and the two lifetimes of Fig. 5 (A: a success, B: a failure)."""

    landscape: Landscape
    rule: RuleSet
    successful: LifetimeResult | None
    unsuccessful: LifetimeResult | None


def _life_dict(life: LifetimeResult | None):
    if life is None:
        return None
    return {"alpha0": life.alpha0, "stiffness0": life.stiffness0, "end": int(life.end),
            "episodes": life.episodes, "alpha": life.alpha, "stiffness": life.stiffness,
            "distance": life.distance, "log": life.log.tolist()}


def save_fig5(f: Fig5, out_dir: Path, metadata: dict) -> None:
    """Store Fig. 5's data as JSON in ``out_dir`` (lifetime logs in the columns of
    :data:`~slipadapt.results.lifetime.LOG_COLUMNS`)."""
    write_json(Path(out_dir) / FIG5_FILE, {
        "stiffness": f.landscape.stiffness, "alpha_deg": f.landscape.alpha_deg,
        "distance": f.landscape.distance, "stable": f.landscape.stable.tolist(),
        "rule": str(f.rule), "successful": _life_dict(f.successful),
        "unsuccessful": _life_dict(f.unsuccessful), "metadata": metadata,
    })


@loader("Fig. 5 result")
def load_fig5(out_dir: Path) -> Fig5:
    """Read what :func:`save_fig5` stored."""
    d = read_json(Path(out_dir) / FIG5_FILE)
    interp = Interpretation.from_dict(d["metadata"]["interpretation"])
    integrator = d["metadata"].get("integrator", EULER)
    rule = RuleSet.parse(d["rule"])

    def life(x):
        if x is None:
            return None
        return LifetimeResult(x["alpha0"], x["stiffness0"], LifetimeEnd(x["end"]), x["episodes"],
                              x["alpha"], x["stiffness"], x["distance"], np.array(x["log"], float),
                              rule, None, interp, integrator=integrator)

    land = Landscape(d["stiffness"], np.array(d["alpha_deg"]), np.array(d["distance"]),
                     np.array(d["stable"], bool))
    return Fig5(land, rule, life(d["successful"]), life(d["unsuccessful"]))
