"""Issue 4: extrapolate the full 640,000-pair combined search from a timed sample (target <= 12 h).

The full run hands out one job per angle rule set (its 800 pairs share the
episode memo; :func:`slipadapt.experiments.search._jobs`), so the sample is a uniform
random draw of whole jobs: the mean time per job times 800 jobs estimates the
total. 8 jobs = 6400 pairs are timed (the issue asks for at least 500).
Run: ``pytest benchmarks/test_bench_search.py --benchmark-only -p no:cacheprovider -o addopts="" -s``.
"""

import time

import numpy as np

from slipadapt.experiments.search import compute_chunk
from slipadapt.model.grid import Grid
from slipadapt.model.interpretation import DEFAULT
from slipadapt.model.params import SLIPParams
from slipadapt.results.search import N_RULES

SAMPLE_JOBS = 8


def test_full_search_extrapolated(benchmark):
    args = (DEFAULT.to_dict(), SLIPParams().to_dict(), Grid().to_dict())
    compute_chunk(np.arange(2), *args)  # compile outside the timing
    chosen = np.random.default_rng(2026).choice(N_RULES, SAMPLE_JOBS, replace=False)
    seconds = []

    def run():
        seconds.clear()
        for a in chosen:
            t0 = time.perf_counter()
            compute_chunk(a * N_RULES + np.arange(N_RULES), *args)
            seconds.append(time.perf_counter() - t0)

    benchmark.pedantic(run, rounds=1, iterations=1)
    per_job = np.array(seconds)
    total_h = per_job.mean() * N_RULES / 3600
    spread_h = per_job.std(ddof=1) / np.sqrt(len(per_job)) * N_RULES / 3600
    benchmark.extra_info.update(angle_rules=chosen.tolist(), job_seconds=seconds, estimate_hours=total_h)
    print(f"\ncombined search: {SAMPLE_JOBS * N_RULES} pairs in {per_job.sum():.1f} s "
          f"(angle rules {chosen.tolist()}: {', '.join(f'{s:.1f}' for s in seconds)} s); "
          f"full 640,000 pairs ≈ {total_h:.1f} h ± {spread_h:.1f} h (standard error; target <= 12 h)")
