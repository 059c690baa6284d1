"""Euler flight without its guards: how many steps certainly neither touch down nor fall (§2.1).

In flight the Euler step of :func:`~slipadapt.kernels.euler._step` is the
recurrence vy ← vy − c (c = Δt·g, as the step computes it), y ← y + Δt·vy,
x ← x + Δt·vx, with vx constant. In exact arithmetic on the same inputs it
has a closed form,

    vy_m = vy − m·c,    y_m = y + Δt·(m·vy − c·m(m−1)/2),

and the floating-point states stay within a bound δ of it that grows with the
number of steps (see :func:`clear_steps`). So the steps that cannot meet a
guard — a touchdown needs y_{m−1} > y_td ≥ y_m, a fall y_m < 0 — can be
counted in advance, and :func:`coast` takes them without testing either
guard. The states are the same bits as step-by-step integration: only the
tests are skipped, and only where the bound proves their outcome. Where the
bound cannot decide (a flight whose apex grazes the touchdown height, g ≤ 0,
a start below the ground), the count is smaller or zero, and the guarded
step decides.
"""

from __future__ import annotations

import math

import numba as nb

_U = 2.0**-52
"""Twice the unit roundoff of float64: a bound on the relative error of one rounded operation."""

_jit_inline = nb.njit(cache=True, error_model="numpy", inline="always")


@_jit_inline
def _height(m, y, vy, threshold, dt, c):
    """y_m − threshold (m) for the exact recurrence from (y, vy) after m steps."""
    return (y - threshold) + dt * vy * m - dt * c * (m * (m - 1.0)) * 0.5


@_jit_inline
def clear_steps(y, vy, y_td, g, dt, n_max):
    """Flight steps from (y in m, vy in m/s) that certainly neither touch down at ``y_td`` (m) nor fall.

    At most ``n_max`` (the steps left in the episode). The count is exact
    whenever the flight is clear of the guards by more than δ, a bound on
    the distance between the floating-point states and the closed form:

    * vy drifts from vy_m by at most m·u·V after m steps (u = 2⁻⁵², V a bound
      on |vy| over ``n_max`` steps), so it is certainly positive where
      vy_m > ε_v; while it is, y does not decrease, so neither guard can fire;
    * y drifts from y_m by at most m·(u·Y + u·Δt·V + Δt·ε_v) (Y a bound on
      |y|), and the closed form is evaluated within 8·u·Y; δ is twice their sum.

    After the rising steps, the steps with y_m > max(y_td, 0) + δ are clear;
    if the apex of the closed form stays below y_td − δ, no step can touch
    down and the steps with y_m > δ are clear. Returns 0 where g·Δt ≤ 0, Δt ≤ 0 or y < 0.
    """
    c = dt * g
    if not (c > 0.0 and dt > 0.0 and y >= 0.0 and n_max >= 1.0 and c < math.inf):
        return 0
    n = n_max
    v_bound = abs(vy) + n * c
    y_bound = abs(y) + dt * n * v_bound
    eps_v = 2.0 * (n * _U * v_bound + 4.0 * _U * v_bound) + 1e-300
    delta = 2.0 * (n * (_U * y_bound + _U * dt * v_bound + dt * eps_v) + 8.0 * _U * y_bound) + 1e-300
    if not delta < 1e-3 * (abs(y) + 1.0):  # too many steps for the bound to say anything useful
        return 0
    # the rising steps: vy_{m-1} > eps_v for m = 1 .. rise
    rise = 0.0
    if vy > eps_v:
        rise = min(math.ceil((vy - eps_v) / c), n)
        while rise > 0.0 and not vy - (rise - 1.0) * c > eps_v:
            rise -= 1.0
        while rise < n and vy - rise * c > eps_v:
            rise += 1.0
    a = 0.5 * dt * c
    b = dt * vy + a
    apex = y + b * b / (4.0 * a)  # the vertex of the closed form's parabola in m
    threshold = delta if apex < y_td - delta else max(y_td, 0.0) + delta
    if rise >= n or not _height(rise + 1.0, y, vy, threshold, dt, c) > 0.0:
        return int(rise)
    # past the apex y_m decreases: the last step above the threshold is the larger root, then checked
    disc = b * b + 4.0 * a * (y - threshold)
    last = math.floor((b + math.sqrt(max(disc, 0.0))) / (2.0 * a))
    last = min(max(last, rise + 1.0), n)
    while last > rise + 1.0 and not _height(last, y, vy, threshold, dt, c) > 0.0:
        last -= 1.0
    while last < n and _height(last + 1.0, y, vy, threshold, dt, c) > 0.0:
        last += 1.0
    return int(last)


@_jit_inline
def coast(x, y, vx, vy, n, g, dt):
    """``n`` flight steps of :func:`~slipadapt.kernels.euler._step` without its guards.

    The same operations in the same order; after the first step vx is a fixed
    point of vx + Δt·0 (it is not −0), so Δt·vx is computed once.
    """
    ax = 0.0
    ay = -g
    if n > 0:
        x = x + dt * vx
        y = y + dt * vy
        vx = vx + dt * ax
        vy = vy + dt * ay
        dx = dt * vx
        dvy = dt * ay
        for _ in range(n - 1):
            x = x + dx
            y = y + dt * vy
            vy = vy + dvy
    return x, y, vx, vy


@_jit_inline
def coast_pair(xa, ya, vxa, vya, xb, yb, vxb, vyb, n, g, dt):
    """:func:`coast` for two flights at once, ``n`` steps each.

    Written out rather than built from :func:`coast`, because the point is
    that the two chains of dependent additions share one loop, where they
    overlap (see :func:`~slipadapt.kernels.lanes.fly_pair` for the timing).
    """
    ax = 0.0
    ay = -g
    if n > 0:
        xa = xa + dt * vxa
        ya = ya + dt * vya
        vxa = vxa + dt * ax
        vya = vya + dt * ay
        xb = xb + dt * vxb
        yb = yb + dt * vyb
        vxb = vxb + dt * ax
        vyb = vyb + dt * ay
        dxa = dt * vxa
        dxb = dt * vxb
        dvy = dt * ay
        for _ in range(n - 1):
            xa = xa + dxa
            ya = ya + dt * vya
            vya = vya + dvy
            xb = xb + dxb
            yb = yb + dt * vyb
            vyb = vyb + dvy
    return xa, ya, vxa, vya, xb, yb, vxb, vyb
