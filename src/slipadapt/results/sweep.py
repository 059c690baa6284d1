"""All 800 rule sets of one parameter over the grid (paper §3.2–3.3, Figs. 4 and 6), and their files.

A sweep directory holds:

* ``chunks/``: the resumable :class:`~slipadapt.results.chunkstore.ChunkStore` of the run;
* ``rule_sets.parquet``: one row per rule set (its five rules, success count and rate);
* ``starts.parquet``: one row per (rule set, start): outcome, episodes used, final α and k;
* ``sweep.json``: the summary printed by ``--json``, with provenance.

``docs/formats.md`` documents the columns.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..model.grid import Grid
from ..model.integrators import EULER
from ..model.interpretation import Interpretation
from ..model.params import SLIPParams
from ..model.rules import RuleSet
from ..model.status import LifetimeEnd
from .store import check_rows, loader, read_json, read_table, write_json, write_table
from .success import SuccessMap

PARAMETERS = ("angle", "stiffness")
"""The parameters a sweep adapts."""
RULE_TABLE = "rule_sets.parquet"
START_TABLE = "starts.parquet"
SUMMARY = "sweep.json"
FORMAT = 2
"""Version of the on-disk layout; part of the manifest (2: chunks carry checksums and settings)."""
CHUNK_DTYPES = {"rule_index": np.int32, "start_index": np.int32, "end": np.int8, "episodes": np.int16,
                "alpha": np.float64, "stiffness": np.float64}
"""Columns of a sweep's chunk files (``starts.parquet`` without ``success``) and their types."""
CHUNK_COLUMNS = tuple(CHUNK_DTYPES)


@dataclass(frozen=True)
class SweepResult:
    """Outcomes of every rule set from every start (arrays shaped (n_rules, grid.size))."""

    parameter: str
    rules: list[RuleSet]
    grid: Grid
    end: np.ndarray
    episodes: np.ndarray
    alpha: np.ndarray
    stiffness: np.ndarray
    interpretation: Interpretation
    params: SLIPParams
    seconds: float = float("nan")
    metadata: dict = field(default_factory=dict)
    integrator: str = EULER

    @property
    def successes(self) -> np.ndarray:
        """Successful starts per rule set."""
        return (self.end == int(LifetimeEnd.SUCCESS)).sum(axis=1)

    @property
    def success_rates(self) -> np.ndarray:
        """Success rate per rule set, %."""
        return 100.0 * self.successes / self.grid.size

    def ranking(self) -> np.ndarray:
        """Rule indices, best first; ties keep the enumeration order (stable sort)."""
        return np.argsort(-self.successes, kind="stable")

    def positions(self) -> np.ndarray:
        """1-based place of each rule index in :meth:`ranking`."""
        places = np.empty(len(self.rules), np.int64)
        places[self.ranking()] = np.arange(1, len(self.rules) + 1)
        return places

    def top(self, n: int = 5) -> list[tuple[RuleSet, float]]:
        """The ``n`` best rule sets with their success rates."""
        return [(self.rules[i], float(self.success_rates[i])) for i in self.ranking()[:n]]

    def success_map(self, index: int) -> SuccessMap:
        """The :class:`~slipadapt.results.success.SuccessMap` of rule set ``index`` (Figs. 4B, 6B)."""
        shape = self.grid.shape
        rule = self.rules[index]
        return SuccessMap(self.grid, rule if self.parameter == "angle" else None,
                          rule if self.parameter == "stiffness" else None, self.end[index].reshape(shape),
                          self.episodes[index].reshape(shape), self.alpha[index].reshape(shape),
                          self.stiffness[index].reshape(shape), self.interpretation, self.params,
                          integrator=self.integrator)

    def summary(self, baseline_rate: float, n_top: int = 10) -> dict:
        """JSON-ready summary with stable keys."""
        rates = self.success_rates
        return {
            "parameter": self.parameter, "rule_sets": len(self.rules), "starts": self.grid.size,
            "top": [{"rule": str(r), "success_rate": v} for r, v in self.top(n_top)],
            "all_beat_baseline": bool((rates > baseline_rate).all()),
            "beat_baseline": int((rates > baseline_rate).sum()),
            "worst": {"rule": str(self.rules[int(np.argmin(rates))]), "success_rate": float(rates.min())},
            "baseline_rate": baseline_rate, "seconds": self.seconds,
            "interpretation": self.interpretation.to_dict(),
        }


def save_sweep(result: SweepResult, out_dir: Path, baseline_rate: float) -> None:
    """Write ``rule_sets.parquet``, ``starts.parquet`` and ``sweep.json`` of ``result`` into ``out_dir``.

    ``baseline_rate`` (%) is the non-learning rate the summary compares with.
    """
    out_dir = Path(out_dir)
    rules = result.rules
    meta = dict(result.metadata, rules=[str(r) for r in rules])
    write_table(out_dir / RULE_TABLE, {
        "rule_index": np.arange(len(rules), dtype=np.int32),
        "rule": np.array([str(r) for r in rules]),
        "r1": np.array(["Increase" if r.increase else "Decrease" for r in rules]),
        "r2": np.array(["Fixed" if r.increase_fixed else "Unfixed" for r in rules]),
        "r3": np.array(["Fixed" if r.decrease_fixed else "Unfixed" for r in rules]),
        "r4": np.array([r.r4 for r in rules]), "r5": np.array([r.r5 for r in rules]),
        "column": np.array([r.column for r in rules], dtype=np.int8),
        "successes": result.successes.astype(np.int32), "success_rate": result.success_rates,
    }, metadata=meta)
    n = result.end.size
    write_table(out_dir / START_TABLE, {
        "rule_index": np.repeat(np.arange(len(rules), dtype=np.int32), result.grid.size),
        "start_index": np.tile(np.arange(result.grid.size, dtype=np.int32), len(rules)),
        "success": (result.end == int(LifetimeEnd.SUCCESS)).reshape(n),
        "end": result.end.reshape(n), "episodes": result.episodes.reshape(n),
        "alpha": result.alpha.reshape(n), "stiffness": result.stiffness.reshape(n),
    }, metadata=meta)
    write_json(out_dir / SUMMARY, dict(result.summary(baseline_rate), metadata=result.metadata))


@loader("sweep")
def load_sweep(out_dir: Path) -> SweepResult:
    """Read a sweep written by :func:`save_sweep` (figures and reports use this).

    Its tables are checked against their checksums and against each other
    (one row per rule set, one per rule set and start, in order);
    :class:`~slipadapt.results.store.DamagedResult` if they do not match.
    """
    out_dir = Path(out_dir)
    rule_cols, meta = read_table(out_dir / RULE_TABLE)
    cols, _ = read_table(out_dir / START_TABLE)
    grid = Grid(**meta["grid"])
    n_rules = len(meta["rules"])
    check_rows(out_dir / RULE_TABLE, rule_cols, {"rule_index": np.arange(n_rules, dtype=np.int32)})
    check_rows(out_dir / START_TABLE, cols, {
        "rule_index": np.repeat(np.arange(n_rules, dtype=np.int32), grid.size),
        "start_index": np.tile(np.arange(grid.size, dtype=np.int32), n_rules)},
        {"end": np.int8, "episodes": np.int16, "alpha": np.float64, "stiffness": np.float64})
    shape = (n_rules, grid.size)
    seconds = read_json(out_dir / SUMMARY).get("seconds", float("nan"))
    return SweepResult(
        parameter=meta["parameter"], rules=[RuleSet.parse(r) for r in meta["rules"]], grid=grid,
        end=cols["end"].reshape(shape), episodes=cols["episodes"].reshape(shape),
        alpha=cols["alpha"].reshape(shape), stiffness=cols["stiffness"].reshape(shape),
        interpretation=Interpretation.from_dict(meta["interpretation"]),
        params=SLIPParams(**meta["params"]), seconds=seconds, metadata=meta,
        integrator=meta.get("integrator", EULER),
    )
