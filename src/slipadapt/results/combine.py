"""Adapting attack angle and stiffness together (paper §3.4, Fig. 7, Table 3): the result and its files."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..model.grid import Grid
from ..model.interpretation import Interpretation
from ..model.params import SLIPParams
from ..model.rules import RuleSet
from ..model.status import LifetimeEnd
from .store import loader, read_json, read_table, write_json, write_table

COMBINE_TABLE = "combinations.parquet"
COMBINE_MAPS = "combination_starts.parquet"
COMBINE_SUMMARY = "combine.json"


@dataclass(frozen=True)
class Combination:
    """Success of one (angle rule set, stiffness rule set) pair; ranks are 1-based."""

    source: str
    angle_rank: int
    stiffness_rank: int
    angle_rule: RuleSet
    stiffness_rule: RuleSet
    successes: int
    success_rate: float


@dataclass(frozen=True)
class CombineResult:
    """The 25 combinations for each source ("ours", "paper") and their per-start outcomes."""

    combinations: list[Combination]
    end: np.ndarray  # (n_combinations, grid.size) LifetimeEnd codes
    grid: Grid
    interpretation: Interpretation
    params: SLIPParams
    seconds: float = float("nan")
    metadata: dict = field(default_factory=dict)

    def table(self, source: str) -> list[Combination]:
        """Combinations of one source, best first (ties by angle rank, then stiffness rank)."""
        rows = [c for c in self.combinations if c.source == source]
        return sorted(rows, key=lambda c: (-c.successes, c.angle_rank, c.stiffness_rank))

    def best_pair(self, source: str) -> Combination:
        """Fig. 7's pair: the best angle rule set with the best stiffness rule set."""
        return next(c for c in self.combinations
                    if c.source == source and c.angle_rank == 1 and c.stiffness_rank == 1)

    def success_map(self, combination: Combination) -> np.ndarray:
        """Boolean map (grid.shape) of one combination's successful starts."""
        i = self.combinations.index(combination)
        return (self.end[i] == int(LifetimeEnd.SUCCESS)).reshape(self.grid.shape)

    def summary(self) -> dict:
        """JSON-ready form."""
        def row(c):
            return {"source": c.source, "angle_rank": c.angle_rank, "stiffness_rank": c.stiffness_rank,
                    "angle_rule": str(c.angle_rule), "stiffness_rule": str(c.stiffness_rule),
                    "successes": c.successes, "success_rate": c.success_rate}
        return {"fig7": {s: row(self.best_pair(s)) for s in ("ours", "paper")},
                "table3": {s: [row(c) for c in self.table(s)] for s in ("ours", "paper")},
                "seconds": self.seconds, "interpretation": self.interpretation.to_dict()}


def save_combinations(result: CombineResult, out_dir: Path) -> None:
    """Write the table, the per-start outcomes and the summary into ``out_dir``."""
    out_dir = Path(out_dir)
    c = result.combinations
    meta = result.metadata
    write_table(out_dir / COMBINE_TABLE, {
        "source": np.array([x.source for x in c]), "angle_rank": np.array([x.angle_rank for x in c]),
        "stiffness_rank": np.array([x.stiffness_rank for x in c]),
        "angle_rule": np.array([str(x.angle_rule) for x in c]),
        "stiffness_rule": np.array([str(x.stiffness_rule) for x in c]),
        "successes": np.array([x.successes for x in c]), "success_rate": np.array([x.success_rate for x in c]),
    }, metadata=meta)
    n, s = result.end.shape
    write_table(out_dir / COMBINE_MAPS, {
        "combination": np.repeat(np.arange(n, dtype=np.int32), s),
        "start_index": np.tile(np.arange(s, dtype=np.int32), n), "end": result.end.reshape(-1),
    }, metadata=meta)
    write_json(out_dir / COMBINE_SUMMARY, dict(result.summary(), metadata=meta))


@loader("combinations")
def load_combinations(out_dir: Path) -> CombineResult:
    """Read what :func:`save_combinations` wrote."""
    out_dir = Path(out_dir)
    cols, meta = read_table(out_dir / COMBINE_TABLE)
    maps, _ = read_table(out_dir / COMBINE_MAPS)
    grid = Grid(**meta["grid"])
    combos = [Combination(str(src), int(a), int(s), RuleSet.parse(str(ar)), RuleSet.parse(str(sr)), int(k), float(v))
              for src, a, s, ar, sr, k, v in zip(cols["source"], cols["angle_rank"], cols["stiffness_rank"],
                                                  cols["angle_rule"], cols["stiffness_rule"], cols["successes"],
                                                  cols["success_rate"])]
    seconds = read_json(out_dir / COMBINE_SUMMARY).get("seconds", float("nan"))
    return CombineResult(combos, maps["end"].reshape(len(combos), grid.size), grid,
                         Interpretation.from_dict(meta["interpretation"]), SLIPParams(**meta["params"]),
                         seconds, meta)
