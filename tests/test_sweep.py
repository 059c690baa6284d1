"""Sweeps: chunking, resuming after an interruption, refusing mixed settings (§3.2–3.3)."""

import numpy as np
import pytest

import slipadapt.experiments.sweep as sweep_module
from slipadapt.experiments.sweep import run_sweep
from slipadapt.model.grid import Grid
from slipadapt.model.interpretation import DEFAULT, PAPER_LITERAL
from slipadapt.model.rules import all_rule_sets
from slipadapt.results.chunkstore import StoreMismatch
from slipadapt.results.sweep import load_sweep

GRID = Grid(n_alpha=6, n_stiffness=5)
RULES = all_rule_sets()[::25]  # 32 rule sets from every column


def arrays(result):
    return result.end, result.episodes, result.alpha, result.stiffness


@pytest.mark.parametrize("parameter", ["angle", "stiffness"])
def test_results_do_not_depend_on_chunking(tmp_path, parameter):
    a = run_sweep(parameter, tmp_path / "a", grid=GRID, rules=RULES, chunk_rules=32)
    b = run_sweep(parameter, tmp_path / "b", grid=GRID, rules=RULES, chunk_rules=5)
    for x, y in zip(arrays(a), arrays(b)):
        np.testing.assert_array_equal(x, y)
    assert len(list((tmp_path / "b" / "chunks").glob("chunk-*.parquet"))) == 7


def test_interrupted_sweep_resumes_without_recomputing(tmp_path, monkeypatch):
    clean = run_sweep("angle", tmp_path / "clean", grid=GRID, rules=RULES, chunk_rules=4)
    calls = {"n": 0}
    real = sweep_module.run_lifetimes

    def interrupt_on_third(*args, **kw):
        calls["n"] += 1
        if calls["n"] == 3:
            raise KeyboardInterrupt
        return real(*args, **kw)

    monkeypatch.setattr(sweep_module, "run_lifetimes", interrupt_on_third)
    with pytest.raises(KeyboardInterrupt):
        run_sweep("angle", tmp_path / "run", grid=GRID, rules=RULES, chunk_rules=4)
    chunks = tmp_path / "run" / "chunks"
    done = sorted(chunks.glob("chunk-*.parquet"))
    assert len(done) == 2 and not list(chunks.glob(".*tmp"))
    stamps = {p: p.stat().st_mtime_ns for p in done}
    monkeypatch.setattr(sweep_module, "run_lifetimes", real)
    calls["n"] = 0
    resumed = run_sweep("angle", tmp_path / "run", grid=GRID, rules=RULES, chunk_rules=4)
    assert {p: p.stat().st_mtime_ns for p in done} == stamps  # finished chunks untouched
    for x, y in zip(arrays(resumed), arrays(clean)):
        np.testing.assert_array_equal(x, y)


def test_store_with_other_settings_is_refused(tmp_path):
    run_sweep("angle", tmp_path, grid=GRID, rules=RULES[:4], chunk_rules=4)
    with pytest.raises(StoreMismatch, match="interpretation"):
        run_sweep("angle", tmp_path, interpretation=PAPER_LITERAL, grid=GRID, rules=RULES[:4], chunk_rules=4)
    with pytest.raises(StoreMismatch):
        run_sweep("stiffness", tmp_path, grid=GRID, rules=RULES[:4], chunk_rules=4)


def test_stored_sweep_reads_back(tmp_path):
    result = run_sweep("stiffness", tmp_path, grid=GRID, rules=RULES, chunk_rules=10)
    back = load_sweep(tmp_path)
    assert back.rules == RULES and back.interpretation == DEFAULT and back.grid == GRID
    for x, y in zip(arrays(result), arrays(back)):
        np.testing.assert_array_equal(x, y)
    np.testing.assert_array_equal(back.success_rates, result.success_rates)


def test_store_with_another_integrator_or_time_step_is_refused(tmp_path):
    from slipadapt.model.params import SLIPParams

    run_sweep("angle", tmp_path, grid=GRID, rules=RULES[:4], chunk_rules=4)
    with pytest.raises(StoreMismatch, match="integrator"):
        run_sweep("angle", tmp_path, grid=GRID, rules=RULES[:4], chunk_rules=4, integrator="exact")
    with pytest.raises(StoreMismatch, match="params"):
        run_sweep("angle", tmp_path, params=SLIPParams(dt=0.0005), grid=GRID, rules=RULES[:4], chunk_rules=4)
    manifest = (tmp_path / "chunks" / "manifest.json").read_text()
    assert '"integrator": "euler"' in manifest and '"dt": 0.001' in manifest
