"""Compiled learning steps of the built-in rule families beyond the paper's (issue 14, §4 of the paper).

A family learner is a tuple ``(theta, code)``: ``theta`` is a (n, N_THETA)
float64 array with one candidate per row (the ``T_*`` slots below, named
per family) and ``code`` the family's :data:`FAMILY_CODES` entry. The
engines run every row as they run the rows of the paper's rule pairs, and
:func:`family_update` is called through the same learning step
(:func:`slipadapt.kernels.learning.learning_step`). Each family keeps its
state in the lifetime's memory row (the ``M_*`` slots, zero at the start of
every lifetime, as for a user's rule).

* ``direction`` (code 1): keeps the direction of its last change after an
  improvement (ΔD ≥ 0, or no ΔD), reverses the directions of both α and k
  after a worsening (ΔD < 0), by fixed steps.
* ``adaptive`` (code 2): as ``direction``, with Rprop's step sizes: after
  an improvement that follows an improvement each step is multiplied by
  η+ (up to :data:`ADAPTIVE_MAX_ALPHA`, :data:`ADAPTIVE_MAX_STIFFNESS`);
  after a worsening by η−.
* ``fall`` (code 3): senses more than D. After a fall it reads the sign of
  the body's horizontal velocity at the fall (forwards, vx ≥ 0, or
  backwards), which tells the two sides of the J apart (§3.2: "a rule set
  that would be able to distinguish between 'left' and 'right'"), and
  changes α and k by that side's signed amounts, scaled by γ^e (the
  product γ·γ·… over the calls, from 1). A stable episode changes nothing.
  The engine writes the velocity into the memory slot :data:`M_FALL_VX`
  before each step (:func:`~slipadapt.kernels.learning.note_senses`).
"""

from __future__ import annotations

import numba as nb

DIRECTION, ADAPTIVE, FALL = 1, 2, 3
FAMILY_CODES = {"direction": DIRECTION, "adaptive": ADAPTIVE, "fall": FALL}
"""Kernel codes of the compiled families."""
SENSING_CODES = (FALL,)
"""Families that read the episode's fall velocity, which only the scalar engine reports."""

# theta slots of direction and adaptive
T_STEP_ALPHA = 0  # step of α, degrees (adaptive: the first step)
T_STEP_STIFFNESS = 1  # step of k, N/m (adaptive: the first step)
T_DIR_ALPHA = 2  # first direction of α: +1 (larger angles) or -1
T_DIR_STIFFNESS = 3  # first direction of k: +1 or -1
T_ETA_PLUS = 4  # adaptive: growth factor of a step after repeated improvements (>= 1)
T_ETA_MINUS = 5  # adaptive: shrink factor of a step after a worsening (0 < η− <= 1)
# theta slots of fall
T_FORWARD_ALPHA = 0  # change of α after a forward fall, degrees (signed)
T_FORWARD_STIFFNESS = 1  # change of k after a forward fall, N/m (signed)
T_BACKWARD_ALPHA = 2  # change of α after a backward fall, degrees (signed)
T_BACKWARD_STIFFNESS = 3  # change of k after a backward fall, N/m (signed)
T_GAMMA = 4  # factor by which both amounts shrink with every call (0 < γ <= 1)
N_THETA = 6

# memory slots
M_STARTED = 0  # 1.0 once the family's state is set in this lifetime
M_DIR_ALPHA = 1
M_DIR_STIFFNESS = 2
M_STEP_ALPHA = 3  # current steps (adaptive), or the current scale γ^e (fall, in M_STEP_ALPHA)
M_STEP_STIFFNESS = 4
M_LAST = 5  # +1 after an improvement, -1 after a worsening (adaptive)
M_FALL_VX = 7  # the horizontal velocity at the end of the episode just run, m/s (NaN if not sensed)

ADAPTIVE_MAX_ALPHA = 20.0
"""Largest step of α the adaptive family grows to, degrees (Rprop's Δmax)."""
ADAPTIVE_MAX_STIFFNESS = 20000.0
"""Largest step of k the adaptive family grows to, N/m."""

_jit_inline = nb.njit(cache=True, error_model="numpy", inline="always")


@_jit_inline
def _start(theta, r, memory, j):
    if memory[j, M_STARTED] == 0.0:
        memory[j, M_STARTED] = 1.0
        memory[j, M_DIR_ALPHA] = theta[r, T_DIR_ALPHA]
        memory[j, M_DIR_STIFFNESS] = theta[r, T_DIR_STIFFNESS]
        memory[j, M_STEP_ALPHA] = theta[r, T_STEP_ALPHA]
        memory[j, M_STEP_STIFFNESS] = theta[r, T_STEP_STIFFNESS]
        memory[j, M_LAST] = 0.0


@_jit_inline
def family_update(code, theta, r, alpha, k, delta, stable, memory, j):
    """Candidate ``r`` of family ``code``: the next (α in degrees, k in N/m) after an episode at (α, k)
    with ΔD = ``delta`` (m; NaN where the interpretation has none) that was ``stable`` or not,
    updating the lifetime's memory row ``j``."""
    if code == FALL:
        if memory[j, M_STARTED] == 0.0:
            memory[j, M_STARTED] = 1.0
            memory[j, M_STEP_ALPHA] = 1.0
        else:
            memory[j, M_STEP_ALPHA] = memory[j, M_STEP_ALPHA] * theta[r, T_GAMMA]
        if stable:
            return alpha, k
        scale = memory[j, M_STEP_ALPHA]
        if memory[j, M_FALL_VX] >= 0.0:
            return alpha + scale * theta[r, T_FORWARD_ALPHA], k + scale * theta[r, T_FORWARD_STIFFNESS]
        return alpha + scale * theta[r, T_BACKWARD_ALPHA], k + scale * theta[r, T_BACKWARD_STIFFNESS]
    _start(theta, r, memory, j)
    if delta < 0.0:
        memory[j, M_DIR_ALPHA] = -memory[j, M_DIR_ALPHA]
        memory[j, M_DIR_STIFFNESS] = -memory[j, M_DIR_STIFFNESS]
        if code == ADAPTIVE:
            memory[j, M_STEP_ALPHA] = memory[j, M_STEP_ALPHA] * theta[r, T_ETA_MINUS]
            memory[j, M_STEP_STIFFNESS] = memory[j, M_STEP_STIFFNESS] * theta[r, T_ETA_MINUS]
            memory[j, M_LAST] = -1.0
    elif code == ADAPTIVE:
        if memory[j, M_LAST] > 0.0:
            memory[j, M_STEP_ALPHA] = min(memory[j, M_STEP_ALPHA] * theta[r, T_ETA_PLUS], ADAPTIVE_MAX_ALPHA)
            memory[j, M_STEP_STIFFNESS] = min(memory[j, M_STEP_STIFFNESS] * theta[r, T_ETA_PLUS],
                                              ADAPTIVE_MAX_STIFFNESS)
        memory[j, M_LAST] = 1.0
    return (alpha + memory[j, M_DIR_ALPHA] * memory[j, M_STEP_ALPHA],
            k + memory[j, M_DIR_STIFFNESS] * memory[j, M_STEP_STIFFNESS])
