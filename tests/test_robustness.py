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
from slipadapt.experiments.robustness import (
    CLAIMS,
    baseline_convergence,
    claims,
    rank_correlations,
    run_robustness,
    spread,
)
from slipadapt.model.conditions import CONDITIONS, condition, parse_conditions, parse_readings
from slipadapt.model.grid import Grid
from slipadapt.model.rules import RuleSet
from slipadapt.results.combine import Combination
from slipadapt.results.sweep import load_sweep

SCRIPT = shutil.which("slipadapt", path=str(Path(sys.executable).parent))
GRID = Grid(n_alpha=3, n_stiffness=3)


def test_condition_names_and_parameters_are_the_issues():
    assert list(CONDITIONS) == ["paper", "euler-0.5ms", "euler-0.1ms", "exact", "height-1cm", "height-5cm",
                                "speed-0.1", "speed-0.5", "sense-0.1m", "sense-1m"]
    assert CONDITIONS["euler-0.1ms"].params().n_steps == 100_000
    assert CONDITIONS["height-5cm"].height_sigma == 0.05 and CONDITIONS["sense-1m"].sense_sigma == 1.0
    assert [n for n, c in CONDITIONS.items() if c.noisy] == ["height-1cm", "height-5cm", "speed-0.1", "speed-0.5",
                                                            "sense-0.1m", "sense-1m"]


def test_conditions_with_other_numbers():
    assert condition("euler-0.2ms").dt == pytest.approx(0.0002)
    assert condition("height-2cm").height_sigma == pytest.approx(0.02)
    assert condition("speed-0.25").speed_sigma == 0.25 and condition("sense-0.5m").sense_sigma == 0.5
    assert condition("sense-0m").noisy is False
    assert condition("height-1cm") is CONDITIONS["height-1cm"]


@pytest.mark.parametrize("text, match", [("paper,nope", "unknown condition"), ("", "at least one"),
                                         ("exact,exact", "once"), ("sense--1m", "σ must be >= 0"),
                                         ("height--0.5cm", "σ must be >= 0"), ("euler-0ms", "must be > 0"),
                                         ("euler--1ms", "must be > 0"), ("speed-x", "not a number"),
                                         ("height-90cm", "height sigma"), ("euler-100ms", "time step")])
def test_bad_conditions_are_refused(text, match):
    with pytest.raises(InputError, match=match):
        parse_conditions(text)


def test_spread_is_a_t_interval_of_the_mean():
    s = spread([1.0, 2.0, 3.0, 4.0])
    assert s["mean"] == 2.5 and s["min"] == 1.0 and s["max"] == 4.0 and s["n"] == 4
    half = 3.182446305284263 * np.std([1, 2, 3, 4], ddof=1) / 2  # t(0.975, 3)
    assert s["ci95"] == pytest.approx([2.5 - half, 2.5 + half])
    assert spread([7.0])["ci95"] is None and spread([])["mean"] is None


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
    (["--conditions", "sense--0.1m"], "σ must be >= 0"),
    (["--conditions", "euler-0ms"], "must be > 0"),
    (["--seeds", "0"], "--seeds"),
    (["--seeds", "-3"], "--seeds"),
    (["--workers", "0"], "--workers"),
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
    assert (tmp_path / "r" / "summary_default.png").read_bytes()[:4] == b"\x89PNG"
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

    timings = reproduce(tmp_path, grid=Grid(n_alpha=2, n_stiffness=2), calibrate=False, robustness=True,
                        robustness_seeds=2)
    assert "robustness" in timings
    text = (tmp_path / "report.md").read_text()
    assert "do the conclusions survive other integrators" in text and "default/exact" in text
    assert "default/sense-1m" in text and "2 seeds" in text
    assert "as Euler's step shrinks towards continuous time" in text and "| Euler 0.1 ms | exact |" in text
    assert (tmp_path / "robustness" / "summary_default.png").exists()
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


@pytest.fixture(scope="module")
def noisy(tmp_path_factory):
    out = tmp_path_factory.mktemp("noisy")
    return out, run_robustness(out, parse_conditions("paper,height-5cm,sense-1m"), ["default"],
                               Grid(n_alpha=4, n_stiffness=3), convergence=False, seeds=3)


def _without_volatile(summary):
    return {k: v for k, v in summary.items() if k not in ("created_utc", "seconds")}


def test_noisy_conditions_report_their_spread_over_seeds(noisy):
    out, result = noisy
    by = {c["name"]: c for c in result["conditions"]}
    assert by["paper"]["seeds"] is None
    for name in ("height-5cm", "sense-1m"):
        c = by[name]
        assert c["seeds"] == 3 and len(c["per_seed"]) == 3 and [s["seed"] for s in c["per_seed"]] == [0, 1, 2]
        fig7 = c["spread"]["fig7_success_rate"]
        assert fig7["mean"] == pytest.approx(c["fig7_success_rate"])
        assert fig7["ci95"][0] <= fig7["mean"] <= fig7["ci95"][1] and fig7["min"] <= fig7["mean"] <= fig7["max"]
        assert c["baseline_stable"] == pytest.approx(np.mean([s["baseline_stable"] for s in c["per_seed"]]))
        assert all(c["claims"][k] == (c["claims_seeds"][k] == 3) for k in CLAIMS)
        for seed in range(3):
            assert (out / "default" / name / f"seed-{seed}" / "condition.json").exists()
        assert json.loads((out / "default" / name / "condition.json").read_text())["seeds"] == 3
    # the start states are drawn, so the baseline changes; sensing noise leaves the baseline alone
    assert len({s["baseline_stable"] for s in by["sense-1m"]["per_seed"]}) == 1
    assert by["sense-1m"]["baseline_stable"] == by["paper"]["baseline_stable"]


def test_a_noisy_run_is_reproduced_from_its_seed(noisy, tmp_path):
    out, result = noisy
    again = run_robustness(tmp_path, parse_conditions("height-5cm,sense-1m"), ["default"],
                           Grid(n_alpha=4, n_stiffness=3), convergence=False, seeds=3)
    mine = {c["name"]: c for c in result["conditions"]}
    for c in again["conditions"]:
        assert _without_volatile(c) == _without_volatile(mine[c["name"]])
        for seed in range(3):
            for part in ("sweep-angle", "sweep-stiffness"):
                a = load_sweep(out / "default" / c["name"] / f"seed-{seed}" / part)
                b = load_sweep(tmp_path / "default" / c["name"] / f"seed-{seed}" / part)
                for name in ("end", "episodes", "alpha", "stiffness"):
                    np.testing.assert_array_equal(getattr(a, name), getattr(b, name))


def test_seeds_give_different_runs(noisy):
    _, result = noisy
    runs = {c["name"]: c["per_seed"] for c in result["conditions"] if c["seeds"]}
    assert len({(s["baseline_stable"], s["fig7_success_rate"]) for s in runs["height-5cm"]}) > 1


def test_workers_give_the_same_results(noisy, tmp_path):
    out, result = noisy
    parallel = run_robustness(tmp_path, parse_conditions("paper,height-5cm,sense-1m"), ["default"],
                              Grid(n_alpha=4, n_stiffness=3), convergence=False, seeds=3, workers=2)
    assert [_without_volatile(c) for c in parallel["conditions"]] == \
        [_without_volatile(c) for c in result["conditions"]]
    assert parallel["verdict"] == result["verdict"]


@pytest.mark.parametrize("condition", ["height-5cm", "speed-0.5", "sense-1m"])
def test_noisy_conditions_are_bit_identical_across_thread_counts(condition):
    import numba

    from slipadapt.model.conditions import READINGS
    from slipadapt.model.rules import all_rule_sets, rules_array
    from slipadapt.simulation.engine import FirstEpisodes, RulePairs, run_lifetimes

    cond, grid = CONDITIONS[condition], Grid(n_alpha=5, n_stiffness=4)
    noise = cond.start_noise(7)
    first = FirstEpisodes.run(grid, cond.params(), cond.integrator,
                              None if noise is None else noise.draw(grid.size, cond.params()))
    learner = RulePairs.one_parameter("angle", rules_array(all_rule_sets()[::40]))
    many = run_lifetimes(learner, first, READINGS["default"], sensing=cond.sensing(7))
    old = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        one = run_lifetimes(learner, first, READINGS["default"], sensing=cond.sensing(7))
    finally:
        numba.set_num_threads(old)
    for name in ("end", "episodes", "alpha", "stiffness"):
        np.testing.assert_array_equal(getattr(one, name), getattr(many, name))


def test_the_summary_figure_draws_the_intervals_of_noisy_conditions(noisy, tmp_path):
    from slipadapt.study.figures import plot_condition_summary, save_figure

    _, result = noisy
    ax = plot_condition_summary(result["conditions"], reading="default")
    bars = [c for c in ax.containers if hasattr(c, "has_yerr") and c.has_yerr]
    assert len(bars) == 4 and [t.get_text() for t in ax.get_xticklabels()] == ["paper", "height-5cm", "sense-1m"]
    # the paper's condition has no interval, a noisy one has
    segments = bars[2].lines[2][0].get_segments()
    assert np.ptp(segments[0][:, 1]) == 0 and np.ptp(segments[1][:, 1]) > 0
    save_figure(ax, tmp_path / "s.png")
    assert (tmp_path / "s.png").read_bytes()[:4] == b"\x89PNG"
