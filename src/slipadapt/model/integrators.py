"""The integrators, as one named table (§2.1 and beyond).

``euler`` is the paper's Forward Euler at Δt = 1 ms (§2.1: "simulated in
Matlab using the Forward Euler method for integration with a time step of
Δt = 0.001 s"); ``exact`` is the continuous-time model with analytic flight,
high-order stance and events found by root finding
(:mod:`slipadapt.kernels.exact`). Every command that runs episodes takes
``--integrator`` with the names of :data:`INTEGRATORS`, and every stored
result records the one that made it.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import InputError


@dataclass(frozen=True)
class Integrator:
    """One way of solving an episode.

    Attributes
    ----------
    name : str
        The name used on the command line and in stored results.
    code : int
        The integer the compiled kernels branch on.
    uses_dt : bool
        Whether ``SLIPParams.dt`` is the integration step. For ``exact`` it is
        only the sampling interval of recorded trajectories.
    description : str
        One line for ``--help`` and reports.
    """

    name: str
    code: int
    uses_dt: bool
    description: str


EULER = "euler"
EXACT = "exact"

INTEGRATORS: dict[str, Integrator] = {
    EULER: Integrator(EULER, 0, True, "Forward Euler at the fixed step dt, as the paper ran it (§2.1)"),
    EXACT: Integrator(EXACT, 1, False, "continuous time: analytic flight, DOP853 stance, events by root finding"),
}
"""Every integrator by name."""

DEFAULT_INTEGRATOR = EULER

EULER_CODE = INTEGRATORS[EULER].code
EXACT_CODE = INTEGRATORS[EXACT].code


def check_integrator(name: str) -> str:
    """Return ``name`` if it is a known integrator, else raise :class:`InputError`."""
    if name not in INTEGRATORS:
        raise InputError(f"unknown integrator {str(name)[:80]!r}; choose one of {', '.join(INTEGRATORS)}")
    return name
