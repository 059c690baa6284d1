"""Names of the integrators and their validation.

``euler`` is the paper's Forward Euler at Δt = 1 ms (§2.1); ``exact`` is the
continuous-time model with analytic flight, high-order stance and events
found by root finding (see :mod:`slipadapt.kernels.exact`).
"""

from __future__ import annotations

from .errors import InputError

EULER = "euler"
EXACT = "exact"
INTEGRATORS: tuple[str, ...] = (EULER, EXACT)
DEFAULT_INTEGRATOR = EULER


def check_integrator(name: str) -> str:
    """Return ``name`` if it is a known integrator, else raise :class:`InputError`."""
    if name not in INTEGRATORS:
        raise InputError(f"unknown integrator {name!r}; choose one of {', '.join(INTEGRATORS)}")
    return name
