"""Where each part of the study lives inside a ``slipadapt reproduce`` output directory."""

from __future__ import annotations

from pathlib import Path

BASELINE_DIR = "baseline"
SWEEP_DIRS = {"angle": "sweep-angle", "stiffness": "sweep-stiffness"}
COMBINE_DIR = "combine"
FIG5_DIR = "fig5"
FIG5_ANIMATIONS = {"a": "fig5A.gif", "b": "fig5B.gif"}
"""The animations of Fig. 5's two lifetimes that ``reproduce`` renders into ``FIG5_DIR``, by panel."""
CALIBRATE_DIR = "calibrate"
TIMINGS = "timings.json"
FIGURES_DIR = "figures"
SEARCH_DIR = "search-combined"
ROBUSTNESS_DIR = "robustness"
LEARNERS_DIR = "learners"
DYNAMICS_DIR = "dynamics"
ENVIRONMENT_DIR = "environment"
"""Where the explorer looks for an environment study (``slipadapt environment --out DIR/environment``)."""
EXPLORER = "explorer.html"
"""The interactive explorer that ``reproduce`` and ``explore`` write (:mod:`slipadapt.study.explore`)."""

REQUIRED_DIRS = (BASELINE_DIR, *SWEEP_DIRS.values(), COMBINE_DIR, FIG5_DIR)
"""The parts a report needs; calibration, timings and the search are optional."""


def missing_parts(out_dir: Path) -> list[str]:
    """The required parts that ``out_dir`` lacks (empty for a finished study)."""
    return [d for d in REQUIRED_DIRS if not (Path(out_dir) / d).is_dir()]
