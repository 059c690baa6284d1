"""Slow, readable pure-Python reference of the paper's Euler episode (§2.1).

Written straight from the conventions, independently of the compiled kernel;
the kernel must agree with it bit for bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass
class NaiveEpisode:
    fell: bool
    distance: float
    steps: int
    touchdowns: int
    x: float
    y: float
    vx: float
    vy: float
    path: float


def leg_length(dx, dy):
    # written as the kernel writes it: x ** 2 goes through libm's pow, which
    # is not always correctly rounded, and hypot rounds differently again
    return math.sqrt(dx * dx + dy * dy)


def naive_euler_episode(alpha_deg, k, m=80.0, l0=1.0, g=9.81, dt=0.001, n_steps=10000,
                        x=0.0, y=1.0, vx=5.0, vy=0.0) -> NaiveEpisode:
    alpha = alpha_deg * (math.pi / 180.0)
    touchdown_height = l0 * math.sin(alpha)
    in_stance = False
    foot = None
    touchdowns = 0
    path = 0.0  # horizontal path length: sum of |Δx| over the steps
    for step in range(1, n_steps + 1):
        # acceleration from the old state
        if in_stance:
            leg = leg_length(x - foot, y)
            push = (k / m) * (l0 - leg) / leg  # spring force per unit mass per unit leg length
            ax, ay = push * (x - foot), push * y - g
        else:
            ax, ay = 0.0, -g
        # forward Euler: positions and velocities from the old state
        previous_y = y
        path += abs(dt * vx)
        x, y, vx, vy = x + dt * vx, y + dt * vy, vx + dt * ax, vy + dt * ay
        # phase checks on the new state
        if y < 0.0:
            return NaiveEpisode(True, x, step, touchdowns, x, y, vx, vy, path)
        if in_stance:
            if leg_length(x - foot, y) >= l0:
                in_stance = False
        elif previous_y > touchdown_height >= y:
            in_stance = True
            touchdowns += 1
            foot = x + l0 * math.cos(alpha)
    return NaiveEpisode(False, x, n_steps, touchdowns, x, y, vx, vy, path)
