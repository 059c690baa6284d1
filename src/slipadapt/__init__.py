"""slipadapt: the spring-mass (SLIP) model of legged locomotion that adapts its
attack angle (control) and leg stiffness (morphology) by trial and error.

Reproduces and extends "Adapting stiffness and attack angle through trial and
error to increase self-stability in locomotion".
"""

from .baseline import BaselineMap, baseline_map, load_baseline, save_baseline
from .episode import EpisodeResult, run_episode
from .errors import InputError, SlipadaptError
from .grid import Grid
from .integrators import INTEGRATORS
from .params import SLIPParams
from .status import EpisodeEnd

__all__ = [
    "BaselineMap", "EpisodeEnd", "EpisodeResult", "Grid", "INTEGRATORS", "InputError",
    "SLIPParams", "SlipadaptError", "baseline_map", "load_baseline", "run_episode", "save_baseline",
]
