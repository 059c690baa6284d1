"""Optimisers (issue 14): deterministic, resumable after SIGKILL, extendable, independent of the workers,
and refusing bad input and foreign stores with one line."""

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time

import numpy as np
import pytest

from slipadapt.errors import InputError
from slipadapt.experiments.evaluate import score
from slipadapt.experiments.optimize import METHODS, Settings, optimize
from slipadapt.model.families import family
from slipadapt.model.grid import Grid
from slipadapt.model.startset import HELD_OUT, StartSet
from slipadapt.results.store import DamagedResult

SMALL = StartSet("grid", grid=Grid(n_alpha=8, n_stiffness=8))


def _settings(fam="direction", method="ga", seed=0):
    return Settings(fam, method, seed, starts=SMALL)


@pytest.mark.parametrize("method", METHODS)
def test_each_method_is_deterministic_and_its_values_are_the_scores(tmp_path, method):
    fam = "adaptive"
    a = optimize(_settings(fam, method, 3), 20, tmp_path / "a")
    b = optimize(_settings(fam, method, 3), 20, tmp_path / "b")
    assert a.candidates == b.candidates
    np.testing.assert_array_equal(a.values, b.values)
    # the stored value of a candidate is its success rate, scored afresh
    picks = [0, 7, 19]
    np.testing.assert_array_equal(score(fam, [a.candidates[i] for i in picks], SMALL).rates, a.values[picks])
    other = optimize(_settings(fam, method, 4), 20, tmp_path / "c")
    assert other.candidates != a.candidates
    for c in a.candidates:
        assert family(fam).check(c) == c


def test_a_finished_run_resumes_without_evaluating_and_extends_as_a_prefix(tmp_path):
    s = _settings("paper", "tpe")
    short = optimize(s, 12, tmp_path / "run")
    again = optimize(s, 12, tmp_path / "run")
    assert again.evaluated == 0 and again.candidates == short.candidates
    longer = optimize(s, 30, tmp_path / "run")
    assert longer.evaluated == 18
    direct = optimize(s, 30, tmp_path / "direct")
    assert longer.candidates == direct.candidates
    np.testing.assert_array_equal(longer.values, direct.values)


@pytest.mark.parametrize("method, first, then", [("ga", 40, 75), ("cmaes", 14, 40)])
def test_ga_and_cmaes_replay_over_generations_whatever_else_draws_from_the_global_generators(
        tmp_path, method, first, then):
    import random

    def disturb(done, budget, best):
        random.random()
        np.random.random()

    s = _settings("adaptive", method, 2)
    random.seed(1)
    direct = optimize(s, then, tmp_path / "direct")
    random.seed(2)
    np.random.seed(3)
    optimize(s, first, tmp_path / "run", progress=disturb)
    extended = optimize(s, then, tmp_path / "run", progress=disturb)
    assert extended.evaluated == then - first
    assert extended.candidates == direct.candidates
    np.testing.assert_array_equal(extended.values, direct.values)
    # more than one generation was bred: the run proposed candidates after its first batch was told
    assert len({tuple(sorted(c.items())) for c in direct.candidates}) > (32 if method == "ga" else 11)


def test_cmaes_takes_the_largest_seed():
    from slipadapt.experiments.optimize import proposer

    assert len(proposer(_settings("fall", "cmaes", 2**32 - 1)).ask()) > 0


def test_a_store_made_with_other_settings_is_refused(tmp_path):
    optimize(_settings("direction", "ga", 0), 5, tmp_path / "run")
    for other in (_settings("direction", "ga", 1), _settings("direction", "cmaes", 0),
                  _settings("adaptive", "ga", 0)):
        with pytest.raises(InputError, match="other settings"):
            optimize(other, 5, tmp_path / "run")


@pytest.mark.parametrize("kind", ["foreign", "empty"])
def test_a_foreign_or_empty_database_is_refused_and_left_alone(tmp_path, kind):
    from slipadapt.cli import main

    out = tmp_path / "run"
    out.mkdir()
    db = out / "trials.db"
    if kind == "foreign":
        with sqlite3.connect(db) as con:
            con.execute("CREATE TABLE notes (text TEXT)")
            con.execute("INSERT INTO notes VALUES ('mine')")
    else:
        db.write_bytes(b"")
    before = db.read_bytes()
    with pytest.raises(DamagedResult, match="no slipadapt optimisation"):
        optimize(_settings(), 5, out)
    with pytest.raises(SystemExit) as e:
        main(["optimize", "--family", "direction", "--method", "ga", "--budget", "5", "--out", str(out)])
    assert e.value.code == 2
    assert db.read_bytes() == before and sorted(p.name for p in out.iterdir()) == ["trials.db"]


def test_a_damaged_store_is_refused_and_left_alone(tmp_path):
    optimize(_settings(), 5, tmp_path / "run")
    db = tmp_path / "run" / "trials.db"
    data = bytearray(db.read_bytes())
    data[100:4000] = b"\xff" * 3900
    db.write_bytes(bytes(data))
    with pytest.raises(DamagedResult):
        optimize(_settings(), 5, tmp_path / "run")
    assert db.read_bytes() == bytes(data)


def test_results_do_not_depend_on_the_workers(tmp_path):
    from slipadapt.experiments.distributed import DaskExecutor

    here = optimize(_settings("fall", "random"), 12, tmp_path / "here")
    with DaskExecutor(workers=2) as executor:
        shared = optimize(_settings("fall", "random"), 12, tmp_path / "dask", workers=3, executor=executor)
    assert shared.candidates == here.candidates
    np.testing.assert_array_equal(shared.values, here.values)


def _trials(db):
    try:
        with sqlite3.connect(f"file:{db}?mode=ro", uri=True) as con:
            return con.execute("SELECT COUNT(*) FROM trials WHERE state = 'COMPLETE'").fetchone()[0]
    except sqlite3.Error:
        return 0


def test_a_run_killed_with_sigkill_resumes_and_never_reevaluates(tmp_path):
    args = [sys.executable, "-m", "slipadapt", "optimize", "--family", "direction", "--method", "random",
            "--budget", "160", "--n-alpha", "12", "--n-stiffness", "12", "--json"]
    run = tmp_path / "run"
    proc = subprocess.Popen(args + ["--out", str(run)], stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
    deadline = time.time() + 240
    while _trials(run / "trials.db") < 40 and time.time() < deadline and proc.poll() is None:
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    before = _trials(run / "trials.db")
    assert 0 < before < 160
    resumed = subprocess.run(args + ["--out", str(run)], capture_output=True, text=True, timeout=300)
    assert resumed.returncode == 0, resumed.stderr
    summary = json.loads(resumed.stdout)
    assert summary["evaluated_now"] == 160 - before
    whole = subprocess.run(args + ["--out", str(tmp_path / "whole")], capture_output=True, text=True, timeout=300)
    assert json.loads(whole.stdout)["values"] == summary["values"]


@pytest.mark.parametrize("argv, message", [
    (["--family", "genetic", "--method", "ga"], "family must be one of"),
    (["--family", "paper", "--method", "sgd"], "is not one of random, ga, cmaes, tpe"),
    (["--family", "paper", "--method", "ga", "--budget", "0"], "--budget"),
    (["--family", "paper", "--method", "ga", "--seed", "-1"], "--seed"),
    (["--family", "paper", "--method", "ga", "--workers", "2", "--scheduler", "tcp://h:1"], "not both"),
])
def test_bad_options_get_one_line_exit_2_and_write_nothing(tmp_path, capsys, argv, message):
    from slipadapt.cli import main

    out = tmp_path / "out"
    full = ["optimize", "--out", str(out)] + (argv if "--budget" in argv else argv + ["--budget", "5"])
    with pytest.raises(SystemExit) as e:
        main(full)
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err, err
    assert not out.exists()


def test_the_paper_family_refuses_a_joint_update_option(tmp_path, capsys):
    from slipadapt.cli import main

    with pytest.raises(SystemExit) as e:
        main(["optimize", "--family", "paper", "--method", "ga", "--budget", "5", "--joint-update", "alternating",
              "--out", str(tmp_path / "o")])
    assert e.value.code == 2 and "sets its own joint update" in capsys.readouterr().err
    assert not (tmp_path / "o").exists()


def test_start_sets():
    grid = StartSet()
    mid, rand = HELD_OUT
    a, k = mid.pairs()
    assert a.size == 39 * 39 == mid.size
    ga, gk = grid.pairs()
    assert not np.isin(a, ga).any() and not np.isin(k, gk).any()
    assert a.min() > 20.0 and a.max() < 90.0 and k.min() > 2000.0 and k.max() < 60000.0
    ra, rk = rand.pairs()
    assert ra.size == 4000 and 20.0 <= ra.min() and ra.max() < 90.0 and 2000.0 <= rk.min() and rk.max() < 60000.0
    np.testing.assert_array_equal(StartSet.parse("random:4000:2014").pairs()[0], ra)
    assert StartSet.parse("random:10:1").pairs()[0].tolist() != StartSet.parse("random:10:2").pairs()[0].tolist()
    for bad in ("random:0:1", "random:5", "edges", "random:5:-1", "random:1e3:1"):
        with pytest.raises(InputError):
            StartSet.parse(bad)


def test_the_command_line_offers_every_method():
    from slipadapt.cli.commands import OPTIMIZERS

    assert OPTIMIZERS == METHODS
