"""The combined search the paper called infeasible: every angle rule set × every stiffness
rule set, 800 × 800 = 640,000 pairs, over the 1600 starts (§3.4: "it would take just under 1 year").

Pair ``p`` is (angle rule ``p // 800``, stiffness rule ``p % 800``) of
:func:`~slipadapt.rules.all_rule_sets`. The pairs (all, or a uniform random
sample) are split into chunks; each chunk's success counts are stored
atomically in a :class:`~slipadapt.chunkstore.ChunkStore`, so the search can
be killed at any moment and resumed. Chunks run here, or as tasks on a Dask
cluster (:mod:`slipadapt.distributed`); the results are the same either way.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .batch import FirstEpisodes, run_pairs
from .chunkstore import ChunkStore
from .errors import InputError
from .grid import Grid
from .interpretation import Interpretation
from .params import SLIPParams
from .provenance import provenance
from .rules import RuleSet, all_rule_sets, rules_array
from .status import LifetimeEnd
from .store import read_table, write_json, write_table

N_RULES = 800
N_PAIRS = N_RULES * N_RULES
PAIR_TABLE = "pairs.parquet"
TOP_STARTS = "top_starts.parquet"
SUMMARY = "search.json"
FORMAT = 1
TOP_OUTCOMES = 10
"""Pairs whose per-start outcomes are stored (the best ones)."""
CHUNK_ORDER_SEED = 20141
"""Seed of the order in which jobs of chunks run (results do not depend on it)."""


def pair_indices(sample: int | None, seed: int) -> np.ndarray:
    """All 640,000 pair indices, or a uniform random sample of ``sample`` of them (sorted)."""
    if sample is None:
        return np.arange(N_PAIRS, dtype=np.int64)
    if isinstance(sample, bool) or not isinstance(sample, (int, np.integer)) or not 1 <= sample <= N_PAIRS:
        raise InputError(f"--sample must be an integer from 1 to {N_PAIRS}, got {sample!r}")
    rng = np.random.default_rng(seed)
    return np.sort(rng.choice(N_PAIRS, size=int(sample), replace=False)).astype(np.int64)


def compute_chunk(pairs: np.ndarray, interpretation: dict, params: dict, grid: dict) -> dict[str, np.ndarray]:
    """Success counts of the given pair indices over the grid; a pure function of its arguments.

    Takes plain dicts so that it can run in another process or on another machine.
    """
    interp, p, g = Interpretation.from_dict(interpretation), SLIPParams(**params), Grid(**grid)
    rules = rules_array(all_rule_sets())
    pairs = np.asarray(pairs, dtype=np.int64)
    first = FirstEpisodes.run(g, p)
    status, _ = run_pairs(rules[pairs // N_RULES], rules[pairs % N_RULES], True, True, first, interp, p)
    return {"pair": pairs, "successes": (status == int(LifetimeEnd.SUCCESS)).sum(axis=1).astype(np.int32)}


@dataclass(frozen=True)
class SearchResult:
    """Success counts of the searched pairs (``pair`` indices, sorted) and the best pairs' outcomes."""

    pair: np.ndarray
    successes: np.ndarray
    completed: int
    grid: Grid
    interpretation: Interpretation
    seconds: float
    top_end: np.ndarray  # (n_top, grid.size) LifetimeEnd codes of the best pairs, best first
    metadata: dict = field(default_factory=dict)

    @property
    def success_rates(self) -> np.ndarray:
        """Success rate of each pair, %."""
        return 100.0 * self.successes / self.grid.size

    def ranking(self) -> np.ndarray:
        """Positions into ``pair``, best first; ties by pair index."""
        return np.lexsort((self.pair, -self.successes))

    def position(self, angle_rule: RuleSet, stiffness_rule: RuleSet) -> int | None:
        """Position in ``pair`` of (angle rule set, stiffness rule set); None if it was not searched."""
        rules = all_rule_sets()
        p = rules.index(angle_rule) * N_RULES + rules.index(stiffness_rule)
        i = int(np.searchsorted(self.pair, p))
        return i if i < self.pair.size and self.pair[i] == p else None

    def rank(self, position: int) -> int:
        """Rank of the pair at ``position`` among the searched pairs: 1 + the number with more successes."""
        return 1 + int((self.successes > self.successes[position]).sum())

    def as_table(self) -> np.ndarray:
        """Success rates (%) as an 800 × 800 array, rows angle rule index, columns stiffness; NaN if not searched."""
        table = np.full(N_PAIRS, np.nan)
        table[self.pair] = self.success_rates
        return table.reshape(N_RULES, N_RULES)

    def rules(self, position: int) -> tuple[RuleSet, RuleSet]:
        """(angle rule set, stiffness rule set) of the pair at ``position``."""
        rules = all_rule_sets()
        p = int(self.pair[position])
        return rules[p // N_RULES], rules[p % N_RULES]

    def summary(self, n_results: int | None = None) -> dict:
        """JSON-ready summary; ``results`` best first, all of them unless ``n_results`` is given."""
        order = self.ranking()[:n_results]
        results = []
        for i in order:
            a, s = self.rules(int(i))
            results.append({"angle_rule": str(a), "stiffness_rule": str(s), "pair": int(self.pair[i]),
                            "successes": int(self.successes[i]), "success_rate": float(self.success_rates[i])})
        return {"pairs": int(self.pair.size), "completed": self.completed, "seconds": self.seconds,
                "starts": self.grid.size, "results": results, "interpretation": self.interpretation.to_dict()}


def _manifest(pairs, sample, seed, chunk_pairs, interp, params, grid) -> dict:
    return {"kind": "search-combined", "format": FORMAT, "n_pairs": int(pairs.size),
            "sample": sample, "seed": seed if sample is not None else None, "chunk_pairs": chunk_pairs,
            "interpretation": interp.to_dict(), "params": params.to_dict(), "grid": grid.to_dict(),
            "integrator": "euler"}


def run_search(out_dir: Path, interpretation: Interpretation | None = None, params: SLIPParams | None = None,
               grid: Grid | None = None, sample: int | None = None, seed: int = 0, chunk_pairs: int = 200,
               executor=None, progress: bool = False) -> SearchResult:
    """Run (or resume) the combined search into ``out_dir``.

    ``executor`` runs the chunks: ``None`` computes them here one after the
    other; an object with a ``map_unordered(fn, chunks)`` method (see
    :mod:`slipadapt.distributed`) runs them elsewhere. Finished chunks are
    written as they arrive.
    """
    from tqdm import tqdm

    interp = Interpretation() if interpretation is None else interpretation
    params = SLIPParams() if params is None else params
    grid = Grid() if grid is None else grid
    if isinstance(chunk_pairs, bool) or not isinstance(chunk_pairs, int) or chunk_pairs < 1:
        raise InputError("chunk_pairs must be a positive integer")
    pairs = pair_indices(sample, seed)
    out_dir = Path(out_dir)
    store = ChunkStore(out_dir / "chunks", _manifest(pairs, sample, seed, chunk_pairs, interp, params, grid))
    n_chunks = -(-pairs.size // chunk_pairs)
    groups = _jobs([c for c in range(n_chunks) if not store.done(c)], pairs, chunk_pairs)
    args = (interp.to_dict(), params.to_dict(), grid.to_dict())
    jobs = [(g[0], np.concatenate([pairs[c * chunk_pairs:(c + 1) * chunk_pairs] for c in g])) for g in groups]
    members = {g[0]: g for g in groups}
    t0 = time.perf_counter()
    bar = tqdm(total=pairs.size, initial=pairs.size - sum(len(j) for _, j in jobs), unit="pair",
               desc="combined search", disable=not progress, smoothing=0.05)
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
    seconds = time.perf_counter() - t0
    result = _assemble(store, n_chunks, pairs, grid, interp, params, seconds)
    _save(result, out_dir, n_results=None if sample is not None else 100)
    return result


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


def _assemble(store, n_chunks, pairs, grid, interp, params, seconds) -> SearchResult:
    got = [store.read(c) for c in range(n_chunks)]
    pair = np.concatenate([g["pair"] for g in got])
    successes = np.concatenate([g["successes"] for g in got])
    order = np.argsort(pair)
    pair, successes = pair[order], successes[order]
    if not np.array_equal(pair, pairs):
        raise InputError(f"{store.root} does not hold the expected pairs; use another directory")
    partial = SearchResult(pair, successes, int(pair.size), grid, interp, seconds, np.empty((0, grid.size)))
    top = partial.ranking()[:TOP_OUTCOMES]
    rules = rules_array(all_rule_sets())
    status, _ = run_pairs(rules[pair[top] // N_RULES], rules[pair[top] % N_RULES], True, True,
                          FirstEpisodes.run(grid, params), interp, params)
    return SearchResult(pair, successes, int(pair.size), grid, interp, seconds, status.astype(np.int8),
                        provenance(params=params, grid=grid, interpretation=interp, integrator="euler"))


def _save(result: SearchResult, out_dir: Path, n_results: int | None) -> None:
    rules = all_rule_sets()
    meta = result.metadata
    write_table(out_dir / PAIR_TABLE, {
        "pair": result.pair, "angle_index": result.pair // N_RULES, "stiffness_index": result.pair % N_RULES,
        "angle_rule": np.array([str(rules[p // N_RULES]) for p in result.pair]),
        "stiffness_rule": np.array([str(rules[p % N_RULES]) for p in result.pair]),
        "successes": result.successes, "success_rate": result.success_rates,
    }, metadata=meta)
    top = result.ranking()[:TOP_OUTCOMES]
    n, s = result.top_end.shape
    write_table(out_dir / TOP_STARTS, {
        "rank": np.repeat(np.arange(1, n + 1, dtype=np.int32), s), "pair": np.repeat(result.pair[top], s),
        "start_index": np.tile(np.arange(s, dtype=np.int32), n), "end": result.top_end.reshape(-1),
    }, metadata=meta)
    write_json(out_dir / SUMMARY, dict(result.summary(n_results), metadata=meta))


def load_search(out_dir: Path) -> SearchResult:
    """Read a finished search written by :func:`run_search`."""
    import json

    out_dir = Path(out_dir)
    cols, meta = read_table(out_dir / PAIR_TABLE)
    top, _ = read_table(out_dir / TOP_STARTS)
    grid = Grid(**meta["grid"])
    summary = json.loads((out_dir / SUMMARY).read_text())
    return SearchResult(cols["pair"], cols["successes"], int(cols["pair"].size), grid,
                        Interpretation.from_dict(meta["interpretation"]), summary["seconds"],
                        top["end"].reshape(-1, grid.size), meta)
