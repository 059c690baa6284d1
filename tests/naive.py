"""Slow, readable pure-Python references: the paper's Euler episode (§2.1), the exact episode with
scipy's ``solve_ivp``, and lifetimes with the paper's rules (§2.2) on either.

Written straight from the conventions, independently of the compiled kernels;
the Euler kernel must agree with them bit for bit, the exact one within tolerance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp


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
    foot: float | None = None
    duration: float = 0.0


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
            return NaiveEpisode(True, x, step, touchdowns, x, y, vx, vy, path, foot, step * dt)
        if in_stance:
            if leg_length(x - foot, y) >= l0:
                in_stance = False
        elif previous_y > touchdown_height >= y:
            in_stance = True
            touchdowns += 1
            foot = x + l0 * math.cos(alpha)
    return NaiveEpisode(False, x, n_steps, touchdowns, x, y, vx, vy, path, foot, n_steps * dt)


def naive_height(ground, cells, x):
    """h(x) of a Ground, m, written from its docstring: 0 left of X (and of x = 0 for rough ground)."""
    if ground.kind == "flat":
        return 0.0
    start = 0.0 if ground.kind == "rough" else ground.step_x
    if not x >= start:
        return 0.0
    if ground.kind == "step":
        return ground.step_height
    if ground.kind == "stairs":
        return ground.step_height * (float(math.floor((x - start) / ground.step_length)) + 1.0)
    segment = (x - start) / ground.segment
    last = len(cells) - 1
    return float(cells[last if not segment < last else int(segment)])  # past the last cell: the last height


def naive_ground_episode(alpha_deg, k, height, m=80.0, l0=1.0, g=9.81, dt=0.001, n_steps=10000,
                         x=0.0, y=1.0, vx=5.0, vy=0.0) -> NaiveEpisode:
    """:func:`naive_euler_episode` over the ground ``height(x)`` (docs/conventions.md, issue 13)."""
    alpha = alpha_deg * (math.pi / 180.0)
    tip_below_body = l0 * math.sin(alpha)  # the leg's tip is this far below the body in flight
    tip_ahead = l0 * math.cos(alpha)  # and this far ahead of it
    in_stance = False
    foot = foot_height = None
    touchdowns = 0
    path = 0.0
    for step in range(1, n_steps + 1):
        if in_stance:
            leg = leg_length(x - foot, y - foot_height)
            push = (k / m) * (l0 - leg) / leg
            ax, ay = push * (x - foot), push * (y - foot_height) - g
        else:
            ax, ay = 0.0, -g
        previous_x, previous_y = x, y
        path += abs(dt * vx)
        x, y, vx, vy = x + dt * vx, y + dt * vy, vx + dt * ax, vy + dt * ay
        if y < height(x):
            return NaiveEpisode(True, x, step, touchdowns, x, y, vx, vy, path, foot, step * dt)
        if in_stance:
            if leg_length(x - foot, y - foot_height) >= l0:
                in_stance = False
        else:
            tip_before = previous_y - tip_below_body
            tip_after = y - tip_below_body
            if tip_before > height(previous_x + tip_ahead) and tip_after <= height(x + tip_ahead):
                in_stance = True
                touchdowns += 1
                foot = x + tip_ahead
                foot_height = height(foot)
    return NaiveEpisode(False, x, n_steps, touchdowns, x, y, vx, vy, path, foot, n_steps * dt)


def naive_distance(ep: NaiveEpisode, distance: str, vx0: float) -> float:
    """D of an episode under each reading of "the distance the SLIP model has traveled"."""
    if distance == "path_length":
        return ep.path
    if distance == "nominal":
        return vx0 * ep.duration
    if not ep.fell:
        return ep.x
    if distance == "foot_x" and ep.foot is not None:
        return ep.foot
    if distance == "abs_body_x":
        return abs(ep.x)
    return ep.x


def naive_change(rule, better, delta, opt, fixed_scale, unfixed_scale):
    """Signed parameter change of one rule set after one episode (§2.2, Eq. 1)."""
    increase = better if rule.increase else not better
    fixed = rule.increase_fixed if increase else rule.decrease_fixed
    if fixed:
        if opt["amount_pairing"] == "better_worse":
            amount = rule.r4 if better else rule.r5
        else:
            amount = rule.r4 if increase else rule.r5
        amount *= fixed_scale
    else:
        d = abs(delta) if opt["eq1_denominator"] == "abs" else delta
        with np.errstate(divide="ignore"):
            amount = float(np.float64(rule.r4) / np.float64(2.0 + d)) * unfixed_scale
    return amount if increase else -amount


def naive_lifetime(alpha0, k0, angle_rule, stiffness_rule, interp, params, exact=False, noise=None,
                   world=None, hold_stable=False):
    """A lifetime written straight from §2.2 and the interpretation; returns (end, log rows).

    Episodes are :func:`naive_euler_episode`, or with ``exact`` :func:`naive_exact_episode`.
    ``noise(i)``, if given, is added to episode i's D before the learner sees it (sensing noise).
    ``world(i)``, if given, is episode i's (height function, leg stiffness factor, added mass in kg):
    the episode is :func:`naive_ground_episode` with stiffness k·factor and mass m + added mass.
    With ``hold_stable`` a stable episode that does not end the lifetime changes neither α nor k.
    """
    opt = interp.to_dict()
    angle_scale = 180.0 / math.pi if opt["angle_unit"] == "radians" else 1.0
    k_fixed = interp.stiffness_factor
    k_unfixed = k_fixed if opt["unfixed_scaling"] == "all" else 1.0
    kw = dict(m=params.mass, l0=params.rest_length, g=params.gravity, dt=params.dt, n_steps=params.n_steps,
              x=params.x0, y=params.y0, vx=params.vx0, vy=params.vy0)
    alpha, k, previous = alpha0, k0, 0.0
    log = []
    stable = False
    for i in range(interp.max_episodes):
        if world is not None:
            height, factor, added = world(i)
            ep = naive_ground_episode(alpha, k * factor, height, **dict(kw, m=kw["m"] + added))
        elif exact:
            ep = naive_exact_episode(alpha, k, params)
        else:
            ep = naive_euler_episode(alpha, k, **kw)
        distance = naive_distance(ep, opt["distance"], params.vx0)
        if noise is not None:
            distance = distance + noise(i)
        stable = not ep.fell
        has_delta = not (i == 0 and opt["first_delta"] == "skip")
        delta = distance - previous if has_delta else float("nan")
        log.append((alpha, k, distance, delta, 1.0 if stable else 0.0))
        if stable and opt["success"] == "first_stable":
            return "success", log
        if i == interp.max_episodes - 1:
            break
        previous = distance
        if not has_delta or (hold_stable and stable):
            continue
        if delta > 0:
            better = True
        elif delta < 0:
            better = False
        elif opt["zero_delta"] == "hold":
            continue
        else:
            better = opt["zero_delta"] == "better"
        angle_turn = stiffness_turn = True
        if opt["joint_update"] == "alternating" and angle_rule and stiffness_rule:
            angle_turn, stiffness_turn = i % 2 == 0, i % 2 == 1
        if angle_rule and angle_turn:
            alpha = alpha + naive_change(angle_rule, better, delta, opt, angle_scale, angle_scale)
        if stiffness_rule and stiffness_turn:
            k = k + naive_change(stiffness_rule, better, delta, opt, k_fixed, k_unfixed)
        if not (interp.alpha_min <= alpha <= interp.alpha_max) or not (0.0 < k < math.inf):
            return "unsuitable", log
    return ("success" if stable and opt["success"] == "final_stable" else "exhausted"), log


def reference_events(alpha, k, params, t_end):
    """Slow, readable reference: both phases with scipy's solve_ivp (DOP853) and its event finder.

    With the conventions of docs/conventions.md: a touchdown needs the body
    strictly above l0·sin α before it (a flight that starts at or below that
    height and does not rise keeps falling), a leg that would not compress
    at touchdown lifts off at once (a stance of zero length), and lift-off is
    the first crossing l ↑ l0 after touchdown, not touchdown itself.
    """
    m, l0, g = params.mass, params.rest_length, params.gravity
    y_td = params.touchdown_height(alpha)
    s = np.array([params.x0, params.y0, params.vx0, params.vy0])
    t = 0.0
    events = []
    tol = dict(method="DOP853", rtol=1e-12, atol=1e-12)
    while t < t_end:
        def flight(_t, u):
            return [u[2], u[3], 0.0, -g]

        def touch(_t, u):
            return u[1] - y_td
        touch.terminal, touch.direction = True, -1.0

        def ground(_t, u):
            return u[1]
        ground.terminal, ground.direction = True, -1.0
        can_touch = s[1] > y_td or s[3] > 0.0
        # short steps: a flight polynomial in t lets the solver take steps so long that it steps over
        # a brief rise above l0·sin α and back (two crossings in one step, no sign change to see)
        sol = solve_ivp(flight, (t, t_end), s, events=[touch, ground] if can_touch else [ground], max_step=1e-3,
                        **tol)
        t, s = sol.t[-1], sol.y[:, -1]
        if sol.status != 1:
            break
        if sol.t_events[-1].size:
            events.append(("fall", t, *s))
            break
        s[1] = y_td  # the event's root, up to the solver's tolerance; exactly the height it stands for
        events.append(("touchdown", t, *s))
        foot = s[0] + l0 * math.cos(math.radians(alpha))
        if (s[0] - foot) * s[2] + s[1] * s[3] >= 0.0:
            events.append(("liftoff", t, *s))
            continue

        def stance(_t, u):
            dx, y = u[0] - foot, u[1]
            leg = math.hypot(dx, y)
            f = k / m * (l0 - leg) / leg
            return [u[2], u[3], f * dx, f * y - g]

        t_touch, ldot = t, ((s[0] - foot) * s[2] + s[1] * s[3]) / l0

        def liftoff(t_, u, t_touch=t_touch, ldot=ldot):
            # (l − l0)/(t − t_touch): the same sign as l − l0, without the root at touchdown itself,
            # which a short stance inside the solver's first step would otherwise find
            if t_ <= t_touch:
                return ldot
            return (math.hypot(u[0] - foot, u[1]) - l0) / (t_ - t_touch)
        liftoff.terminal, liftoff.direction = True, 1.0
        sol = solve_ivp(stance, (t, t_end), s, events=[liftoff, ground], **tol)
        t, s = sol.t[-1], sol.y[:, -1]
        if sol.status != 1:
            break
        if sol.t_events[1].size:
            events.append(("fall", t, *s))
            break
        events.append(("liftoff", t, *s))
    return events


def naive_exact_episode(alpha_deg, k, params) -> NaiveEpisode:
    """The exact episode from :func:`reference_events`, as the record the learner reads."""
    events = reference_events(alpha_deg, k, params, params.duration)
    fell = bool(events) and events[-1][0] == "fall"
    if fell:
        t, x, y, vx, vy = events[-1][1:]
    else:  # stable: the state at t = duration, in the phase the last event began
        t, x, y, vx, vy = _state_at_end(alpha_deg, k, params, events)
    touchdowns = sum(e[0] == "touchdown" for e in events)
    foot = None
    for e in events:
        if e[0] == "touchdown":
            foot = e[2] + params.rest_length * math.cos(math.radians(alpha_deg))
    return NaiveEpisode(fell, x, 0, touchdowns, x, y, vx, vy, float("nan"), foot, t)


def _state_at_end(alpha_deg, k, params, events):
    """Integrate from the last event (or the start) to t = duration in the phase it began."""
    m, l0, g = params.mass, params.rest_length, params.gravity
    if not events:
        t0, s = 0.0, [params.x0, params.y0, params.vx0, params.vy0]
        stance = False
    else:
        t0, s = events[-1][1], list(events[-1][2:])
        stance = events[-1][0] == "touchdown"
    if t0 >= params.duration:
        return (t0, *s)
    if not stance:
        u = params.duration - t0
        return params.duration, s[0] + s[2] * u, s[1] + s[3] * u - 0.5 * g * u * u, s[2], s[3] - g * u
    foot = s[0] + l0 * math.cos(math.radians(alpha_deg))

    def stance_rhs(_t, u):
        dx, y = u[0] - foot, u[1]
        leg = math.hypot(dx, y)
        f = k / m * (l0 - leg) / leg
        return [u[2], u[3], f * dx, f * y - g]
    sol = solve_ivp(stance_rhs, (t0, params.duration), s, method="DOP853", rtol=1e-12, atol=1e-12)
    return (params.duration, *sol.y[:, -1])


def reference_ground_events(alpha, k, params, height, t_end):
    """:func:`reference_events` over the ground ``height(x)``, with solve_ivp's event finder.

    The events are the kernels' (docs/conventions.md): a touchdown when the
    leg's tip (x + l0·cos α, y − l0·sin α) descends through the ground under
    it, h(x + l0·cos α) (also where h jumps up under it), a fall when the body
    descends through h(x), a lift-off when the leg is back at l0; in stance
    the foot stands at (x_f, h(x_f)). Jumps of h are sign changes too, which
    the finder brackets like any other.
    """
    m, l0, g = params.mass, params.rest_length, params.gravity
    y_td = params.touchdown_height(alpha)
    dx_tip = l0 * math.cos(math.radians(alpha))
    s = np.array([params.x0, params.y0, params.vx0, params.vy0])
    t = 0.0
    events = []
    tol = dict(method="DOP853", rtol=1e-12, atol=1e-12)
    while t < t_end:
        def flight(_t, u):
            return [u[2], u[3], 0.0, -g]

        def touch(_t, u):
            return u[1] - y_td - height(u[0] + dx_tip)
        touch.terminal, touch.direction = True, -1.0

        def ground(_t, u):
            return u[1] - height(u[0])
        ground.terminal, ground.direction = True, -1.0
        sol = solve_ivp(flight, (t, t_end), s, events=[touch, ground], max_step=1e-3, **tol)
        t, s = sol.t[-1], sol.y[:, -1]
        if sol.status != 1:
            break
        if sol.t_events[1].size:
            events.append(("fall", t, *s))
            break
        foot = s[0] + dx_tip
        # where the tip meets a step's face the finder's root may lie a hair before the edge: the foot
        # stands on the ground it meets, just past the root in the direction of motion
        foot_y = height(foot + math.copysign(1e-9, s[2]))
        events.append(("touchdown", t, *s))
        leg0 = math.hypot(s[0] - foot, s[1] - foot_y)
        ldot = ((s[0] - foot) * s[2] + (s[1] - foot_y) * s[3]) / leg0
        at_rest = leg0 >= l0 * (1 - 1e-9)
        if at_rest and ldot >= 0.0:
            events.append(("liftoff", t, *s))
            continue

        def stance(_t, u):
            dx, dy = u[0] - foot, u[1] - foot_y
            leg = math.hypot(dx, dy)
            f = k / m * (l0 - leg) / leg
            return [u[2], u[3], f * dx, f * dy - g]

        t_touch = t

        def liftoff(t_, u, t_touch=t_touch, ldot=ldot, at_rest=at_rest):
            r = math.hypot(u[0] - foot, u[1] - foot_y) - l0
            if not at_rest:
                return r
            if t_ <= t_touch:
                return ldot
            return r / (t_ - t_touch)
        liftoff.terminal, liftoff.direction = True, 1.0
        sol = solve_ivp(stance, (t, t_end), s, events=[liftoff, ground], **tol)
        t, s = sol.t[-1], sol.y[:, -1]
        if sol.status != 1:
            break
        if sol.t_events[1].size:
            events.append(("fall", t, *s))
            break
        events.append(("liftoff", t, *s))
    return events


def naive_family_lifetime(alpha0, k0, name, values, interp, params):
    """A lifetime of a built-in family's candidate (issue 14), written from docs/learners.md on
    :func:`naive_euler_episode`; returns (end, log rows) as :func:`naive_lifetime`.

    direction: keep the directions after ΔD ≥ 0 (or no ΔD), reverse both after ΔD < 0, then step.
    adaptive: the same, steps ×η+ (capped at 20° and 20,000 N/m) after an improvement that follows an
    improvement, ×η− after a worsening. fall: after a fall, add the forward (vx ≥ 0 at the end) or
    backward changes times γ^e, γ^e the running product of γ from 1; stable episodes change nothing.
    """
    opt = interp.to_dict()
    kw = dict(m=params.mass, l0=params.rest_length, g=params.gravity, dt=params.dt, n_steps=params.n_steps,
              x=params.x0, y=params.y0, vx=params.vx0, vy=params.vy0)
    alpha, k, previous = alpha0, k0, 0.0
    dirs = [1.0 if values.get("first_alpha") == "increase" else -1.0,
            1.0 if values.get("first_stiffness") == "increase" else -1.0]
    steps = [values.get("step_alpha"), values.get("step_stiffness")]
    last_better = False
    scale = None
    log = []
    stable = False
    for i in range(interp.max_episodes):
        ep = naive_euler_episode(alpha, k, **kw)
        distance = naive_distance(ep, opt["distance"], params.vx0)
        stable = not ep.fell
        has_delta = not (i == 0 and opt["first_delta"] == "skip")
        delta = distance - previous if has_delta else float("nan")
        log.append((alpha, k, distance, delta, 1.0 if stable else 0.0))
        if stable and opt["success"] == "first_stable":
            return "success", log
        if i == interp.max_episodes - 1:
            break
        previous = distance
        if name == "fall":
            scale = 1.0 if scale is None else scale * values["gamma"]
            if not stable:
                side = "forward" if ep.vx >= 0.0 else "backward"
                alpha = alpha + scale * values[f"{side}_alpha"]
                k = k + scale * values[f"{side}_stiffness"]
        else:
            if delta < 0.0:
                dirs = [-dirs[0], -dirs[1]]
                if name == "adaptive":
                    steps = [steps[0] * values["eta_minus"], steps[1] * values["eta_minus"]]
                    last_better = False
            elif name == "adaptive":
                if last_better:
                    steps = [min(steps[0] * values["eta_plus"], 20.0), min(steps[1] * values["eta_plus"], 20000.0)]
                last_better = True
            alpha = alpha + dirs[0] * steps[0]
            k = k + dirs[1] * steps[1]
        if not (interp.alpha_min <= alpha <= interp.alpha_max) or not (0.0 < k < math.inf):
            return "unsuitable", log
    return ("success" if stable and opt["success"] == "final_stable" else "exhausted"), log


@dataclass
class NaiveStride:
    """One stride of the apex return map, from an independent polar-coordinate stance."""

    end: str  # "apex", "fall", "no_touchdown", "liftoff_down", "backwards", "no_liftoff"
    next_height: float = math.nan
    next_speed: float = math.nan
    time: float = math.nan
    liftoff_vx: float = math.nan
    liftoff_vy: float = math.nan


def naive_stride(alpha_deg, k, y, energy, m=80.0, l0=1.0, g=9.81, t_max=10.0) -> NaiveStride:
    """Apex (height y, energy E) to the next apex, the stance in polar coordinates about the foot.

    The leg makes the angle θ with the +x axis (touchdown: θ = π − α, the foot
    ahead of the body) and has length r; the stance obeys
    r̈ = r·θ̇² − g·sin θ + (k/m)(l0 − r) and r·θ̈ = −2·ṙ·θ̇ − g·cos θ, solved
    with ``solve_ivp`` (DOP853, rtol = atol = 1e-13); lift-off is r = l0
    rising, a fall r·sin θ = 0.
    """
    vx = math.sqrt(2.0 * (energy / m - g * y))
    alpha = math.radians(alpha_deg)
    y_td = l0 * math.sin(alpha)
    if not y > y_td:
        return NaiveStride("no_touchdown")
    t_fly = math.sqrt(2.0 * (y - y_td) / g)
    vy = -g * t_fly
    th = math.pi - alpha
    er, et = (math.cos(th), math.sin(th)), (-math.sin(th), math.cos(th))
    rdot = vx * er[0] + vy * er[1]
    if rdot >= 0.0:
        return NaiveStride("liftoff_down", time=t_fly)
    w = k / m

    def rhs(_, s):
        r, theta, rd, thd = s
        return [rd, thd, r * thd * thd - g * math.sin(theta) + w * (l0 - r),
                (-2.0 * rd * thd - g * math.cos(theta)) / r]

    def liftoff(_, s):
        return s[0] - l0
    liftoff.terminal, liftoff.direction = True, 1.0

    def fall(_, s):
        return s[0] * math.sin(s[1])
    fall.terminal, fall.direction = True, -1.0

    sol = solve_ivp(rhs, (0.0, t_max), [l0, th, rdot, (vx * et[0] + vy * et[1]) / l0], method="DOP853",
                    rtol=1e-13, atol=1e-13, events=(liftoff, fall))
    if sol.t_events[1].size:
        return NaiveStride("fall", time=t_fly + float(sol.t_events[1][0]))
    if not sol.t_events[0].size:
        return NaiveStride("no_liftoff")
    r, theta, rd, thd = sol.y_events[0][0]
    t = t_fly + float(sol.t_events[0][0])
    vx_lo = rd * math.cos(theta) - r * thd * math.sin(theta)
    vy_lo = rd * math.sin(theta) + r * thd * math.cos(theta)
    if vy_lo <= 0.0:
        return NaiveStride("liftoff_down", time=t, liftoff_vx=vx_lo, liftoff_vy=vy_lo)
    if vx_lo <= 0.0:
        return NaiveStride("backwards", time=t, liftoff_vx=vx_lo, liftoff_vy=vy_lo)
    return NaiveStride("apex", r * math.sin(theta) + vy_lo * vy_lo / (2.0 * g), vx_lo, t + vy_lo / g, vx_lo, vy_lo)


def naive_viability_kernel(ok: np.ndarray, cell: np.ndarray) -> np.ndarray:
    """The viability kernel of a cell transition map, by the definition, one state at a time.

    ``ok[s, a]``: the stride from state s under action a succeeds, landing in
    state ``cell[s, a]``. Start from every state; drop a state while no action
    leads from it to a state still kept; stop when a full pass drops none.
    """
    n_states, n_actions = ok.shape
    keep = [True] * n_states
    changed = True
    while changed:
        changed = False
        for s in range(n_states):
            if keep[s] and not any(ok[s, a] and keep[cell[s, a]] for a in range(n_actions)):
                keep[s] = False
                changed = True
    return np.array(keep)
