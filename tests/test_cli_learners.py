"""The commands of issue 14: ``success --starts/--preset``, ``optimize`` and ``learners``, through the console
script; and the presets' recorded rates, which the README quotes, reproduced."""

import json

import numpy as np
import pytest
from test_cli import run

from slipadapt.experiments.evaluate import success_on
from slipadapt.model.interpretation import DEFAULT
from slipadapt.model.presets import PRESETS, preset
from slipadapt.model.rules import RuleSet
from slipadapt.model.startset import HELD_OUT, StartSet
from slipadapt.simulation.engine import RulePairs
from slipadapt.simulation.families import learner_for


def test_success_with_starts_and_a_preset():
    r = run("success", "--preset", "paper-table1", "--starts", "midpoints", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["starts"] == "midpoints" and d["n_starts"] == 1521
    same = run("success", "--angle-rule", "Increase, Unfixed, Fixed, 0.67, 0.23", "--starts", "midpoints", "--json")
    assert json.loads(same.stdout)["successes"] == d["successes"]
    grid = run("success", "--preset", "paper-table1", "--json")
    direct = run("success", "--angle-rule", "Increase, Unfixed, Fixed, 0.67, 0.23", "--json")
    assert json.loads(grid.stdout)["successes"] == json.loads(direct.stdout)["successes"]
    assert json.loads(grid.stdout)["starts"] == "grid"


@pytest.mark.parametrize("args, message", [
    (["--preset", "best-everything"], "preset must be one of"),
    (["--preset", "paper-table1", "--angle-rule", "Increase, Unfixed, Fixed, 0.67, 0.23"], "not two of them"),
    (["--preset", "paper-table1", "--starts", "random:10"], "starts must be"),
    (["--preset", "paper-table1", "--starts", "random:0:1"], "random starts N"),
    (["--preset", "paper-table1", "--starts", "midpoints", "--out", "OUT"], "--starts grid"),
    (["--preset", "paper-fig7", "--joint-update", "alternating"], "sets its own joint update"),
])
def test_success_refuses_bad_input_with_one_line(tmp_path, args, message):
    args = [str(tmp_path / "o") if a == "OUT" else a for a in args]
    r = run("success", *args)
    assert r.returncode == 2 and message in r.stderr and r.stderr.count("\n") == 1
    assert not (tmp_path / "o").exists()


@pytest.mark.slow
def test_learners_campaign_end_to_end(tmp_path):
    out = tmp_path / "campaign"
    r = run("learners", "--out", str(out), "--families", "direction", "--methods", "random,cmaes", "--seeds", "2",
            "--budget", "6", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert [(row["family"], row["method"]) for row in d["rows"]] == [("direction", "random"), ("direction", "cmaes")]
    for row in d["rows"]:
        assert row["training_rate"] == max(row["seed_training_rates"])
        assert len(row["curves"]) == 2 and all(len(c) == 6 for c in row["curves"])
        assert all(np.all(np.diff(c) >= 0) for c in row["curves"])
    judged = {p["preset"] for p in d["paper"]}
    assert {"paper-table1", "paper-table2", "paper-fig7", "search-best", "table1-5", "table2-2"} <= judged
    assert len(d["paper"]) == 12
    for name in ("learners.md", "held_out.png", "convergence_direction.png", "learners.json"):
        assert (out / name).is_file()
    again = run("learners", "--out", str(out), "--families", "direction", "--methods", "random,cmaes", "--seeds",
                "2", "--budget", "6", "--json")
    assert json.loads(again.stdout)["rows"] == d["rows"]
    bad = run("learners", "--out", str(out), "--families", "direction,gradient")
    assert bad.returncode == 2 and "comma-separated list" in bad.stderr


def test_reproduce_optimize_refuses_other_readings(tmp_path):
    r = run("reproduce", "--out", str(tmp_path / "o"), "--optimize", "--distance", "body_x")
    assert r.returncode == 2 and "--optimize" in r.stderr
    assert not (tmp_path / "o").exists()


def test_paper_presets_are_the_paper_rule_sets():
    starts = StartSet("random", 300, 5)
    for name, (a, s) in {"paper-table1": ("Increase, Unfixed, Fixed, 0.67, 0.23", None),
                         "paper-table2": (None, "Increase, Fixed, Fixed, 0.89, 1.00"),
                         "paper-fig7": ("Increase, Unfixed, Fixed, 0.67, 0.23", "Increase, Fixed, Fixed, 0.89, 1.00")
                         }.items():
        fam, values = preset(name)
        mine = success_on(learner_for(fam, [values], DEFAULT), starts)
        theirs = success_on(RulePairs.of(a and RuleSet.parse(a), s and RuleSet.parse(s)), starts)
        assert mine == theirs


RECORDED = [(name, integrator) for name, entry in PRESETS.items() if "rates" in entry
            for integrator in entry["rates"]]


@pytest.mark.parametrize("name, integrator", RECORDED)
def test_the_presets_recorded_rates_reproduce(name, integrator):
    """The README's held-out figures are these: each preset's recorded rate on each start set, rerun."""
    fam, values = preset(name)
    learner = learner_for(fam, [values], DEFAULT)
    recorded = PRESETS[name]["rates"][integrator]
    for starts in (StartSet(),) + HELD_OUT:
        key = "training" if starts.kind == "grid" else starts.kind
        got = success_on(learner, starts, integrator=integrator)["success_rate"]
        assert got == pytest.approx(recorded[key], abs=1e-9), (name, integrator, key)


@pytest.mark.slow
def test_reproduce_optimize_puts_the_campaign_in_the_report(tmp_path, monkeypatch):
    from slipadapt.model.grid import Grid
    from slipadapt.study import reproduce as module

    monkeypatch.setattr(module, "QUICK_CAMPAIGN", {"seeds": 1, "budget": 2, "families": ["direction"],
                                                   "methods": ["random"]})
    timings = module.reproduce(tmp_path / "study", grid=Grid(n_alpha=6, n_stiffness=6), calibrate=False,
                               optimize=True)
    assert "learners" in timings
    report = (tmp_path / "study" / "report.md").read_text()
    assert "better learners, judged on starts they never saw" in report
    assert "| direction | random |" in report
    assert (tmp_path / "study" / "learners" / "held_out.png").is_file()
