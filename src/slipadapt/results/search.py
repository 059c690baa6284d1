"""The combined search: every angle rule set × every stiffness rule set (§3.4), the result and its files.

Pair ``p`` is (angle rule ``p // 800``, stiffness rule ``p % 800``) of
:func:`~slipadapt.model.rules.all_rule_sets`. A search directory holds
``chunks/`` (the resumable store, :mod:`slipadapt.results.chunkstore`) and,
once every chunk is done, ``pairs.parquet``, ``top_starts.parquet`` and
``search.json`` (``docs/formats.md``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..model.grid import Grid
from ..model.integrators import EULER
from ..model.interpretation import Interpretation
from ..model.rules import RuleSet, all_rule_sets
from .chunkstore import MANIFEST
from .store import DamagedResult, check_rows, loader, read_json, read_table, write_json, write_table

N_RULES = 800
N_PAIRS = N_RULES * N_RULES
CHUNKS = "chunks"
PAIR_TABLE = "pairs.parquet"
TOP_STARTS = "top_starts.parquet"
SUMMARY = "search.json"
FORMAT = 2
"""Version of the on-disk layout; part of the manifest (2: chunks carry checksums and settings)."""
CHUNK_DTYPES = {"pair": np.int64, "successes": np.int32}
"""Columns of a search's chunk files and their types."""
TOP_OUTCOMES = 10
"""Pairs whose per-start outcomes are stored (the best ones)."""


def pair_rules(pair: int) -> tuple[RuleSet, RuleSet]:
    """(angle rule set, stiffness rule set) of pair index ``pair``: 800 · angle index + stiffness index."""
    rules = all_rule_sets()
    return rules[pair // N_RULES], rules[pair % N_RULES]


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
    def integrator(self) -> str:
        """The integrator the search ran with (as its provenance records it)."""
        return self.metadata.get("integrator", EULER)

    @property
    def params(self) -> dict:
        """The model constants the search ran with, as a dict (as its provenance records them)."""
        return self.metadata.get("params", {})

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
        return pair_rules(int(self.pair[position]))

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


def save_search(result: SearchResult, out_dir: Path, n_results: int | None) -> None:
    """Write ``pairs.parquet``, ``top_starts.parquet`` and ``search.json`` (``n_results`` best pairs, or all)."""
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


@loader("search")
def load_search(out_dir: Path) -> SearchResult:
    """Read a finished search written by :func:`save_search`, checked against its checksums and settings."""
    out_dir = Path(out_dir)
    cols, meta = read_table(out_dir / PAIR_TABLE)
    top, _ = read_table(out_dir / TOP_STARTS)
    grid = Grid(**meta["grid"])
    summary = read_json(out_dir / SUMMARY)
    pair = cols["pair"]
    if pair.dtype != np.int64 or pair.size != summary["pairs"] or (pair.size > 1 and (np.diff(pair) <= 0).any()) \
            or (pair.size and not 0 <= pair[0] <= pair[-1] < N_PAIRS):
        raise DamagedResult(f"{out_dir / PAIR_TABLE} does not hold {summary['pairs']} distinct pairs in order")
    check_rows(out_dir / PAIR_TABLE, cols, {"pair": pair}, {"successes": cols["successes"].dtype})
    if (cols["successes"] < 0).any() or (cols["successes"] > grid.size).any():
        raise DamagedResult(f"{out_dir / PAIR_TABLE} holds success counts outside 0–{grid.size}")
    n_top = min(TOP_OUTCOMES, pair.size)
    check_rows(out_dir / TOP_STARTS, top, {
        "rank": np.repeat(np.arange(1, n_top + 1, dtype=np.int32), grid.size),
        "start_index": np.tile(np.arange(grid.size, dtype=np.int32), n_top)})
    return SearchResult(pair, cols["successes"], int(pair.size), grid,
                        Interpretation.from_dict(meta["interpretation"]), summary["seconds"],
                        top["end"].reshape(-1, grid.size), meta)


def search_state(out_dir: Path) -> tuple[str, int, int]:
    """Whether ``out_dir`` holds a search: ("finished" | "unfinished" | "none", chunks done, chunks in all)."""
    out_dir = Path(out_dir)
    if (out_dir / SUMMARY).exists():
        return "finished", 0, 0
    manifest = out_dir / CHUNKS / MANIFEST
    if not manifest.exists():
        return "none", 0, 0
    settings = read_json(manifest)
    try:
        total = -(-int(settings["n_pairs"]) // int(settings["chunk_pairs"]))
    except (KeyError, TypeError, ValueError, ZeroDivisionError):
        raise DamagedResult(f"{manifest} is not a valid search manifest") from None
    done = len(list((out_dir / CHUNKS).glob("chunk-*.parquet")))
    return "unfinished", done, total
