"""A learning rule that remembers the direction of its last change (run it with ``--rule-file``).

    slipadapt success --rule-file examples/direction_rule.py:update
    slipadapt lifetime --alpha 80 --stiffness 20000 --rule-file examples/direction_rule.py

It keeps the direction of its last change of the attack angle after an
improvement (ΔD ≥ 0) and reverses it after a worsening (ΔD < 0), by a fixed
step. §3.2 of the paper asks for a rule "that would be able to distinguish
between 'left' and 'right'" of the stable region: the paper's rules decide
from the sign of ΔD alone, so from the right of the J an improvement sends
them further right. Remembering the last direction is the simplest rule that
can turn back. The stiffness is left as it is.

The contract is in docs/rules.md: ``memory`` holds 8 numbers that start at 0
in every lifetime; slot 0 keeps the direction, +1 (larger angles) or −1.
"""

STEP = 1.0
"""Change of the attack angle per episode, degrees."""


def update(alpha, stiffness, distance, delta, stable, episode, memory):
    direction = memory[0]
    if direction == 0.0:
        direction = 1.0  # no direction yet: try a larger angle first
    elif delta < 0.0:
        direction = -direction  # worse than the last episode: turn round
    memory[0] = direction
    return alpha + direction * STEP, stiffness
