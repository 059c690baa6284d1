"""The unguarded flight steps are exactly the reference steps, and never skip a guard that fires."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from slipadapt.kernels.euler import _step
from slipadapt.kernels.flight import clear_steps, coast, coast_pair

L0 = 1.0


def reference(x, y, vx, vy, y_td, g, dt, n_max):
    """Flight states by euler._step for up to n_max steps, and the first step (1-based) whose guard fires."""
    states = [(x, y, vx, vy)]
    for m in range(1, n_max + 1):
        x, y, vx, vy, _, _, _, fell, touched = _step(x, y, vx, vy, False, np.nan, L0, L0, g, dt, 1.0, y_td, 0.5)
        states.append((x, y, vx, vy))
        if fell or touched:
            return states, m
    return states, None


def heights(y, vy, g, dt, n):
    """The heights a flight passes through, as the Euler steps compute them."""
    out = [y]
    for _ in range(n):
        y, vy = y + dt * vy, vy + dt * -g
        out.append(y)
    return out


FLIGHT = st.fixed_dictionaries({
    "x": st.floats(-2.0, 50.0),
    "y": st.just(0.0) | st.floats(0.0, 3.0),
    "vx": st.just(0.0) | st.just(-0.0) | st.floats(-3.0, 8.0),
    "vy": st.just(0.0) | st.floats(-4.0, 5.0),
    "g": st.sampled_from([9.81, 1.62, 0.0, -1.0]),
    "dt": st.sampled_from([1e-3, 2.5e-4]),
    "n_max": st.integers(0, 1500),
    # where y_td sits: a height on the path (index), the path's highest point, or anywhere
    "where": st.sampled_from(["path", "apex", "free"]),
    "index": st.integers(0, 1500),
    "free": st.floats(-0.5, 3.0),
    "nudge": st.sampled_from([-2, -1, 0, 1, 2]),
})


def touchdown_height(f):
    path = heights(f["y"], f["vy"], f["g"], f["dt"], max(f["n_max"], 1))
    y_td = {"path": path[min(f["index"], len(path) - 1)], "apex": max(path), "free": f["free"]}[f["where"]]
    for _ in range(abs(f["nudge"])):
        y_td = np.nextafter(y_td, np.sign(f["nudge"]) * np.inf)
    return y_td


@settings(max_examples=400, deadline=None)
@given(f=FLIGHT)
def test_clear_steps_never_pass_a_guard_and_coast_is_the_reference(f):
    y_td = touchdown_height(f)
    states, fired = reference(f["x"], f["y"], f["vx"], f["vy"], y_td, f["g"], f["dt"], f["n_max"])
    n = clear_steps(f["y"], f["vy"], y_td, f["g"], f["dt"], float(f["n_max"]))
    assert 0 <= n <= f["n_max"]
    if fired is not None:
        assert n < fired  # the step whose guard fires is never coasted
    assert coast(f["x"], f["y"], f["vx"], f["vy"], n, f["g"], f["dt"]) == states[n]
    paired = coast_pair(f["x"], f["y"], f["vx"], f["vy"], f["x"] + 1.0, f["y"], -f["vx"], f["vy"], n, f["g"], f["dt"])
    other, _ = reference(f["x"] + 1.0, f["y"], -f["vx"], f["vy"], y_td, f["g"], f["dt"], n)
    assert paired == states[n] + other[n]


@settings(max_examples=200, deadline=None)
@given(y=st.floats(0.3, 1.5), vy=st.floats(-2.0, 3.0), below=st.floats(1e-3, 0.5), g=st.sampled_from([9.81, 1.62]))
def test_clear_steps_reach_the_step_before_an_ordinary_touchdown(y, vy, below, g):
    # a touchdown height at least 1 mm below the apex: only the guarded step itself is left
    dt = 1e-3
    apex = max(heights(y, vy, g, dt, 5000))
    y_td = apex - below
    _, fired = reference(0.0, y, 1.0, vy, y_td, g, dt, 5000)
    assert fired is not None
    assert clear_steps(y, vy, y_td, g, dt, 5000.0) >= fired - 2


def test_clear_steps_refuse_what_the_bound_cannot_decide():
    assert clear_steps(1.0, 0.0, 0.5, 0.0, 1e-3, 100.0) == 0  # no gravity: no closed-form apex
    assert clear_steps(1.0, 0.0, 0.5, 9.81, -1e-3, 100.0) == 0
    assert clear_steps(-1e-9, 0.0, 0.5, 9.81, 1e-3, 100.0) == 0
    assert clear_steps(1.0, 0.0, 0.5, 9.81, 1e-3, 0.0) == 0
    # rising only: a touchdown height that the apex grazes leaves the descent to the guarded steps
    path = heights(0.8, 1.0, 9.81, 1e-3, 400)
    top = int(np.argmax(path))
    n = clear_steps(0.8, 1.0, max(path), 9.81, 1e-3, 400.0)
    assert n <= top
