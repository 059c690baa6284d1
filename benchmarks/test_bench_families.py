"""Issue 14: the time to evaluate one candidate of each rule family over the paper's 1600 starts, with Euler
(target for the ``paper`` family: at most 50 ms median on 2 cores, so 10,000 evaluations take about 10 minutes).

Candidates are drawn uniformly from each family's unit cube, as random search and the GA's first
generation draw them, and scored in batches of 32 (the batch of ``random`` and ``ga``), one engine call
per batch, exactly as :func:`slipadapt.experiments.optimize.optimize` scores them. The time of a batch
divided by its size is one sample; the median over the batches is reported, with the latency of one
candidate scored alone for comparison.
Run: ``pytest benchmarks/test_bench_families.py --benchmark-only -p no:cacheprovider -o addopts="" -s``.
"""

import time

import numpy as np
import pytest

from slipadapt.experiments.evaluate import score
from slipadapt.model.families import FAMILIES, family
from slipadapt.model.startset import StartSet

BATCH = 32
BATCHES = 8
SINGLES = 8
TARGET_MS = {"paper": 50.0}


@pytest.mark.parametrize("name", list(FAMILIES))
def test_evaluation_rate(benchmark, name):
    fam = family(name)
    rng = np.random.default_rng(14)
    starts = StartSet()
    score(name, [fam.decode(rng.random(fam.dimension))], starts)  # compile and run the first episodes first
    per_candidate, singles = [], []

    def rounds():
        for _ in range(BATCHES):
            batch = [fam.decode(rng.random(fam.dimension)) for _ in range(BATCH)]
            t0 = time.perf_counter()
            score(name, batch, starts)
            per_candidate.append((time.perf_counter() - t0) / BATCH)
        for _ in range(SINGLES):
            one = [fam.decode(rng.random(fam.dimension))]
            t0 = time.perf_counter()
            score(name, one, starts)
            singles.append(time.perf_counter() - t0)

    benchmark.pedantic(rounds, rounds=1, iterations=1)
    median_ms = 1000 * float(np.median(per_candidate))
    single_ms = 1000 * float(np.median(singles))
    benchmark.extra_info.update(median_ms_per_candidate=median_ms, median_ms_alone=single_ms,
                                evaluations_per_second=1000 / median_ms)
    print(f"\n{name}: {median_ms:.1f} ms per candidate in batches of {BATCH} (median of {BATCHES}; "
          f"{1000 / median_ms:.1f} evaluations/s), {single_ms:.1f} ms for one candidate alone"
          + (f"; target {TARGET_MS[name]:.0f} ms" if name in TARGET_MS else ""))


@pytest.mark.parametrize("method", ["ga", "cmaes", "tpe"])
def test_paper_family_during_an_optimisation_run(benchmark, tmp_path, method):
    """The same target on the candidates an optimiser proposes: a 192-candidate run of the ``paper`` family;
    the engine's time per candidate (median over the run's batches) and the whole run's time per candidate,
    the optimiser and the trial store included."""
    from slipadapt.experiments.optimize import Settings, optimize

    score("paper", [family("paper").decode(np.full(family("paper").dimension, 0.5))], StartSet())
    runs = []
    benchmark.pedantic(lambda: runs.append(optimize(Settings("paper", method, 0), 192, tmp_path / "run")),
                       rounds=1, iterations=1)
    run = runs[0]
    per_batch = [1000 * t / n for n, t in run.scoring]
    median_ms = float(np.median(per_batch))
    whole_ms = 1000 * run.seconds / len(run.candidates)
    benchmark.extra_info.update(median_engine_ms_per_candidate=median_ms, run_ms_per_candidate=whole_ms)
    print(f"\npaper/{method}: engine {median_ms:.1f} ms per candidate (median of {len(per_batch)} batches), "
          f"{whole_ms:.1f} ms per candidate for the whole run (optimiser and trial store included); target 50 ms")
