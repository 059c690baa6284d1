"""The full factorial of readings (issue 12): enumeration, per-pair readings in one call, scores and claims."""

from __future__ import annotations

import json
import random
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from slipadapt.experiments.calibrate import score
from slipadapt.experiments.factorial import (
    CHOICES,
    SMALL_CLAIMS,
    SWEEP_CLAIMS,
    all_readings,
    redundant_columns,
    run_factorial,
    score_readings,
)
from slipadapt.model.grid import Grid
from slipadapt.model.interpretation import DEFAULT, PAPER_LITERAL, Distance, UnfixedScaling
from slipadapt.model.params import SLIPParams
from slipadapt.model.rules import all_rule_sets, rules_array
from slipadapt.simulation.engine import FirstEpisodes, RulePairs, run_lifetimes

SCRIPT = shutil.which("slipadapt", path=str(Path(sys.executable).parent))
GRID = Grid(n_alpha=5, n_stiffness=4)


def test_all_readings_is_the_whole_factorial():
    readings = all_readings()
    assert len(readings) == len(set(readings)) == 1920
    assert DEFAULT in readings and PAPER_LITERAL in readings
    for choice in CHOICES:
        assert {getattr(r, choice) for r in readings} == set(type(getattr(DEFAULT, choice)))
    assert {(r.stiffness_factor, r.max_episodes, r.alpha_min, r.alpha_max) for r in readings} == {(1e4, 100, 20, 90)}


@pytest.mark.parametrize("engine", ["lanes", "scalar"])
def test_pairs_with_their_own_readings_match_one_reading_at_a_time(engine):
    """The reference: each reading run on its own, as the study runs it."""
    rng = random.Random(3)
    readings = rng.sample([r for r in all_readings() if r.distance is Distance.BODY_X], 6)
    first = FirstEpisodes.run(GRID, SLIPParams(duration=4.0))
    rules = all_rule_sets()
    a = rules_array(rng.sample(rules, 6))
    s = rules_array(rng.sample(rules, 6))
    together = run_lifetimes(RulePairs(a, s, True, True, readings=readings), first, readings[0], engine=engine)
    for i, reading in enumerate(readings):
        alone = run_lifetimes(RulePairs(a[i:i + 1], s[i:i + 1], True, True), first, reading, engine="scalar")
        for name in ("end", "episodes", "alpha", "stiffness"):
            np.testing.assert_array_equal(getattr(together, name)[i], getattr(alone, name)[0])


def test_per_pair_readings_must_share_the_meaning_of_d():
    first = FirstEpisodes.run(GRID, SLIPParams(duration=2.0))
    r = rules_array(all_rule_sets()[:2])
    mixed = [DEFAULT, DEFAULT.replace(distance=Distance.FOOT_X)]  # the default measures D as vx0·t
    with pytest.raises(ValueError, match="meaning of D"):
        run_lifetimes(RulePairs(r, r, True, True, readings=mixed), first, DEFAULT)
    with pytest.raises(ValueError, match="one reading per rule pair"):
        RulePairs(r, r, True, True, readings=[DEFAULT])


def test_scores_agree_with_the_calibration_of_one_reading():
    first = FirstEpisodes.run(GRID, SLIPParams())
    readings = [DEFAULT, PAPER_LITERAL, DEFAULT.replace(distance=Distance.FOOT_X)]
    rows = score_readings(readings, first.params, GRID, first=first)
    assert sorted(r["rank"] for r in rows) == [1, 2, 3]
    for row in rows:
        reading = next(r for r in readings if r.to_dict() == row["interpretation"])
        one = score(reading, first.params, GRID, first)
        assert row["table1"] == pytest.approx(list(one.table1)) and row["table2"] == pytest.approx(list(one.table2))
        assert row["table3"] == pytest.approx(list(one.table3)) and row["fig7"] == pytest.approx(one.fig7)
        assert row["errors"] == pytest.approx(one.errors())
        assert row["claims"]["zigzag_right"] == one.zigzag_right
        assert set(row["claims"]) == set(SMALL_CLAIMS) and row["claims_held"] == sum(row["claims"].values())
    keys = [(-r["claims_held"], r["errors"]["all"]) for r in rows]
    assert keys == sorted(keys)


def test_redundant_columns_are_those_where_r5_changes_no_rate():
    rng = np.random.default_rng(0)
    rates = rng.uniform(0, 100, (8, 10, 10))
    rates[[1, 3]] = rates[[1, 3], :, :1]  # the same rate for every R5
    assert redundant_columns(rates.ravel()) == [1, 3]
    rates[3, 4, 7] += 0.0625
    assert redundant_columns(rates.ravel()) == [1]


def test_r5_is_redundant_where_the_learning_step_never_reads_it():
    """Under the text's pairing (R4 after an improvement, R5 after a worsening), an Increase rule set worsens
    into a decrease (R3) and a Decrease rule set into an increase (R2): R5 is never read where that move is
    Unfixed, i.e. in columns (Increase, ·, Unfixed) and (Decrease, Unfixed, ·)."""
    first = FirstEpisodes.run(Grid(n_alpha=6, n_stiffness=5), SLIPParams(duration=4.0))
    rates = 100.0 * run_lifetimes(RulePairs.one_parameter("angle", rules_array(all_rule_sets())), first,
                                  PAPER_LITERAL.replace(max_episodes=20)).successes / 30
    found = redundant_columns(rates)
    assert {1, 3, 6, 7} <= set(found)


def test_run_factorial_sweeps_the_best_readings():
    readings = [DEFAULT, PAPER_LITERAL]
    result = run_factorial(SLIPParams(), Grid(n_alpha=3, n_stiffness=2), full=1, readings=readings)
    assert result["n_readings"] == 2 and len(result["full"]) == 1
    assert set(result["held_under_all_full"]) == set(SMALL_CLAIMS) | set(SWEEP_CLAIMS)
    assert result["full"][0]["label"] == result["best"]["label"]
    assert result["default"]["is_default"] and json.dumps(result)


@pytest.mark.slow
def test_cli_factorial_scores_every_reading(tmp_path):
    r = subprocess.run([SCRIPT, "calibrate", "--factorial", "--full", "0", "--out", str(tmp_path), "--json"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["n_readings"] == 1920 and d["default"]["rank"] >= 1
    assert json.loads((tmp_path / "factorial.json").read_text())["n_readings"] == 1920


def test_readings_that_differ_only_in_irrelevant_choices_give_the_same_lifetimes():
    """The reference for the factorial's deduplication: every reading run as it is."""
    from slipadapt.experiments.factorial import canonical, relevant_choices
    from slipadapt.model import paper

    first = FirstEpisodes.run(GRID, SLIPParams(duration=4.0))
    rng = random.Random(5)
    t1 = [r for r, _ in paper.TABLE1][:3]
    t2 = [r for r, _ in paper.TABLE2][:3]
    mixed = [all_rule_sets()[i] for i in rng.sample(range(800), 3)]
    for angle, stiffness in ((t1, None), (None, t2), (t1, t2), (mixed, None), (None, mixed), (mixed, mixed[::-1])):
        relevant = relevant_choices(angle, stiffness)
        a = rules_array(angle) if angle else np.zeros((3, 5))
        s = rules_array(stiffness) if stiffness else np.zeros((3, 5))
        for reading in rng.sample(all_readings(), 6):
            learner = RulePairs(a, s, angle is not None, stiffness is not None)
            mine = run_lifetimes(learner, first, reading)
            theirs = run_lifetimes(learner, first, canonical(reading, relevant))
            np.testing.assert_array_equal(mine.end, theirs.end)
            np.testing.assert_array_equal(mine.alpha, theirs.alpha)
            np.testing.assert_array_equal(mine.stiffness, theirs.stiffness)


def test_the_report_shows_the_factorial(tmp_path):
    from slipadapt.results.calibration import load_factorial, save_factorial
    from slipadapt.study.document import to_markdown
    from slipadapt.study.report import _factorial_section

    twin = DEFAULT.replace(unfixed_scaling=UnfixedScaling.FIXED_ONLY)
    assert DEFAULT.unfixed_scaling is UnfixedScaling.ALL
    result = run_factorial(SLIPParams(), Grid(n_alpha=3, n_stiffness=2), full=0,
                           readings=[DEFAULT, twin, PAPER_LITERAL])
    save_factorial(result, tmp_path / "calibrate", {})
    assert load_factorial(tmp_path / "calibrate")["n_readings"] == 3
    text = to_markdown(_factorial_section(tmp_path))
    assert "every reading of the open choices" in text and "The best reading is" in text
    # the default and its twin that differs only in the scaling of unfixed stiffness amounts (Table 2's rule
    # sets are all fixed) score alike
    rows = {r["label"]: r for r in result["readings"]}
    assert rows[DEFAULT.label()]["errors"] == rows[twin.label()]["errors"]
    if result["best"]["label"] in (DEFAULT.label(), twin.label()):
        assert "2 readings tie with it" in text
    assert _factorial_section(tmp_path / "nothing") == []
