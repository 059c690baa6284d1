"""The combined search (issue 4): sampling, resuming, refusing mixed settings, Dask."""

import json
import os
import signal

import numpy as np
import pytest

from slipadapt.experiments.search import _jobs, compute_chunk, pair_indices, run_search
from slipadapt.experiments.success import success_map
from slipadapt.model.grid import Grid
from slipadapt.model.interpretation import PAPER_LITERAL
from slipadapt.model.rules import all_rule_sets
from slipadapt.results.chunkstore import StoreMismatch
from slipadapt.results.search import N_PAIRS, load_search

GRID = Grid(n_alpha=6, n_stiffness=5)


def test_sample_is_uniform_distinct_and_seeded():
    a, b, c = pair_indices(300, 1), pair_indices(300, 1), pair_indices(300, 2)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    assert len(set(a.tolist())) == 300 and a.min() >= 0 and a.max() < N_PAIRS
    assert pair_indices(None, 0).size == 640_000


def test_counts_match_independent_success_maps(tmp_path):
    result = run_search(tmp_path, grid=GRID, sample=12, seed=3, chunk_pairs=5)
    rules = all_rule_sets()
    for p, n in list(zip(result.pair, result.successes))[:4]:
        smap = success_map(rules[p // 800], rules[p % 800], grid=GRID)
        assert smap.successes == n
    best = result.ranking()[0]
    assert result.top_end.shape == (10, GRID.size)
    assert (result.top_end[0] == 0).sum() == result.successes[best]


def test_jobs_group_chunks_of_one_angle_rule_and_cover_each_chunk_once():
    pairs = np.arange(N_PAIRS, dtype=np.int64)
    todo = [c for c in range(3200) if c % 7]  # some chunks already done
    jobs = _jobs(todo, pairs, 200)
    assert sorted(c for job in jobs for c in job) == todo
    for job in jobs:
        assert len({c // 4 for c in job}) == 1  # 200-pair chunks: 4 per angle rule
    assert jobs != sorted(jobs)  # a shuffled order
    sample = pair_indices(40, 1)
    assert all(len(job) == 1 for job in _jobs(list(range(8)), sample, 5))


def test_grouped_jobs_give_the_results_of_single_chunks(tmp_path):
    # a dense sample: many chunks of 3 sorted pairs lie inside one angle rule, so they are grouped
    grid = Grid(n_alpha=3, n_stiffness=2)
    result = run_search(tmp_path, grid=grid, sample=2400, seed=4, chunk_pairs=3)
    assert max(len(j) for j in _jobs(list(range(800)), result.pair, 3)) > 1
    args = (result.interpretation.to_dict(), {}, grid.to_dict())
    for c in (0, 17, 399):
        chunk = compute_chunk(result.pair[c * 3:(c + 1) * 3], *args)
        np.testing.assert_array_equal(chunk["successes"], result.successes[c * 3:(c + 1) * 3])


def test_resume_after_a_kill_loses_and_double_counts_nothing(tmp_path):
    clean = run_search(tmp_path / "clean", grid=GRID, sample=30, seed=5, chunk_pairs=4)
    run_search(tmp_path / "run", grid=GRID, sample=30, seed=5, chunk_pairs=4)
    chunks = sorted((tmp_path / "run" / "chunks").glob("chunk-*.parquet"))
    for p in chunks[2:5]:
        p.unlink()  # as if killed before these were written
    (tmp_path / "run" / "chunks" / ".chunk-000009.parquet.abc.tmp").write_bytes(b"half a file")
    resumed = run_search(tmp_path / "run", grid=GRID, sample=30, seed=5, chunk_pairs=4)
    np.testing.assert_array_equal(resumed.pair, clean.pair)
    np.testing.assert_array_equal(resumed.successes, clean.successes)
    assert resumed.completed == 30
    back = load_search(tmp_path / "run")
    np.testing.assert_array_equal(back.successes, clean.successes)


def test_other_settings_are_refused(tmp_path):
    run_search(tmp_path, grid=GRID, sample=4, seed=0, chunk_pairs=4)
    with pytest.raises(StoreMismatch):
        run_search(tmp_path, grid=GRID, sample=4, seed=1, chunk_pairs=4)
    with pytest.raises(StoreMismatch):
        run_search(tmp_path, PAPER_LITERAL, grid=GRID, sample=4, seed=0, chunk_pairs=4)


def test_cli_json_summary(tmp_path):
    from test_cli import run

    r = run("search", "combined", "--out", str(tmp_path), "--sample", "9", "--seed", "2", "--chunk-pairs", "4",
            "--n-alpha", "6", "--n-stiffness", "5", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["pairs"] == 9 and d["completed"] == 9 and len(d["results"]) == 9
    rates = [x["success_rate"] for x in d["results"]]
    assert rates == sorted(rates, reverse=True)
    assert set(d["results"][0]) >= {"angle_rule", "stiffness_rule", "success_rate"}
    bad = run("search", "combined", "--out", str(tmp_path / "x"), "--sample", "0")
    assert bad.returncode == 2 and "sample" in bad.stderr


@pytest.fixture(scope="module")
def dask_cluster():
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None)
    yield cluster
    cluster.close()


class KillingExecutor:
    """A DaskExecutor on a given cluster that kills one worker after the first result."""

    def __init__(self, cluster):
        from slipadapt.experiments.distributed import DaskExecutor

        self.inner = DaskExecutor.__new__(DaskExecutor)
        from distributed import Client

        self.inner.cluster = None
        self.inner.client = Client(cluster)
        self.killed = False

    def map_unordered(self, fn, jobs, args):
        for item in self.inner.map_unordered(fn, jobs, args):
            yield item
            if not self.killed:
                busy = [w for w, tasks in self.inner.client.processing().items() if tasks]
                victim = busy[0] if busy else list(self.inner.client.scheduler_info()["workers"])[0]
                pid = self.inner.client.run(os.getpid, workers=[victim])[victim]
                os.kill(pid, signal.SIGKILL)
                self.killed = True


def test_dask_run_with_a_worker_killed_matches_local(tmp_path, dask_cluster):
    local = run_search(tmp_path / "local", grid=GRID, sample=48, seed=7, chunk_pairs=3)
    executor = KillingExecutor(dask_cluster)
    try:
        remote = run_search(tmp_path / "dask", grid=GRID, sample=48, seed=7, chunk_pairs=3, executor=executor)
    finally:
        executor.inner.client.close()
    assert executor.killed
    np.testing.assert_array_equal(remote.pair, local.pair)
    np.testing.assert_array_equal(remote.successes, local.successes)
    np.testing.assert_array_equal(remote.top_end, local.top_end)


def test_reproduce_with_search_runs_it_into_the_study_directory(tmp_path, monkeypatch):
    import slipadapt.experiments.search as search_module
    from slipadapt.results.study_dir import SEARCH_DIR
    from slipadapt.study.reproduce import reproduce

    calls = []
    real = search_module.run_search

    def small_search(out_dir, interp, params, grid, **kw):  # the full search takes hours: run a sample
        calls.append(out_dir)
        return real(out_dir, interp, params, grid, sample=40, seed=1, **kw)

    monkeypatch.setattr(search_module, "run_search", small_search)
    timings = reproduce(tmp_path, grid=GRID, calibrate=False, search=True)
    assert calls == [tmp_path / SEARCH_DIR] and "search combined" in timings
    report = (tmp_path / "report.md").read_text()
    assert "uniform random sample of 40 of the 640,000 pairs" in report
