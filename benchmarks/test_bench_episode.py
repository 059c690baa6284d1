"""Issue 2 speed targets: Euler steps per second on one core, the 1600-episode
baseline once compiled, and ``slipadapt baseline`` end to end in a fresh process.

Run: ``pytest benchmarks --benchmark-only -p no:cacheprovider -o addopts=""``.
"""

import shutil
import subprocess
import sys
from pathlib import Path

import numba

from slipadapt.kernels.euler import euler_batch, euler_episode
from slipadapt.kernels.layout import O_STEPS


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
