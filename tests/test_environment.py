"""The environment study (issue 13): recovery counts, the conditions, the command and its files."""

from __future__ import annotations

import json

import numpy as np
import pytest
from test_cli import run

from slipadapt.experiments.environment import (
    EnvCondition,
    _rough,
    _step,
    _wear,
    default_conditions,
    recovery,
    run_environment,
)
from slipadapt.model.environment import Environment
from slipadapt.model.grid import Grid
from slipadapt.model.interpretation import DEFAULT
from slipadapt.study.report import environment_verdict

TINY = ("--n-alpha", "4", "--n-stiffness", "4", "--max-episodes", "25")


def test_recovery_counts():
    stable = np.array([
        [0, 1, 1, 1, 1],  # stable before the change at 2, and at once after it
        [0, 1, 0, 0, 1],  # stable before, again after 3 episodes
        [0, 1, 0, 0, 0],  # stable before, never again
        [1, 0, 1, 1, 1],  # not stable in the last episode before the change: not counted
    ], bool)
    r = recovery(stable, 2)
    assert r == {"stable_before": 3, "recovered": 2, "unaffected": 1, "episodes": [1, 3]}


def test_the_issue_s_conditions():
    conditions = default_conditions(10)
    names = [c.name for c in conditions]
    assert names[:5] == ["rough-0cm", "rough-1cm", "rough-2cm", "rough-5cm", "rough-10cm"]
    assert {"step-down-10cm", "step-down-5cm", "step-up-5cm", "step-up-10cm"} <= set(names)
    assert {"wear-0%", "wear-0.1%", "wear-1%", "wear-3%", "load-20kg-after-20"} <= set(names)
    assert all(c.seeds == 10 for c in conditions if c.family in ("roughness", "change"))
    assert conditions[2].make(3) != conditions[2].make(4)  # each seed its own ground
    assert [c.name for c in conditions if c.midlife] == ["load-20kg-after-20", "rough-2cm-after-20"]


def test_rough_ground_without_roughness_is_flat_ground():
    grid = Grid(n_alpha=5, n_stiffness=5)
    interp = DEFAULT.replace(max_episodes=30)
    conditions = [EnvCondition("rough-0cm", "roughness", 0.0, _rough(0.0), 2),
                  EnvCondition("rough-5cm", "roughness", 0.05, _rough(0.05), 3),
                  EnvCondition("wear-0%", "wear", 0.0, _wear(0.0)),
                  EnvCondition("step-up-10cm", "step", 0.1, _step(0.1))]
    summary = run_environment(grid, interp, conditions=conditions)
    by = {c["name"]: c for c in summary["conditions"]}
    flat = {r["learner"]: r["success_rate"] for r in by["wear-0%"]["results"]}
    for r in by["rough-0cm"]["results"]:
        assert r["success_rate"] == flat[r["learner"]]  # σ = 0 draws zeros: the flat episodes, bit for bit
        assert r["ci95"] == [r["success_rate"], r["success_rate"]]
    assert all(r["ci95"] is None for r in by["wear-0%"]["results"])
    assert by["rough-5cm"]["seeds"] == 3 and len(by["rough-5cm"]["results"][0]["per_seed"]) == 3
    assert by["rough-5cm"]["results"] != by["rough-0cm"]["results"]
    assert summary["recovery"] == []
    lines = environment_verdict(summary)
    assert len(lines) == len(flat) - 1 and all(line.startswith("- **") for line in lines)
    assert not any("baseline" in line for line in lines)


def test_environment_command_json_files_and_resume(tmp_path):
    out = tmp_path / "env"
    r = run("environment", "--out", str(out), "--seeds", "2", "--json", *TINY)
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert set(d) == {"conditions", "recovery"}
    c = d["conditions"][0]
    assert {"name", "ground", "wear", "load", "seeds", "results"} <= set(c)
    assert {"learner", "success_rate", "ci95"} <= set(c["results"][0])
    learners = [x["learner"] for x in c["results"]]
    assert learners[0] == "baseline" and "direction memory" in learners and "best search pair" in learners
    assert {x["change"] for x in d["recovery"]} == {"load-20kg-after-20", "rough-2cm-after-20"}
    assert {"change", "learner", "recovered_share", "median_episodes"} <= set(d["recovery"][0])
    for name in ("environment.json", "environment.md", "environment_roughness.png", "environment_steps.png",
                 "environment_wear.png", "environment_recovery.png"):
        assert (out / name).is_file(), name
    assert "Verdict" in (out / "environment.md").read_text()
    # a stored run is taken as it is when the study resumes: change one and see it in the summary
    stored = out / "runs" / "wear-3%" / "seed-0.json"
    run_ = json.loads(stored.read_text())
    run_["rates"]["baseline"] = 42.0
    stored.write_text(json.dumps(run_))
    again = run("environment", "--out", str(out), "--seeds", "2", "--json", *TINY)
    assert again.returncode == 0, again.stderr
    rows = {x["name"]: x for x in json.loads(again.stdout)["conditions"]}
    assert rows["wear-3%"]["results"][0]["success_rate"] == 42.0
    # other options in the same directory are refused, and nothing is written
    before = (out / "environment.json").read_bytes()
    other = run("environment", "--out", str(out), "--seeds", "3", *TINY)
    assert other.returncode == 2 and "other options" in other.stderr
    assert (out / "environment.json").read_bytes() == before


@pytest.mark.parametrize("args,message", [
    (("--ground", "rough", "--roughness", "0.02", "--segment", "0.5"), "sets the ground"),
    (("--wear", "0.01"), "sets the ground"),
])
def test_environment_refuses_environment_options(tmp_path, args, message):
    r = run("environment", "--out", str(tmp_path / "e"), *TINY, *args)
    assert r.returncode == 2 and message in r.stderr
    assert not (tmp_path / "e" / "environment.json").exists()


@pytest.mark.parametrize("args,message", [
    (("--ground", "rough", "--roughness", "-0.01", "--segment", "0.5"), "--roughness"),
    (("--ground", "rough", "--roughness", "0.01", "--segment", "0"), "--segment"),
    (("--ground", "rough", "--roughness", "0.01"), "needs --segment"),
    (("--ground", "step", "--step-x", "5"), "needs --step-height"),
    (("--ground", "stairs", "--step-x", "5", "--step-height", "0.1"), "needs --step-length"),
    (("--ground", "step", "--step-x", "5", "--step-height", "1.0"), "below the start height"),
    (("--ground", "step", "--step-x", "5", "--step-height", "-1.2"), "below the start height"),
    (("--wear", "1"), "--wear"),
    (("--wear", "-0.01"), "--wear"),
    (("--load-after", "3", "--load", "-5"), "--load"),
    (("--load", "5"), "--load-after"),
    (("--load-after", "5"), "--load M"),
    (("--ground-per-episode",), "--ground rough"),
    (("--ground-change-after", "3"), "to change to"),
    (("--roughness", "0.1"), "applies to --ground rough"),
    (("--ground-seed", "4"), "applies to --ground rough"),
    (("--load-after", "30", "--load", "5", "--max-episodes", "30"), "no episode after"),
])
def test_bad_ground_options_exit_2(tmp_path, args, message):
    _refused(tmp_path, args, message, "lifetime")


@pytest.mark.parametrize("args,message", [
    (("--ground", "rough", "--roughness", "0.01"), "needs --segment"),
    (("--ground", "step", "--step-x", "5", "--step-height", "1.0"), "below the start height"),
    (("--wear", "1"), "--wear"),
    (("--load-after", "30", "--load", "5", "--max-episodes", "30"), "no episode after"),
])
def test_bad_ground_options_write_nothing(tmp_path, args, message):
    _refused(tmp_path, args, message, "sweep")


def _refused(tmp_path, args, message, command):
    out = tmp_path / "o"
    base = (["lifetime", "--alpha", "68", "--stiffness", "20000", "--angle-rule",
             "Increase, Unfixed, Fixed, 0.67, 0.23"] if command == "lifetime"
            else ["sweep", "angle", "--out", str(out), "--n-alpha", "2", "--n-stiffness", "2"])
    r = run(*base, *args)
    assert r.returncode == 2, r.stderr
    assert message in r.stderr and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert not out.exists()


def test_ground_options_reach_the_episode():
    flat = json.loads(run("episode", "--alpha", "68", "--stiffness", "20000", "--json").stdout)
    rough = run("episode", "--alpha", "68", "--stiffness", "20000", "--json", "--ground", "rough",
                "--roughness", "0.05", "--segment", "0.5", "--ground-seed", "3")
    assert rough.returncode == 0, rough.stderr
    assert json.loads(rough.stdout)["distance"] != flat["distance"]
    exact = run("episode", "--alpha", "68", "--stiffness", "20000", "--integrator", "exact", "--ground", "step",
                "--step-x", "5", "--step-height", "0.05", "--json")
    assert exact.returncode == 0, exact.stderr
    assert json.loads(exact.stdout)["distance"] != flat["distance"]


def test_environment_in_the_stored_metadata(tmp_path):
    out = tmp_path / "b"
    r = run("baseline", "--out", str(out), "--n-alpha", "3", "--n-stiffness", "3", "--ground", "stairs",
            "--step-x", "3", "--step-length", "1", "--step-height", "0.03", "--json")
    assert r.returncode == 0, r.stderr
    from slipadapt.results.baseline import load_baseline

    bmap = load_baseline(out)
    assert bmap.params.environment == Environment.from_dict(
        {"ground": {"kind": "stairs", "step_x": 3.0, "step_length": 1.0, "step_height": 0.03}})
