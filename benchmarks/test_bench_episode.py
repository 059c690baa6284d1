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

from slipadapt.kernels.euler import euler_batch, euler_episode
from slipadapt.kernels.lanes import LANES, N_STATE, S_RUN, S_STEPS, SYNC_STEPS, advance, start_episode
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
def _lanes_serial(alpha, k, p, n_steps, steps):
    """The 1600 grid episodes through the lane kernel, 16 at a time (refilled as they end), one core."""
    S = np.zeros((N_STATE, LANES))
    owner = np.full(LANES, -1)
    nxt = 0
    busy = 0
    for j in range(LANES):
        start_episode(S, j, alpha[nxt], k[nxt], p)
        owner[j] = nxt
        nxt += 1
        busy += 1
    while busy > 0:
        advance(S, SYNC_STEPS, p[P_REST_LENGTH], p[P_GRAVITY], p[P_DT], float(n_steps))
        for j in range(LANES):
            if owner[j] >= 0 and S[S_RUN, j] == 0.0:
                steps[owner[j]] = S[S_STEPS, j]
                owner[j] = -1
                busy -= 1
                if nxt < alpha.shape[0]:
                    start_episode(S, j, alpha[nxt], k[nxt], p)
                    owner[j] = nxt
                    nxt += 1
                    busy += 1


def test_lane_steps_per_second_one_core(benchmark, grid_inputs):
    params, alpha, k, status, out = grid_inputs
    p = params.as_array()
    steps = np.zeros(alpha.size)
    _lanes_serial(alpha, k, p, params.n_steps, steps)
    benchmark.pedantic(_lanes_serial, args=(alpha, k, p, params.n_steps, steps), rounds=20, iterations=1)
    euler_batch(alpha, k, p, params.n_steps, status, out)
    np.testing.assert_array_equal(steps, out[:, O_STEPS])  # the same episodes as the scalar kernel
    rate = steps.sum() / benchmark.stats.stats.min
    benchmark.extra_info["lane_steps_per_second"] = rate
    print(f"\nlane kernel ({numba.config.NUMBA_NUM_THREADS} cores available, run on one): {rate:.3e} "
          f"Euler steps/s over the 1600 baseline episodes")
