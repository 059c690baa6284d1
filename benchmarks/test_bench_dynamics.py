"""Issue 15: the gait map over 200 × 200 (α, k) of the paper's box in under 60 s on 2 cores, and one return
map of 1000 samples in under 0.1 s.

The gait map is :func:`slipadapt.experiments.gaits.gait_map` at its defaults (100 apex heights per (α, k),
fixed points, slopes, and the basin of every stable gait by iterating the map from each sample); the return
map is :func:`slipadapt.experiments.returnmap.return_map` (sampling, fixed points and slopes). Both are
timed after one warm-up call that compiles the kernels.
Run: ``pytest benchmarks/test_bench_dynamics.py --benchmark-only -p no:cacheprovider -o addopts="" -s``.
"""

import time

import numpy as np

from slipadapt.experiments.gaits import gait_map
from slipadapt.experiments.returnmap import return_map
from slipadapt.model.grid import Grid

TARGET_GAITS_S = 60.0
TARGET_RETURN_MAP_S = 0.1


def test_gait_map_200_by_200(benchmark):
    gait_map(Grid(n_alpha=2, n_stiffness=2))
    grid = Grid(n_alpha=200, n_stiffness=200)
    seconds = []

    def once():
        t0 = time.perf_counter()
        gm = gait_map(grid)
        seconds.append(time.perf_counter() - t0)
        return gm

    gm = benchmark.pedantic(once, rounds=1, iterations=1)
    benchmark.extra_info.update(seconds=seconds[0], stable_gaits=int(gm.has_stable.sum()))
    print(f"\ngait map 200 x 200: {seconds[0]:.1f} s (target {TARGET_GAITS_S:.0f} s); "
          f"{int(gm.has_stable.sum())} (α, k) with a stable gait")


def test_one_return_map_of_1000_samples(benchmark):
    return_map(68.0, 20000.0, 1000)
    times = []
    for alpha, k in ((68.0, 20000.0), (55.0, 9000.0), (75.0, 45000.0), (40.0, 30000.0), (85.0, 5000.0)):
        for _ in range(5):
            t0 = time.perf_counter()
            return_map(alpha, k, 1000)
            times.append(time.perf_counter() - t0)
    benchmark.pedantic(lambda: return_map(68.0, 20000.0, 1000), rounds=5, iterations=1)
    median = float(np.median(times))
    benchmark.extra_info.update(median_s=median, max_s=float(np.max(times)))
    print(f"\nreturn map, 1000 samples: median {1000 * median:.1f} ms, worst {1000 * max(times):.1f} ms over 5 (α, k) "
          f"x 5 (target {1000 * TARGET_RETURN_MAP_S:.0f} ms)")
