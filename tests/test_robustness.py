"""The robustness study (issue 12): conditions, claims, rank correlations, resuming, the command line."""

import json
import shutil
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from slipadapt.errors import InputError
from slipadapt.experiments.robustness import CLAIMS, baseline_convergence, claims, rank_correlations, run_robustness
from slipadapt.model.conditions import AVAILABLE, CONDITIONS, parse_conditions, parse_readings
from slipadapt.model.grid import Grid
from slipadapt.model.rules import RuleSet
from slipadapt.results.combine import Combination

SCRIPT = shutil.which("slipadapt", path=str(Path(sys.executable).parent))
GRID = Grid(n_alpha=3, n_stiffness=3)


def test_condition_names_and_parameters_are_the_issues():
    assert list(CONDITIONS) == ["paper", "euler-0.5ms", "euler-0.1ms", "exact", "height-1cm", "height-5cm",
                                "speed-0.1", "speed-0.5", "sense-0.1m", "sense-1m"]
    assert CONDITIONS["euler-0.1ms"].params().n_steps == 100_000
    assert CONDITIONS["height-5cm"].height_sigma == 0.05 and CONDITIONS["sense-1m"].sense_sigma == 1.0
    assert AVAILABLE == ("paper", "euler-0.5ms", "euler-0.1ms", "exact")


@pytest.mark.parametrize("text, match", [("paper,nope", "unknown condition"), ("", "at least one"),
                                         ("exact,exact", "once"), ("paper,sense-1m", "not built yet")])
def test_bad_conditions_are_refused(text, match):
    with pytest.raises(InputError, match=match):
        parse_conditions(text)


def test_readings():
    assert parse_readings("literal, default") == ["literal", "default"]
    with pytest.raises(InputError, match="unknown reading"):
        parse_readings("both")


def rule(text):
    return RuleSet.parse(text)


A1, A2 = rule("Increase, Unfixed, Fixed, 0.67, 0.23"), rule("Decrease, Unfixed, Fixed, 0.67, 0.23")
S1 = rule("Increase, Fixed, Fixed, 0.89, 1.00")


def fake_sweep(rates, tops):
    return SimpleNamespace(success_rates=np.asarray(rates, float), top=lambda n: [(r, 0.0) for r in tops[:n]])


def combos(rates_by_rank):
    return SimpleNamespace(combinations=[Combination("ours", a, s, A1, S1, int(v * 16), v)
                                         for (a, s), v in rates_by_rank.items()])


def test_claims_hold_on_the_papers_pattern_and_fail_when_it_breaks():
    angle = fake_sweep([80, 70, 10], [A1] * 5)
    stiffness = fake_sweep([50, 40, 5], [S1] * 5)
    both = combos({(1, s): 76.0 - s for s in range(1, 6)} | {(2, 1): 60.0})
    held = claims(4.0, angle, stiffness, both)
    assert set(held) == set(CLAIMS) and all(held.values())
    mixed_top = fake_sweep([80, 70, 3], [A1, A2, A1, A1, A1])
    both_wins = combos({(1, 1): 90.0, (2, 1): 89.0})
    failed = claims(4.0, mixed_top, stiffness, both_wins)
    assert failed == {"every_angle_rule_beats_baseline": False, "every_stiffness_rule_beats_baseline": True,
                      "top5_angle_share_first_three": False, "top5_stiffness_share_first_three": True,
                      "angle_beats_both_beats_stiffness": False, "best_pairs_use_best_angle_rule": False}


def test_rank_correlations():
    x = np.arange(10.0)
    assert rank_correlations(x, x) == pytest.approx({"spearman": 1.0, "kendall": 1.0})
    assert rank_correlations(x, -x)["spearman"] == pytest.approx(-1.0)
    assert rank_correlations(x, None) == {"spearman": None, "kendall": None}
    assert rank_correlations(np.zeros(10), x) == {"spearman": None, "kendall": None}


def test_euler_baseline_approaches_exact_as_dt_shrinks():
    rows = baseline_convergence(Grid(), dts=(0.001, 0.0001))
    assert rows[0]["exact_stable"] == rows[1]["exact_stable"]
    assert rows[1]["differing_cells"] < rows[0]["differing_cells"]


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("robustness")
    return out, run_robustness(out, parse_conditions("paper,euler-0.5ms,exact"), ["default"], GRID,
                               convergence=False)


def test_summaries_have_the_issues_keys(study):
    out, result = study
    assert [c["name"] for c in result["conditions"]] == ["paper", "euler-0.5ms", "exact"]
    for c in result["conditions"]:
        assert {"name", "integrator", "dt", "noise", "seeds", "baseline_stable", "top_angle", "top_stiffness",
                "fig7_success_rate", "spearman_angle", "spearman_stiffness", "kendall_angle",
                "kendall_stiffness", "claims"} <= set(c)
        assert len(c["top_angle"]) == 5 and set(c["claims"]) == set(CLAIMS)
    paper = result["conditions"][0]
    # compared with itself (None only if all rates are equal)
    assert paper["spearman_angle"] is None or paper["spearman_angle"] == pytest.approx(1.0)
    assert "Fig. 7 pair" in result["verdict"]["text"]
    assert json.loads((out / "robustness.json").read_text())["verdict"] == result["verdict"]


def test_conditions_differ_where_they_should(study):
    _, result = study
    by = {c["name"]: c for c in result["conditions"]}
    assert by["exact"]["integrator"] == "exact" and by["euler-0.5ms"]["dt"] == 0.0005


def test_rerun_reuses_everything_and_rewrites_no_result(study):
    out, result = study
    snap = {p: (p.read_bytes(), p.stat().st_mtime_ns) for p in out.rglob("*")
            if p.is_file() and p.name != "robustness.json"}
    again = run_robustness(out, parse_conditions("paper,euler-0.5ms,exact"), ["default"], GRID, convergence=False)
    assert {p: (p.read_bytes(), p.stat().st_mtime_ns) for p in snap} == snap
    assert again["conditions"] == result["conditions"]


def test_paper_condition_runs_first_even_when_not_asked_for(tmp_path):
    result = run_robustness(tmp_path, parse_conditions("euler-0.5ms"), ["default"], Grid(n_alpha=2, n_stiffness=2),
                            convergence=False)
    assert [c["name"] for c in result["conditions"]] == ["euler-0.5ms"]
    assert (tmp_path / "default" / "paper" / "condition.json").exists()


@pytest.mark.parametrize("args, needle", [
    (["--conditions", "paper,nope"], "unknown condition"),
    (["--conditions", "height-1cm"], "not built yet"),
    (["--readings", "x"], "unknown reading"),
    (["--n-alpha", "0"], "n-alpha"),
])
def test_bad_options_are_one_line_and_write_nothing(tmp_path, args, needle):
    r = subprocess.run([SCRIPT, "robustness", "--out", str(tmp_path / "r"), *args], capture_output=True, text=True)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0] and "Traceback" not in r.stderr
    assert not (tmp_path / "r").exists()


def test_cli_json(tmp_path):
    r = subprocess.run([SCRIPT, "robustness", "--out", str(tmp_path / "r"), "--conditions", "paper",
                        "--readings", "literal", "--n-alpha", "2", "--n-stiffness", "2", "--json"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert [c["reading"] for c in d["conditions"]] == ["literal"] and isinstance(d["verdict"], str)
    assert [row["dt"] for row in d["convergence"]] == [0.001, 0.0005, 0.00025, 0.0001]


def test_cli_draws_exact_beside_euler(tmp_path):
    r = subprocess.run([SCRIPT, "robustness", "--out", str(tmp_path / "r"), "--conditions", "paper,exact",
                        "--readings", "default", "--n-alpha", "2", "--n-stiffness", "2"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "r" / "maps_default.png").read_bytes()[:4] == b"\x89PNG"
    assert "default/exact" in r.stdout and ("Held under every condition" in r.stdout or "Failed:" in r.stdout)


def test_verdict_tells_reproduction_gaps_from_robustness_failures():
    from slipadapt.experiments.robustness import verdict

    def summary(name, **failing):
        return {"name": name, "reading": "default", "fig7_success_rate": 70.0, "baseline_stable": 60,
                "spearman_angle": 0.99, "spearman_stiffness": 0.98,
                "claims": {k: not failing.get(k, False) for k in CLAIMS}}

    v = verdict([summary("paper", top5_angle_share_first_three=True),
                 summary("exact", top5_angle_share_first_three=True, best_pairs_use_best_angle_rule=True)])
    assert "Failed under every condition" in v["text"]
    assert "under exact (default), though it holds under the paper's condition" in v["text"]
    assert "exact (default)" in v["failed"][CLAIMS["best_pairs_use_best_angle_rule"]][0]
    assert len(v["held"]) == len(CLAIMS) - 2 and v["min_spearman"] == 0.98
    assert v["flipped"] == ["exact (default)"] and "No claim that holds" not in v["text"]


def test_reproduce_with_robustness_adds_its_section(tmp_path):
    from slipadapt.study.reproduce import reproduce

    timings = reproduce(tmp_path, grid=Grid(n_alpha=2, n_stiffness=2), calibrate=False, robustness=True)
    assert "robustness" in timings
    text = (tmp_path / "report.md").read_text()
    assert "do the conclusions survive other integrators" in text and "literal/exact" in text
    assert (tmp_path / "robustness" / "maps_default.png").exists()


def test_verdict_names_a_whole_reading():
    from slipadapt.experiments.robustness import verdict

    def summary(name, reading, fail):
        return {"name": name, "reading": reading, "fig7_success_rate": 70.0, "baseline_stable": 60,
                "spearman_angle": None, "spearman_stiffness": None,
                "claims": {k: not (fail and k == "top5_angle_share_first_three") for k in CLAIMS}}

    v = verdict([summary("paper", "default", False), summary("exact", "default", False),
                 summary("paper", "literal", True), summary("exact", "literal", True)])
    assert "Failed under every condition of the literal reading, the paper's own included" in v["text"]
    assert v["flipped"] == [] and "No claim that holds under the paper's own condition fails" in v["text"]


@pytest.mark.parametrize("condition", ["euler-0.1ms", "exact"])
def test_conditions_are_bit_identical_across_thread_counts(condition):
    import numba

    from slipadapt.model.conditions import READINGS
    from slipadapt.model.rules import all_rule_sets, rules_array
    from slipadapt.simulation.engine import FirstEpisodes, RulePairs, run_lifetimes

    cond = CONDITIONS[condition]
    first = FirstEpisodes.run(Grid(n_alpha=4, n_stiffness=3), cond.params(), cond.integrator)
    learner = RulePairs.one_parameter("stiffness", rules_array(all_rule_sets()[::40]))
    many = run_lifetimes(learner, first, READINGS["literal"])
    old = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        one = run_lifetimes(learner, first, READINGS["literal"])
    finally:
        numba.set_num_threads(old)
    for name in ("end", "episodes", "alpha", "stiffness"):
        np.testing.assert_array_equal(getattr(one, name), getattr(many, name))
