"""Tests of the exact (continuous-time) SLIP integrator, slipadapt.kernels.exact (§2.1)."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from naive import reference_events

from slipadapt.kernels import exact as exact_mod
from slipadapt.kernels.euler import euler_episode
from slipadapt.kernels.exact import ExactRun, exact_episode
from slipadapt.kernels.layout import (
    N_OUT,
    O_DISTANCE,
    O_DURATION,
    O_FOOT_X,
    O_STANCE,
    O_STANCE_PHASES,
    O_STEPS,
    O_VX,
    O_VY,
    O_X,
    O_Y,
    T_PHASE,
    T_TIME,
    T_VX,
    T_VY,
    T_X,
    T_Y,
)
from slipadapt.model.params import SLIPParams
from slipadapt.model.status import PHASE_FLIGHT, PHASE_STANCE, EpisodeEnd

P = SLIPParams()
TIME = int(EpisodeEnd.TIME)
FALL = int(EpisodeEnd.FALL)
GUARD_TOL = 1e-9
ENERGY_RTOL = 1e-8


def run(alpha, k, params=P, record=False):
    out = np.full(N_OUT, -12345.0)
    res = exact_episode(alpha, k, params.as_array(), out, record=record)
    return res, out


def energy(params, k, x, y, vx, vy, foot_x=None):
    """Mechanical energy (J); spring term when ``foot_x`` is given (stance)."""
    e = 0.5 * params.mass * (vx * vx + vy * vy) + params.mass * params.gravity * y
    if foot_x is not None:
        leg = math.hypot(x - foot_x, y)
        e += 0.5 * k * (params.rest_length - leg) ** 2
    return e


def start_energy(params):
    return energy(params, 0.0, params.x0, params.y0, params.vx0, params.vy0)


def foot_of(params, alpha, x):
    return x + params.rest_length * math.cos(math.radians(alpha))


def max_energy_error(params, alpha, k, res, out):
    """Largest relative energy error over events, trajectory rows and final state."""
    e0 = start_energy(params)
    errs = []
    foot = None
    for kind, t, x, y, vx, vy in res.events:
        if kind == "touchdown":
            foot = foot_of(params, alpha, x)
        elif kind == "liftoff":
            foot = None
        errs.append(energy(params, k, x, y, vx, vy, foot))
    foot_end = out[O_FOOT_X] if out[O_STANCE] else None
    errs.append(energy(params, k, out[O_X], out[O_Y], out[O_VX], out[O_VY], foot_end))
    if res.trajectory is not None:
        td = [(t, foot_of(params, alpha, x)) for kind, t, x, *_ in res.events
              if kind == "touchdown"]
        td_t = np.array([t for t, _ in td])
        for row in res.trajectory:
            f = None
            if row[T_PHASE] == PHASE_STANCE:
                f = td[int(np.searchsorted(td_t, row[T_TIME], side="right")) - 1][1]
            errs.append(energy(params, k, row[T_X], row[T_Y], row[T_VX], row[T_VY], f))
    return max(abs(e - e0) for e in errs) / abs(e0)


def check_events(params, alpha, k, res, out):
    """Guards, ordering and alternation of the events, and consistency with ``out``."""
    l0 = params.rest_length
    y_td = params.touchdown_height(alpha)
    kinds = [e[0] for e in res.events]
    times = [e[1] for e in res.events]
    assert times == sorted(times)
    assert all(0.0 <= t <= params.duration for t in times)
    expected = "touchdown"
    foot = None
    for kind, t, x, y, vx, vy in res.events:
        if kind == "fall":
            assert abs(y) <= GUARD_TOL
            continue
        assert kind == expected
        if kind == "touchdown":
            assert abs(y - y_td) <= GUARD_TOL
            assert vy < 0.0
            foot = foot_of(params, alpha, x)
            assert abs(math.hypot(x - foot, y) - l0) <= 1e-12
            expected = "liftoff"
        else:
            assert abs(math.hypot(x - foot, y) - l0) <= GUARD_TOL
            expected = "touchdown"
    if res.status == FALL:
        assert kinds[-1] == "fall" and kinds.count("fall") == 1
    else:
        assert res.status == TIME
        assert "fall" not in kinds
        assert out[O_DURATION] == params.duration
        assert out[O_Y] > 0.0
    assert out[O_STANCE_PHASES] == kinds.count("touchdown")
    assert out[O_DISTANCE] == out[O_X]
    contacts = [kd for kd in kinds if kd != "fall"]
    in_stance = bool(contacts) and contacts[-1] == "touchdown"
    assert out[O_STANCE] == (1.0 if in_stance else 0.0)
    if foot is None:
        assert math.isnan(out[O_FOOT_X])
    else:
        assert out[O_FOOT_X] == pytest.approx(foot, abs=1e-12)
    if res.status == FALL:
        _, t, x, y, vx, vy = res.events[-1]
        assert (out[O_DURATION], out[O_X], out[O_Y], out[O_VX], out[O_VY]) == (t, x, y, vx, vy)


# ---------------------------------------------------------------- reference

@pytest.mark.parametrize("alpha, k", [(68.0, 20000.0), (40.0, 10000.0), (60.0, 35000.0)])
def test_agrees_with_solve_ivp_reference(alpha, k):
    params = SLIPParams(duration=2.0)
    res, out = run(alpha, k, params)
    ref = reference_events(alpha, k, params, params.duration)
    assert [e[0] for e in res.events] == [e[0] for e in ref]
    for got, want in zip(res.events, ref):
        np.testing.assert_allclose(got[1:], want[1:], rtol=0, atol=1e-8)


# ---------------------------------------------------------------- energy

def test_energy_conserved_stable_gait():
    res, out = run(68.0, 20000.0, record=True)
    assert res.status == TIME
    assert out[O_DURATION] == P.duration
    assert out[O_STANCE_PHASES] > 20
    assert max_energy_error(P, 68.0, 20000.0, res, out) <= ENERGY_RTOL


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(alpha=st.floats(5.0, 175.0), k=st.floats(1000.0, 80000.0))
def test_energy_conserved_random(alpha, k):
    res, out = run(alpha, k, record=True)
    assert max_energy_error(P, alpha, k, res, out) <= ENERGY_RTOL
    check_events(P, alpha, k, res, out)


@pytest.mark.parametrize("alpha, k", [(68.0, 20000.0), (70.0, 30000.0), (66.0, 15000.0)])
def test_energy_conserved_grid_points(alpha, k):
    res, out = run(alpha, k)
    assert max_energy_error(P, alpha, k, res, out) <= ENERGY_RTOL


# ---------------------------------------------------------------- guards

@settings(max_examples=40, deadline=None)
@given(alpha=st.floats(1.0, 179.0), k=st.floats(500.0, 100000.0),
       vx0=st.floats(-6.0, 8.0), y0=st.floats(0.2, 2.0), vy0=st.floats(-3.0, 3.0))
def test_event_guards_random_starts(alpha, k, vx0, y0, vy0):
    params = SLIPParams(duration=3.0, vx0=vx0, y0=y0, vy0=vy0)
    res, out = run(alpha, k, params)
    check_events(params, alpha, k, res, out)


def test_event_guards_stable_gait():
    res, out = run(68.0, 20000.0)
    check_events(P, 68.0, 20000.0, res, out)
    kinds = [e[0] for e in res.events]
    assert kinds[:4] == ["touchdown", "liftoff", "touchdown", "liftoff"]


def test_touchdown_at_rest_length():
    for alpha, k in [(68.0, 20000.0), (30.0, 5000.0), (110.0, 20000.0), (85.0, 60000.0)]:
        res, _ = run(alpha, k)
        tds = [e for e in res.events if e[0] == "touchdown"]
        assert tds
        for _, t, x, y, vx, vy in tds:
            foot = foot_of(P, alpha, x)
            assert abs(math.hypot(x - foot, y) - P.rest_length) <= 1e-12


# ---------------------------------------------------------------- flight

def test_vertical_leg_never_touches_down_and_falls():
    res, out = run(90.0, 20000.0, record=True)
    assert res.status == FALL
    assert [e[0] for e in res.events] == ["fall"]
    t_fall = math.sqrt(2.0 * P.y0 / P.gravity)
    assert res.events[0][1] == pytest.approx(t_fall, rel=1e-14)
    assert out[O_DURATION] == pytest.approx(t_fall, rel=1e-14)
    assert out[O_STANCE_PHASES] == 0 and out[O_STEPS] == 0 and out[O_STANCE] == 0.0
    assert math.isnan(out[O_FOOT_X])
    assert out[O_X] == pytest.approx(P.vx0 * t_fall, rel=1e-14)
    traj = res.trajectory
    assert np.all(traj[:, T_PHASE] == PHASE_FLIGHT)
    t = traj[:, T_TIME]
    np.testing.assert_allclose(traj[:, T_Y], P.y0 - 0.5 * P.gravity * t * t, rtol=0, atol=1e-14)
    np.testing.assert_allclose(traj[:, T_X], P.vx0 * t, rtol=0, atol=1e-14)
    np.testing.assert_allclose(traj[:, T_VY], -P.gravity * t, rtol=0, atol=1e-14)


def test_flight_phases_are_exact_parabolas():
    alpha, k = 68.0, 20000.0
    res, out = run(alpha, k, record=True)
    g, y_td = P.gravity, P.touchdown_height(alpha)
    traj = res.trajectory
    ev = res.events
    pairs = [(ev[i], ev[i + 1]) for i in range(len(ev) - 1)
             if ev[i][0] == "liftoff" and ev[i + 1][0] == "touchdown"]
    assert len(pairs) > 10
    for (_, t0, x0, y0, vx0, vy0), (_, t1, x1, y1, vx1, vy1) in pairs:
        # Touchdown time: the later real root of y0 + vy0 τ − g τ²/2 = y_td.
        tau = max(np.roots([-0.5 * g, vy0, y0 - y_td]).real)
        assert t1 - t0 == pytest.approx(tau, rel=1e-12, abs=1e-14)
        assert x1 == pytest.approx(x0 + vx0 * tau, rel=1e-13)
        assert vx1 == vx0
        assert vy1 == pytest.approx(vy0 - g * tau, abs=1e-12)
        rows = traj[(traj[:, T_TIME] > t0) & (traj[:, T_TIME] < t1)]
        assert np.all(rows[:, T_PHASE] == PHASE_FLIGHT)
        u = rows[:, T_TIME] - t0
        np.testing.assert_allclose(rows[:, T_Y], y0 + vy0 * u - 0.5 * g * u * u, atol=1e-13)
        np.testing.assert_allclose(rows[:, T_X], x0 + vx0 * u, atol=1e-12)
        apex = y0 + vy0 * vy0 / (2.0 * g)
        assert rows[:, T_Y].max() <= apex + 1e-13
        assert rows[:, T_Y].max() >= apex - 0.5 * g * P.dt ** 2
        # Apex height from energy: all of the vertical kinetic energy to height.
        e = energy(P, k, x0, y0, vx0, vy0)
        assert apex == pytest.approx((e - 0.5 * P.mass * vx0 ** 2) / (P.mass * g), rel=1e-12)


def test_start_below_touchdown_height_rising_touches_down_on_the_way_down():
    alpha = 68.0
    y_td = P.touchdown_height(alpha)
    params = SLIPParams(y0=0.5, vy0=3.0)
    res, _ = run(alpha, 20000.0, params)
    kind, t, *_ = res.events[0]
    assert kind == "touchdown"
    g = params.gravity
    want = (params.vy0 + math.sqrt(params.vy0 ** 2 + 2 * g * (params.y0 - y_td))) / g
    assert t == pytest.approx(want, rel=1e-13)


def test_start_below_touchdown_height_never_above_keeps_falling():
    params = SLIPParams(y0=0.5, vy0=1.0)  # apex 0.551 m < l0 sin 68° = 0.927 m
    res, out = run(68.0, 20000.0, params)
    assert res.status == FALL and [e[0] for e in res.events] == ["fall"]
    g = params.gravity
    want = (params.vy0 + math.sqrt(params.vy0 ** 2 + 2 * g * params.y0)) / g
    assert res.events[0][1] == pytest.approx(want, rel=1e-14)


def test_start_at_touchdown_height_at_rest_falls():
    # y0 exactly at l0 sin α and vy0 = 0: not strictly above before, no touchdown.
    alpha = 30.0
    params = SLIPParams(y0=SLIPParams().touchdown_height(alpha))
    res, _ = run(alpha, 20000.0, params)
    assert [e[0] for e in res.events] == ["fall"]


def test_lift_off_below_touchdown_height_then_falls():
    alpha = 40.0
    res, out = run(alpha, 10000.0)
    check_events(P, alpha, 10000.0, res, out)
    assert res.status == FALL
    assert res.events[-2][0] == "liftoff"
    _, t, x, y, vx, vy = res.events[-2]
    assert y < P.touchdown_height(alpha) and vy < 0.0


def test_zero_length_stance_when_leg_does_not_compress():
    # α = 120° puts the foot behind the body; at 5 m/s the leg lengthens at once.
    alpha = 120.0
    res, out = run(alpha, 20000.0)
    kinds = [e[0] for e in res.events]
    assert kinds == ["touchdown", "liftoff", "fall"]
    assert res.events[0][1:] == res.events[1][1:]
    assert res.status == FALL and out[O_STEPS] == 0
    oe = np.empty(N_OUT)
    assert euler_episode(alpha, 20000.0, P.as_array(), P.n_steps, oe) == FALL


def test_start_below_ground_is_a_fall_at_zero():
    params = SLIPParams(y0=-0.1)
    res, out = run(68.0, 20000.0, params)
    assert res.status == FALL and res.events == [("fall", 0.0, 0.0, -0.1, 5.0, 0.0)]
    assert out[O_DURATION] == 0.0


# ---------------------------------------------------------------- records

def test_trajectory_grid_and_final_row():
    res, out = run(68.0, 20000.0, record=True)
    traj = res.trajectory
    assert isinstance(res, ExactRun)
    assert traj.shape == (P.n_steps + 1, 6)
    np.testing.assert_allclose(traj[:-1, T_TIME], np.arange(P.n_steps) * P.dt, rtol=0, atol=1e-12)
    last = traj[-1]
    assert last[T_TIME] == out[O_DURATION] == P.duration
    assert (last[T_X], last[T_Y], last[T_VX], last[T_VY]) == (
        out[O_X], out[O_Y], out[O_VX], out[O_VY])
    assert last[T_PHASE] == (PHASE_STANCE if out[O_STANCE] else PHASE_FLIGHT)
    assert set(np.unique(traj[:, T_PHASE])) == {PHASE_FLIGHT, PHASE_STANCE}
    res2, out2 = run(68.0, 20000.0)
    assert res2.trajectory is None
    assert res2.events == res.events and np.array_equal(out, out2, equal_nan=True)


def test_trajectory_of_a_fall_ends_at_the_fall():
    res, out = run(40.0, 10000.0, record=True)
    traj = res.trajectory
    t_fall = res.events[-1][1]
    assert traj[-1, T_TIME] == t_fall and traj[-1, T_Y] == out[O_Y]
    assert np.all(np.diff(traj[:, T_TIME]) > 0)
    assert np.all(traj[:-1, T_TIME] < t_fall)
    assert np.all(traj[:, T_Y] >= -GUARD_TOL)


def test_steps_counted_only_in_stance():
    res, out = run(68.0, 20000.0)
    assert out[O_STEPS] >= 2 * out[O_STANCE_PHASES]
    assert out[O_STEPS] < 100 * out[O_STANCE_PHASES]


def test_event_buffer_grows(monkeypatch):
    want, out_want = run(68.0, 20000.0)
    monkeypatch.setattr(exact_mod, "_EVENT_CAPACITY", 2)
    got, out_got = run(68.0, 20000.0)
    assert got.events == want.events and np.array_equal(out_got, out_want, equal_nan=True)


# ---------------------------------------------------------------- Euler

@pytest.mark.parametrize("alpha, k, status", [
    (68.0, 20000.0, TIME), (40.0, 10000.0, FALL), (90.0, 20000.0, FALL), (30.0, 40000.0, FALL),
])
def test_classification_agrees_with_euler(alpha, k, status):
    res, _ = run(alpha, k)
    oe = np.empty(N_OUT)
    assert res.status == status
    assert euler_episode(alpha, k, P.as_array(), P.n_steps, oe) == status


def test_euler_converges_to_exact_first_order():
    # Start just above the touchdown height, descending: Euler touches down on
    # its first step for every dt, so the touchdown offset is a smooth O(dt)
    # and not a step-quantised jitter; the run ends in the flight after one
    # stance (lift-off quantisation costs only O(dt²): the force is ~0 there).
    alpha, k = 68.0, 20000.0
    kw = dict(duration=0.3, y0=SLIPParams().touchdown_height(alpha) + 1e-6, vy0=-1.0)
    res, out = run(alpha, k, SLIPParams(**kw))
    assert [e[0] for e in res.events] == ["touchdown", "liftoff"]
    dts = [1e-3, 5e-4, 2.5e-4]
    errs = []
    oe = np.empty(N_OUT)
    for dt in dts:
        params = SLIPParams(dt=dt, **kw)
        assert euler_episode(alpha, k, params.as_array(), params.n_steps, oe) == TIME
        assert oe[O_STANCE_PHASES] == 1 and oe[O_STANCE] == 0.0
        errs.append(abs(oe[O_DISTANCE] - out[O_DISTANCE]))
    slopes = np.diff(np.log(errs)) / np.diff(np.log(dts))
    assert np.all((slopes > 0.9) & (slopes < 1.1)), slopes


# ---------------------------------------------------------------- grid

@pytest.mark.slow
def test_full_grid_fast_and_guarded():
    alphas = np.linspace(20, 90, 40)
    ks = np.linspace(2000, 60000, 40)
    p = P.as_array()
    out = np.empty(N_OUT)
    exact_episode(68.0, 20000.0, p, out)  # compile / load cache outside the timing
    t0 = time.perf_counter()
    runs = [(a, k, exact_episode(a, k, p, out), out.copy()) for a in alphas for k in ks]
    elapsed = time.perf_counter() - t0
    assert elapsed < 60.0
    stable = 0
    for a, k, res, o in runs:
        check_events(P, a, k, res, o)
        assert max_energy_error(P, a, k, res, o) <= ENERGY_RTOL
        stable += res.status == TIME
    assert 0 < stable < len(runs)


# ---------------------------------------------------------------- lifetimes under exact

@pytest.mark.parametrize("alpha, k, angle, stiffness, reading", [
    (30.0, 20000.0, "Increase, Unfixed, Fixed, 0.67, 0.23", None, "default"),
    (80.0, 20000.0, "Increase, Unfixed, Fixed, 0.67, 0.23", None, "default"),
    (55.0, 8000.0, None, "Increase, Fixed, Fixed, 0.89, 1.00", "default"),
    (45.0, 30000.0, "Increase, Unfixed, Fixed, 0.67, 0.23", "Increase, Fixed, Fixed, 0.89, 1.00", "default"),
    (40.0, 15000.0, "Decrease, Fixed, Unfixed, 0.45, 0.12", None, "literal"),
    (62.0, 25000.0, None, "Decrease, Unfixed, Fixed, 0.34, 0.56", "literal"),
])
def test_exact_lifetimes_agree_with_the_solve_ivp_reference(alpha, k, angle, stiffness, reading):
    from naive import naive_lifetime

    from slipadapt.model.interpretation import DEFAULT, PAPER_LITERAL
    from slipadapt.model.rules import RuleSet
    from slipadapt.simulation.lifetime import run_lifetime

    interp = (DEFAULT if reading == "default" else PAPER_LITERAL).replace(max_episodes=8)
    params = SLIPParams(duration=2.0)
    angle = RuleSet.parse(angle) if angle else None
    stiffness = RuleSet.parse(stiffness) if stiffness else None
    res = run_lifetime(alpha, k, angle, stiffness, interp, params, integrator="exact")
    end, log = naive_lifetime(alpha, k, angle, stiffness, interp, params, exact=True)
    assert res.end.label == end
    ref = np.array(log)
    assert res.log.shape == ref.shape
    np.testing.assert_array_equal(res.column("stable"), ref[:, 4])
    np.testing.assert_allclose(res.log[:, :4], ref[:, :4], rtol=0, atol=1e-6)
    if res.episodes > 1:  # the rule did change the parameters, from distances the two agree on
        assert not np.all(res.log[:, :2] == res.log[0, :2])


@settings(max_examples=15, deadline=None)
@given(alpha=st.floats(25.0, 85.0), k=st.floats(3000.0, 50000.0),
       angle=st.one_of(st.none(), st.integers(0, 799)), stiffness=st.one_of(st.none(), st.integers(0, 799)),
       literal=st.booleans())
def test_exact_lifetimes_agree_with_the_reference_on_random_starts_and_rules(alpha, k, angle, stiffness, literal):
    from naive import naive_lifetime

    from slipadapt.model.interpretation import DEFAULT, PAPER_LITERAL
    from slipadapt.model.rules import all_rule_sets
    from slipadapt.simulation.lifetime import run_lifetime

    rules = all_rule_sets()
    angle = rules[angle] if angle is not None else None
    stiffness = rules[stiffness] if stiffness is not None else None
    interp = (PAPER_LITERAL if literal else DEFAULT).replace(max_episodes=6)
    params = SLIPParams(duration=1.5)
    res = run_lifetime(alpha, k, angle, stiffness, interp, params, integrator="exact")
    end, log = naive_lifetime(alpha, k, angle, stiffness, interp, params, exact=True)
    assert res.end.label == end
    np.testing.assert_allclose(res.log, np.array(log), rtol=0, atol=1e-6)
