"""The combined search the paper called infeasible: every angle rule set × every stiffness
rule set, 800 × 800 = 640,000 pairs, over the 1600 starts (§3.4: "it would take just under 1 year").

Pair ``p`` is (angle rule ``p // 800``, stiffness rule ``p % 800``) of
:func:`~slipadapt.model.rules.all_rule_sets`. The pairs (all, or a uniform random
sample) are split into chunks; each chunk's success counts are stored
atomically in a :class:`~slipadapt.results.chunkstore.ChunkStore`, so the search can
be killed at any moment and resumed. Chunks run here, or as tasks on a Dask
cluster (:mod:`slipadapt.experiments.distributed`); the results are the same either way.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..model import limits
from ..model.grid import Grid
from ..model.integrators import DEFAULT_INTEGRATOR, check_integrator
from ..model.interpretation import Interpretation
from ..model.params import SLIPParams
from ..model.rules import all_rule_sets, rules_array
from ..results.chunkstore import ChunkStore
from ..results.lock import locked
from ..results.provenance import provenance
from ..results.search import (
    CHUNK_DTYPES,
    CHUNKS,
    FORMAT,
    N_PAIRS,
    N_RULES,
    TOP_OUTCOMES,
    SearchResult,
    load_search,
    save_search,
)
from ..results.store import DamagedResult
from ..simulation.engine import FirstEpisodes, RulePairs, check_reading, run_lifetimes

CHUNK_ORDER_SEED = 20141
"""Seed of the order in which jobs of chunks run (results do not depend on it)."""


def pair_indices(sample: int | None, seed: int) -> np.ndarray:
    """All 640,000 pair indices, or a uniform random sample of ``sample`` of them (sorted)."""
    if sample is None:
        return np.arange(N_PAIRS, dtype=np.int64)
    if isinstance(sample, bool) or not isinstance(sample, (int, np.integer)) or not 1 <= sample <= N_PAIRS:
        raise InputError(f"--sample must be an integer from 1 to {N_PAIRS}, got {sample!r}")
    limits.SEED.check(seed, "seed")
    rng = np.random.default_rng(seed)
    return np.sort(rng.choice(N_PAIRS, size=int(sample), replace=False)).astype(np.int64)


def pair_learner(pairs: np.ndarray) -> RulePairs:
    """The rule pairs of the given pair indices, as one learner."""
    rules = rules_array(all_rule_sets())
    pairs = np.asarray(pairs, dtype=np.int64)
    return RulePairs(rules[pairs // N_RULES], rules[pairs % N_RULES], True, True)


def compute_chunk(pairs: np.ndarray, interpretation: dict, params: dict, grid: dict,
                  integrator: str = DEFAULT_INTEGRATOR) -> dict[str, np.ndarray]:
    """Success counts of the given pair indices over the grid; a pure function of its arguments.

    Takes plain dicts so that it can run in another process or on another machine.
    """
    interp, p, g = Interpretation.from_dict(interpretation), SLIPParams(**params), Grid(**grid)
    pairs = np.asarray(pairs, dtype=np.int64)
    outcomes = run_lifetimes(pair_learner(pairs), FirstEpisodes.run(g, p, integrator), interp)
    return {"pair": pairs, "successes": outcomes.successes.astype(np.int32)}


def _manifest(pairs, sample, seed, chunk_pairs, interp, params, grid, integrator) -> dict:
    return {"kind": "search-combined", "format": FORMAT, "n_pairs": int(pairs.size),
            "sample": sample, "seed": seed if sample is not None else None, "chunk_pairs": chunk_pairs,
            "interpretation": interp.to_dict(), "params": params.to_dict(), "grid": grid.to_dict(),
            "integrator": integrator}


def run_search(out_dir: Path, interpretation: Interpretation | None = None, params: SLIPParams | None = None,
               grid: Grid | None = None, sample: int | None = None, seed: int = 0, chunk_pairs: int = 200,
               executor=None, progress: bool = False, integrator: str = DEFAULT_INTEGRATOR) -> SearchResult:
    """Run (or resume) the combined search into ``out_dir``, under ``integrator``.

    ``executor`` runs the chunks: ``None`` computes them here one after the
    other; an object with a ``map_unordered(fn, chunks)`` method (see
    :mod:`slipadapt.experiments.distributed`) runs them elsewhere. Finished chunks are
    written as they arrive.
    """
    from tqdm import tqdm

    interp = Interpretation() if interpretation is None else interpretation
    params = SLIPParams() if params is None else params
    grid = Grid() if grid is None else grid
    integrator = check_integrator(integrator)
    check_reading(interp, integrator)
    if isinstance(chunk_pairs, bool) or not isinstance(chunk_pairs, int) or chunk_pairs < 1:
        raise InputError("chunk_pairs must be a positive integer")
    pairs = pair_indices(sample, seed)
    limits.check_lifetimes(pairs.size * grid.size, interp.max_episodes, params.n_steps,
                           min(max(chunk_pairs, N_RULES), pairs.size) * grid.size, TOP_OUTCOMES * grid.size,
                           pairs.size * 64)
    out_dir = Path(out_dir)
    manifest = _manifest(pairs, sample, seed, chunk_pairs, interp, params, grid, integrator)
    with locked(out_dir):
        store = ChunkStore(out_dir / CHUNKS, manifest, columns=CHUNK_DTYPES,
                           expected=lambda c: {"pair": pairs[c * chunk_pairs:(c + 1) * chunk_pairs]})
        n_chunks = -(-pairs.size // chunk_pairs)
        todo = store.verify(n_chunks)
        if not todo:
            stored = _finished(out_dir, store)
            if stored is not None:
                return stored
        groups = _jobs(todo, pairs, chunk_pairs)
        args = (interp.to_dict(), params.to_dict(), grid.to_dict(), integrator)
        jobs = [(g[0], np.concatenate([pairs[c * chunk_pairs:(c + 1) * chunk_pairs] for c in g])) for g in groups]
        members = {g[0]: g for g in groups}
        t0 = time.perf_counter()
        bar = tqdm(total=pairs.size, initial=pairs.size - sum(len(j) for _, j in jobs), unit="pair",
                   desc="combined search", disable=None if progress else True, smoothing=0.05)
        if executor is None:
            finished = ((job, compute_chunk(chunk, *args)) for job, chunk in jobs)
        else:
            finished = executor.map_unordered(compute_chunk, jobs, args)
        for job, columns in finished:
            at = 0
            for c in members[job]:
                n = min(chunk_pairs, pairs.size - c * chunk_pairs)
                store.write(c, {k: v[at:at + n] for k, v in columns.items()})
                at += n
            bar.update(at)
        bar.close()
        store.finish()
        seconds = time.perf_counter() - t0
        result = _assemble(store, n_chunks, pairs, grid, interp, params, seconds, integrator)
        save_search(result, out_dir, n_results=None if sample is not None else 100)
        return result


def _finished(out_dir: Path, store: ChunkStore) -> SearchResult | None:
    """The stored tables of a finished search of the same settings (returned without writing), or None."""
    try:
        result = load_search(out_dir)
    except DamagedResult:
        return None
    return result if result.metadata.get("settings_sha256") == store.settings_sha256 else None


def _jobs(todo: list[int], pairs: np.ndarray, chunk_pairs: int) -> list[list[int]]:
    """Group the chunks still to run into jobs, each one kernel call (and one Dask task).

    Chunks whose pairs all share one angle rule join one job, because the
    episode memo then serves the whole row of stiffness rule sets (about 1.3×
    fewer episodes to simulate for 800 pairs than for 200); any other chunk is
    a job of its own. Jobs run in a fixed shuffled order, so that the ETA is
    not biased by the cost of the first angle rules and a stopped search is a
    uniform sample of whole rows (angle rule sets). Neither choice changes a result.
    """
    by_rule: dict[int, list[int]] = {}
    singles = []
    for c in todo:
        rules = pairs[c * chunk_pairs:(c + 1) * chunk_pairs] // N_RULES
        if rules[0] == rules[-1]:
            by_rule.setdefault(int(rules[0]), []).append(c)
        else:
            singles.append([c])
    jobs = list(by_rule.values()) + singles
    order = np.random.default_rng(CHUNK_ORDER_SEED).permutation(len(jobs))
    return [jobs[i] for i in order]


def _assemble(store, n_chunks, pairs, grid, interp, params, seconds, integrator) -> SearchResult:
    got = [store.read(c) for c in range(n_chunks)]
    pair = np.concatenate([g["pair"] for g in got])
    successes = np.concatenate([g["successes"] for g in got])
    order = np.argsort(pair)
    pair, successes = pair[order], successes[order]
    if not np.array_equal(pair, pairs):
        raise DamagedResult(f"{store.root} does not hold the expected pairs; use another directory")
    partial = SearchResult(pair, successes, int(pair.size), grid, interp, seconds, np.empty((0, grid.size)))
    top = partial.ranking()[:TOP_OUTCOMES]
    outcomes = run_lifetimes(pair_learner(pair[top]), FirstEpisodes.run(grid, params, integrator), interp)
    return SearchResult(pair, successes, int(pair.size), grid, interp, seconds, outcomes.end.astype(np.int8),
                        provenance(params=params, grid=grid, interpretation=interp, integrator=integrator,
                                   settings_sha256=store.settings_sha256))


