"""All 800 rule sets of one parameter over the 1600 starts (paper §3.2–3.3, Figs. 4 and 6).

The run is split into chunks of rule sets, each stored atomically in a
:class:`~slipadapt.results.chunkstore.ChunkStore` under ``OUT/chunks``, so a
sweep killed at any moment resumes where it stopped; the finished tables go
next to it (:mod:`slipadapt.results.sweep`).
"""

from __future__ import annotations

import hashlib
import time
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..model import limits
from ..model.grid import Grid
from ..model.integrators import DEFAULT_INTEGRATOR
from ..model.interpretation import Interpretation
from ..model.noise import Sensing
from ..model.params import SLIPParams
from ..model.rules import RuleSet, all_rule_sets, rules_array
from ..results.chunkstore import ChunkStore
from ..results.lock import locked
from ..results.provenance import provenance
from ..results.store import DamagedResult
from ..results.sweep import CHUNK_DTYPES, FORMAT, PARAMETERS, SweepResult, load_sweep, save_sweep
from ..simulation.engine import FirstEpisodes, RulePairs, check_reading, matching_first, run_lifetimes


def _manifest(parameter, rules, interp, params, grid, chunk_rules, integrator, first, sensing) -> dict:
    digest = hashlib.sha256("\n".join(map(str, rules)).encode()).hexdigest()
    manifest = {"kind": f"sweep-{parameter}", "format": FORMAT, "rules_sha256": digest,
                "n_rules": len(rules), "chunk_rules": chunk_rules, "interpretation": interp.to_dict(),
                "params": params.to_dict(), "grid": grid.to_dict(), "integrator": integrator}
    # noise enters the settings only where there is some, so that the paper's stores keep their fingerprint
    if first.apex is not None:
        manifest["start_states_sha256"] = hashlib.sha256(np.ascontiguousarray(first.apex).tobytes()).hexdigest()
    if sensing is not None:
        manifest["sensing"] = sensing.to_dict()
    return manifest


def run_sweep(parameter: str, out_dir: Path, interpretation: Interpretation | None = None,
              params: SLIPParams | None = None, grid: Grid | None = None,
              rules: list[RuleSet] | None = None, chunk_rules: int = 100,
              progress: bool = False, integrator: str = DEFAULT_INTEGRATOR,
              first: FirstEpisodes | None = None, sensing: Sensing | None = None) -> SweepResult:
    """Run every rule set of ``parameter`` ("angle" or "stiffness") from every grid start into ``out_dir``.

    Resumable: finished chunks of ``chunk_rules`` rule sets found in
    ``out_dir`` are reused, and the rest computed. Raises
    :class:`~slipadapt.results.chunkstore.StoreMismatch` if ``out_dir`` holds
    a run with other settings (integrator and time step included). ``first``,
    the grid's first episodes (the baseline), is computed if not given; the
    summary compares with its success rate. Start-state noise comes with
    ``first`` (its ``apex``), sensing noise as ``sensing``; both are part of
    the settings a resume must match.
    """
    from tqdm import tqdm

    if parameter not in PARAMETERS:
        raise InputError(f"parameter must be 'angle' or 'stiffness', got {str(parameter)[:80]!r}")
    if isinstance(chunk_rules, bool) or not isinstance(chunk_rules, int) or chunk_rules < 1:
        raise InputError("chunk_rules must be a positive integer")
    interp = Interpretation() if interpretation is None else interpretation
    params = SLIPParams() if params is None else params
    grid = Grid() if grid is None else grid
    rules = all_rule_sets() if rules is None else list(rules)
    limits.check_lifetimes(len(rules) * grid.size, interp.max_episodes, params.n_steps,
                           min(chunk_rules, len(rules)) * grid.size, len(rules) * grid.size)
    first = matching_first(first, grid, params, integrator)
    integrator = first.integrator
    check_reading(interp, integrator)
    out_dir = Path(out_dir)
    manifest = _manifest(parameter, rules, interp, params, grid, chunk_rules, integrator, first, sensing)
    with locked(out_dir):
        store = ChunkStore(out_dir / "chunks", manifest, expected=_chunk_keys(len(rules), chunk_rules, grid.size),
                           columns=CHUNK_DTYPES)
        n_chunks = -(-len(rules) // chunk_rules)
        todo = store.verify(n_chunks)
        if not todo:
            stored = _finished(out_dir, store)
            if stored is not None:
                return stored
        t0 = time.perf_counter()
        for c in tqdm(todo, desc=f"sweep {parameter}", unit="chunk", disable=None if progress else True,
                      initial=n_chunks - len(todo), total=n_chunks):
            lo, hi = c * chunk_rules, min((c + 1) * chunk_rules, len(rules))
            outcomes = run_lifetimes(RulePairs.one_parameter(parameter, rules_array(rules[lo:hi])), first, interp,
                                     sensing=sensing)
            n = (hi - lo) * grid.size
            keys = store.expected(c)
            store.write(c, {
                "rule_index": keys["rule_index"], "start_index": keys["start_index"],
                "end": outcomes.end.reshape(n).astype(np.int8),
                "episodes": outcomes.episodes.reshape(n).astype(np.int16),
                "alpha": outcomes.alpha.reshape(n),
                "stiffness": outcomes.stiffness.reshape(n),
            })
        store.finish()
        seconds = time.perf_counter() - t0
        result = _assemble(parameter, rules, grid, interp, params, store, n_chunks, seconds, integrator)
        save_sweep(result, out_dir, first.baseline().success_rate)
        return result


def _chunk_keys(n_rules: int, chunk_rules: int, n_starts: int):
    """``keys(c)``: the rule and start indices chunk ``c`` holds, row by row."""
    def keys(c: int) -> dict[str, np.ndarray]:
        lo, hi = c * chunk_rules, min((c + 1) * chunk_rules, n_rules)
        return {"rule_index": np.repeat(np.arange(lo, hi, dtype=np.int32), n_starts),
                "start_index": np.tile(np.arange(n_starts, dtype=np.int32), hi - lo)}
    return keys


def _finished(out_dir: Path, store: ChunkStore) -> SweepResult | None:
    """The stored tables of a finished sweep of the same settings, or None if they are missing or damaged.

    A rerun of a finished sweep returns them without writing anything.
    """
    try:
        result = load_sweep(out_dir)
    except DamagedResult:
        return None
    return result if result.metadata.get("settings_sha256") == store.settings_sha256 else None


def _assemble(parameter, rules, grid, interp, params, store, n_chunks, seconds, integrator) -> SweepResult:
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
                                           integrator=integrator, parameter=parameter,
                                           settings_sha256=store.settings_sha256),
                       integrator=integrator)
