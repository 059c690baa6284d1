"""All 800 rule sets of one parameter over the 1600 starts (paper §3.2–3.3, Figs. 4 and 6).

Results go to a directory:

* ``chunks/``: the resumable :class:`~slipadapt.chunkstore.ChunkStore` of the run;
* ``rule_sets.parquet``: one row per rule set (its five rules, success count and rate);
* ``starts.parquet``: one row per (rule set, start): outcome, episodes used, final α and k;
* ``sweep.json``: the summary printed by ``--json``, with provenance.

``docs/formats.md`` documents the columns.
"""

from __future__ import annotations

import hashlib
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .batch import FirstEpisodes, run_pairs
from .chunkstore import ChunkStore
from .errors import InputError
from .grid import Grid
from .interpretation import Interpretation
from .kernels.layout import L_ALPHA, L_EPISODES, L_STIFFNESS, N_RULE
from .params import SLIPParams
from .provenance import provenance
from .rules import RuleSet, all_rule_sets, rules_array
from .status import LifetimeEnd
from .store import read_table, write_json, write_table

PARAMETERS = ("angle", "stiffness")
RULE_TABLE = "rule_sets.parquet"
START_TABLE = "starts.parquet"
SUMMARY = "sweep.json"
FORMAT = 1
"""Version of the on-disk layout; part of the manifest."""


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

    def success_map(self, index: int):
        """The :class:`~slipadapt.success.SuccessMap` of rule set ``index`` (Figs. 4B, 6B)."""
        from .success import SuccessMap

        shape = self.grid.shape
        rule = self.rules[index]
        return SuccessMap(self.grid, rule if self.parameter == "angle" else None,
                          rule if self.parameter == "stiffness" else None, self.end[index].reshape(shape),
                          self.episodes[index].reshape(shape), self.alpha[index].reshape(shape),
                          self.stiffness[index].reshape(shape), self.interpretation, self.params)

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


def _manifest(parameter, rules, interp, params, grid, chunk_rules) -> dict:
    digest = hashlib.sha256("\n".join(map(str, rules)).encode()).hexdigest()
    return {"kind": f"sweep-{parameter}", "format": FORMAT, "rules_sha256": digest,
            "n_rules": len(rules), "chunk_rules": chunk_rules, "interpretation": interp.to_dict(),
            "params": params.to_dict(), "grid": grid.to_dict(), "integrator": "euler"}


def run_sweep(parameter: str, out_dir: Path, interpretation: Interpretation | None = None,
              params: SLIPParams | None = None, grid: Grid | None = None,
              rules: list[RuleSet] | None = None, chunk_rules: int = 100,
              progress: bool = False) -> SweepResult:
    """Run every rule set of ``parameter`` ("angle" or "stiffness") from every grid start.

    Resumable: finished chunks of ``chunk_rules`` rule sets found in
    ``out_dir`` are reused, and the rest computed. Raises
    :class:`~slipadapt.chunkstore.StoreMismatch` if ``out_dir`` holds a run
    with other settings.
    """
    from tqdm import tqdm

    if parameter not in PARAMETERS:
        raise InputError(f"parameter must be 'angle' or 'stiffness', got {parameter!r}")
    if not isinstance(chunk_rules, int) or chunk_rules < 1:
        raise InputError("chunk_rules must be a positive integer")
    interp = Interpretation() if interpretation is None else interpretation
    params = SLIPParams() if params is None else params
    grid = Grid() if grid is None else grid
    rules = all_rule_sets() if rules is None else list(rules)
    out_dir = Path(out_dir)
    store = ChunkStore(out_dir / "chunks", _manifest(parameter, rules, interp, params, grid, chunk_rules))
    n_chunks = -(-len(rules) // chunk_rules)
    todo = [c for c in range(n_chunks) if not store.done(c)]
    t0 = time.perf_counter()
    if todo:
        first = FirstEpisodes.run(grid, params)
        angle = parameter == "angle"
        zero = np.zeros((chunk_rules, N_RULE))
        for c in tqdm(todo, desc=f"sweep {parameter}", unit="chunk", disable=not progress,
                      initial=n_chunks - len(todo), total=n_chunks):
            lo, hi = c * chunk_rules, min((c + 1) * chunk_rules, len(rules))
            r = rules_array(rules[lo:hi])
            status, out = run_pairs(r if angle else zero[: hi - lo], zero[: hi - lo] if angle else r,
                                    angle, not angle, first, interp, params)
            n = (hi - lo) * grid.size
            store.write(c, {
                "rule_index": np.repeat(np.arange(lo, hi, dtype=np.int32), grid.size),
                "start_index": np.tile(np.arange(grid.size, dtype=np.int32), hi - lo),
                "end": status.reshape(n).astype(np.int8),
                "episodes": out[:, :, L_EPISODES].reshape(n).astype(np.int16),
                "alpha": out[:, :, L_ALPHA].reshape(n),
                "stiffness": out[:, :, L_STIFFNESS].reshape(n),
            })
    seconds = time.perf_counter() - t0
    result = _assemble(parameter, rules, grid, interp, params, store, n_chunks, seconds)
    _save(result, out_dir)
    return result


def _assemble(parameter, rules, grid, interp, params, store, n_chunks, seconds) -> SweepResult:
    shape = (len(rules), grid.size)
    end = np.empty(shape, np.int8)
    episodes = np.empty(shape, np.int16)
    alpha = np.empty(shape)
    stiffness = np.empty(shape)
    for c in range(n_chunks):
        cols = store.read(c)
        idx = (cols["rule_index"], cols["start_index"])
        end[idx], episodes[idx] = cols["end"], cols["episodes"]
        alpha[idx], stiffness[idx] = cols["alpha"], cols["stiffness"]
    return SweepResult(parameter, rules, grid, end, episodes, alpha, stiffness, interp, params, seconds,
                       metadata=provenance(params=params, grid=grid, interpretation=interp,
                                           integrator="euler", parameter=parameter))


def _save(result: SweepResult, out_dir: Path) -> None:
    from .baseline import baseline_map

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
    base = baseline_map(result.grid, result.params).success_rate
    write_json(out_dir / SUMMARY, dict(result.summary(base), metadata=result.metadata))


def load_sweep(out_dir: Path) -> SweepResult:
    """Read a sweep written by :func:`run_sweep` (figures and reports use this)."""
    out_dir = Path(out_dir)
    rule_cols, meta = read_table(out_dir / RULE_TABLE)
    cols, _ = read_table(out_dir / START_TABLE)
    grid = Grid(**meta["grid"])
    shape = (len(rule_cols["rule"]), grid.size)
    import json

    seconds = json.loads((out_dir / SUMMARY).read_text()).get("seconds", float("nan"))
    return SweepResult(
        parameter=meta["parameter"], rules=[RuleSet.parse(r) for r in meta["rules"]], grid=grid,
        end=cols["end"].reshape(shape), episodes=cols["episodes"].reshape(shape),
        alpha=cols["alpha"].reshape(shape), stiffness=cols["stiffness"].reshape(shape),
        interpretation=Interpretation.from_dict(meta["interpretation"]),
        params=SLIPParams(**meta["params"]), seconds=seconds, metadata=meta,
    )
