"""Issue 4: extrapolate the full 640,000-pair combined search from a timed sample (target <= 12 h).

The full run processes consecutive pairs in chunks (pairs sharing an angle rule
share many episodes through the memo), so the sample is a uniform random draw
of whole chunks of the full run, not of single pairs: the mean time per chunk
times the number of chunks estimates the total. At least 500 pairs are timed.
Run: ``pytest benchmarks/test_bench_search.py --benchmark-only -p no:cacheprovider -o addopts="" -s``.
"""

import time

import numpy as np

from slipadapt.grid import Grid
from slipadapt.interpretation import DEFAULT
from slipadapt.params import SLIPParams
from slipadapt.search import N_PAIRS, compute_chunk

CHUNK = 200
SAMPLE_CHUNKS = 16  # 3200 pairs


def test_full_search_extrapolated(benchmark):
    args = (DEFAULT.to_dict(), SLIPParams().to_dict(), Grid().to_dict())
    compute_chunk(np.arange(2), *args)  # compile outside the timing
    n_chunks = N_PAIRS // CHUNK
    chosen = np.random.default_rng(2026).choice(n_chunks, SAMPLE_CHUNKS, replace=False)
    seconds = []

    def run():
        seconds.clear()
        for c in chosen:
            t0 = time.perf_counter()
            compute_chunk(np.arange(c * CHUNK, (c + 1) * CHUNK), *args)
            seconds.append(time.perf_counter() - t0)

    benchmark.pedantic(run, rounds=1, iterations=1)
    per_chunk = np.array(seconds)
    total_h = per_chunk.mean() * n_chunks / 3600
    spread_h = per_chunk.std(ddof=1) / np.sqrt(len(per_chunk)) * n_chunks / 3600
    benchmark.extra_info.update(chunks=chosen.tolist(), chunk_seconds=seconds, estimate_hours=total_h)
    print(f"\ncombined search: {SAMPLE_CHUNKS * CHUNK} pairs in {per_chunk.sum():.1f} s "
          f"(chunks {chosen.tolist()}: {', '.join(f'{s:.1f}' for s in seconds)} s); "
          f"full 640,000 pairs ≈ {total_h:.1f} h ± {spread_h:.1f} h (standard error; target <= 12 h)")
