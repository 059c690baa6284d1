"""Viability kernels of the SLIP at fixed energy (issue 15; the sense of Heim & Sproewitz's vibly).

States are apex heights y in [0, E/(m·g)], cut into equal cells whose
midpoints are simulated; actions are attack angles. Each (state, action)
runs one exact stride (:mod:`~slipadapt.simulation.stride`); its next state
is the cell that holds the next apex height. The kernel is found by
iterating S ← {s ∈ S : some action takes s into S} from all states until
nothing changes; a cell-level approximation, exact up to the cell width.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..model import limits
from ..model.integrators import EXACT
from ..model.params import SLIPParams, check_alpha, check_stiffness
from ..model.status import StrideEnd
from ..results.provenance import provenance
from ..results.viability import Viability
from ..simulation.stride import default_energy, strides

VIABILITY_STATES = 200
VIABILITY_ACTIONS = 200
PAPER_ACTIONS = (20.0, 90.0)
"""The attack angles of the paper's grid (§2.2), the default range of actions."""


def viability(stiffness: float, energy: float | None = None, params: SLIPParams | None = None,
              states: int = VIABILITY_STATES, actions: int = VIABILITY_ACTIONS,
              alpha_range: tuple[float, float] = PAPER_ACTIONS) -> Viability:
    """The transition map, viable set and kernel at stiffness ``stiffness`` (N/m) and energy ``energy`` (J)."""
    params = SLIPParams() if params is None else params
    stiffness = check_stiffness(stiffness)
    energy = default_energy(energy, params)
    states = limits.APEX_SAMPLES.check(states, "states")
    actions = limits.APEX_SAMPLES.check(actions, "actions")
    lo, hi = (check_alpha(a) for a in alpha_range)
    if hi < lo:
        raise InputError("the largest attack angle must not be below the smallest")
    top = energy / (params.mass * params.gravity)
    if not top > params.touchdown_height(lo):
        raise InputError(f"energy {energy:g} J is too low to reach touchdown at any attack angle from {lo:g} deg: "
                         f"the highest apex is {top:.4g} m")
    width = top / states
    heights = (np.arange(states) + 0.5) * width
    alphas = np.linspace(lo, hi, actions)
    run = strides(alphas[None, :], stiffness, heights[:, None], energy, params, EXACT, check=False)
    ok = run.end == int(StrideEnd.APEX)
    with np.errstate(invalid="ignore"):
        cell = np.floor(run.next_height / width)
    cell = np.where(ok & (cell >= 0) & (cell < states), cell, states).astype(np.int64)
    kernel = np.ones(states + 1, bool)
    kernel[states] = False
    while True:
        viable = kernel[cell]
        new = np.append(viable.any(axis=1), False)
        if np.array_equal(new, kernel):
            break
        kernel = new
    return Viability(stiffness, energy, heights, alphas, run.next_height, run.end, viable, params,
                     provenance(params=params, integrator=EXACT, stiffness=stiffness, energy=energy))
