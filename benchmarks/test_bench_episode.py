"""Issue 2 speed targets: Euler steps per second on one core, the 1600-episode
baseline once compiled, and ``slipadapt baseline`` end to end in a fresh process.

Run: ``pytest benchmarks --benchmark-only -p no:cacheprovider -o addopts=""``.
"""

import shutil
import subprocess
import sys
from pathlib import Path

import numba
import numpy as np
import pytest

from slipadapt.kernels.descent import descent_table
from slipadapt.kernels.euler import euler_batch, euler_episode
from slipadapt.kernels.lanes import (
    LANES,
    N_STATE,
    S_RUN,
    S_STEPS,
    SYNC_STEPS,
    advance,
    fly_all,
    skip_descent,
    start_episode,
)
from slipadapt.kernels.layout import O_STEPS, P_DT, P_GRAVITY, P_REST_LENGTH


@numba.njit(cache=True)
def _serial(alpha, k, p, n_steps, status, out):
    for i in range(alpha.shape[0]):
        status[i] = euler_episode(alpha[i], k[i], p, n_steps, out[i])


def test_euler_steps_per_second_one_core(benchmark, grid_inputs):
    params, alpha, k, status, out = grid_inputs
    p = params.as_array()
    _serial(alpha, k, p, params.n_steps, status, out)
    benchmark.pedantic(_serial, args=(alpha, k, p, params.n_steps, status, out), rounds=20, iterations=1)
    steps = out[:, O_STEPS].sum()
    rate = steps / benchmark.stats.stats.min
    benchmark.extra_info["steps"] = int(steps)
    benchmark.extra_info["steps_per_second"] = rate
    print(f"\nEuler kernel, one core: {rate:.3e} steps/s over {steps:.0f} steps (target >= 2e8)")


def test_baseline_1600_episodes_compiled(benchmark, grid_inputs):
    params, alpha, k, status, out = grid_inputs
    p = params.as_array()
    euler_batch(alpha, k, p, params.n_steps, status, out)
    benchmark.pedantic(euler_batch, args=(alpha, k, p, params.n_steps, status, out), rounds=30, iterations=1)
    assert (status == 0).sum() == 60
    benchmark.extra_info["threads"] = numba.get_num_threads()
    print(f"\nbaseline, 1600 episodes on {numba.get_num_threads()} threads: "
          f"min {benchmark.stats.stats.min * 1e3:.2f} ms (target <= 50 ms)")


def test_cli_baseline_second_process(benchmark, tmp_path):
    script = shutil.which("slipadapt", path=str(Path(sys.executable).parent))
    subprocess.run([script, "baseline", "--json"], check=True, capture_output=True)  # warm the disk cache

    def once():
        subprocess.run([script, "baseline", "--out", str(tmp_path)], check=True, capture_output=True)

    benchmark.pedantic(once, rounds=5, iterations=1)
    print(f"\n`slipadapt baseline --out` end to end, cached compile: "
          f"min {benchmark.stats.stats.min:.2f} s (target <= 3 s)")


@numba.njit(cache=True)
def _lanes_serial(alpha, k, p, n_steps, steps, use_flights):
    """The 1600 grid episodes through the lane kernel, 16 at a time (refilled as they end), one core.

    With ``use_flights``, as :func:`slipadapt.kernels.lanes.lane_task` runs
    them: each from the step before its first touchdown on the shared apex
    descent, and each flight after a lift-off in ``fly_all`` (which also takes
    the step that falls) before the lanes that ended are refilled; without,
    every step in ``advance``. Returns the steps the descent supplied.
    """
    table, top, fell = descent_table(p, n_steps)
    l0, g, dt = p[P_REST_LENGTH], p[P_GRAVITY], p[P_DT]
    S = np.zeros((N_STATE, LANES))
    owner = np.full(LANES, -1)
    nxt = 0
    skipped = 0.0
    for j in range(LANES):
        start_episode(S, j, alpha[nxt], k[nxt], p)
        if use_flights:
            skipped += skip_descent(S, j, table, top, fell, n_steps)
        owner[j] = nxt
        nxt += 1
    while (owner >= 0).any():
        advance(S, SYNC_STEPS, l0, g, dt, float(n_steps))
        if use_flights:
            fly_all(S, owner >= 0, g, dt, float(n_steps))
        for j in range(LANES):
            if owner[j] >= 0 and S[S_RUN, j] == 0.0:
                steps[owner[j]] = S[S_STEPS, j]
                owner[j] = -1
                if nxt < alpha.shape[0]:
                    start_episode(S, j, alpha[nxt], k[nxt], p)
                    if use_flights:
                        skipped += skip_descent(S, j, table, top, fell, n_steps)
                    owner[j] = nxt
                    nxt += 1
    return skipped


@pytest.mark.parametrize("use_flights", [True, False], ids=["as-in-sweeps", "advance-only"])
def test_lane_steps_per_second_one_core(benchmark, grid_inputs, use_flights):
    params, alpha, k, status, out = grid_inputs
    p = params.as_array()
    steps = np.zeros(alpha.size)
    _lanes_serial(alpha, k, p, params.n_steps, steps, use_flights)
    skipped = benchmark.pedantic(_lanes_serial, args=(alpha, k, p, params.n_steps, steps, use_flights),
                                 rounds=20, iterations=1)
    euler_batch(alpha, k, p, params.n_steps, status, out)
    np.testing.assert_array_equal(steps, out[:, O_STEPS])  # the same episodes as the scalar kernel
    t = benchmark.stats.stats.min
    rate, integrated = steps.sum() / t, (steps.sum() - skipped) / t
    benchmark.extra_info.update(lane_steps_per_second=rate, integrated_steps_per_second=integrated)
    print(f"\nlane kernel, {'as in sweeps' if use_flights else 'advance only'} ({numba.config.NUMBA_NUM_THREADS} "
          f"cores available, run on one): {rate:.3e} Euler steps/s over the 1600 baseline episodes, "
          f"{integrated:.3e} integrated one by one")
