"""Learning rules that users write (docs/rules.md): the contract, the engines, the refusals."""

from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from paper_rule import paper_rule_file
from test_learning import OPTION

from slipadapt.experiments.success import success_map
from slipadapt.model.grid import Grid
from slipadapt.model.interpretation import DEFAULT, PAPER_LITERAL, Distance, Interpretation
from slipadapt.model.params import SLIPParams
from slipadapt.model.rules import RuleSet, all_rule_sets
from slipadapt.model.status import LifetimeEnd
from slipadapt.simulation.engine import ENGINES, FirstEpisodes
from slipadapt.simulation.lifetime import run_lifetime
from slipadapt.simulation.userrule import RuleError, compile_rule, load_rule_file, parse_rule_spec

TOP_ANGLE = RuleSet.parse("Increase, Unfixed, Fixed, 0.67, 0.23")
TOP_STIFFNESS = RuleSet.parse("Increase, Fixed, Fixed, 0.89, 1.00")
EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "direction_rule.py"


def maps_equal(a, b):
    for name in ("end", "episodes", "alpha", "stiffness"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


def contract_form(tmp_path, angle_rule, stiffness_rule, interp):
    return load_rule_file(str(paper_rule_file(tmp_path / "paper_rule.py", angle_rule, stiffness_rule, interp)))


# --- the paper's rules through the contract give the built-in results bit for bit ----------------

@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("interp", [DEFAULT, PAPER_LITERAL], ids=["default", "literal"])
def test_a_paper_rule_set_through_the_contract_is_the_built_in_one(tmp_path, interp, engine):
    first = FirstEpisodes.run(Grid(), SLIPParams())
    rule = contract_form(tmp_path, TOP_ANGLE, None, interp)
    built_in = success_map(TOP_ANGLE, grid=Grid(), interpretation=interp, first=first, engine=engine)
    mine = success_map(rule=rule, grid=Grid(), interpretation=interp, first=first, engine=engine)
    maps_equal(mine, built_in)
    assert mine.successes == built_in.successes > 0
    assert mine.rule == "paper_rule.py:update" and mine.metadata["rule"]["sha256"]


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(opt=OPTION, angle=st.one_of(st.none(), st.sampled_from(all_rule_sets())),
       stiffness=st.one_of(st.none(), st.sampled_from(all_rule_sets())), engine=st.sampled_from(ENGINES))
def test_any_rule_pair_under_any_reading_through_the_contract(tmp_path, opt, angle, stiffness, engine):
    if angle is None and stiffness is None:
        angle = TOP_ANGLE
    interp = Interpretation(max_episodes=15, **opt)
    grid = Grid(alpha_min=25.0, alpha_max=85.0, n_alpha=7, stiffness_min=4000.0, n_stiffness=5)
    first = FirstEpisodes.run(grid, SLIPParams(duration=3.0))
    rule = contract_form(tmp_path, angle, stiffness, interp)
    maps_equal(success_map(rule=rule, grid=grid, interpretation=interp, first=first, engine=engine),
               success_map(angle, stiffness, grid=grid, interpretation=interp, first=first, engine=engine))


def test_a_rule_pair_through_the_contract_under_exact(tmp_path):
    grid = Grid(n_alpha=8, n_stiffness=6)
    first = FirstEpisodes.run(grid, SLIPParams(duration=4.0), "exact")
    rule = contract_form(tmp_path, TOP_ANGLE, TOP_STIFFNESS, DEFAULT)
    mine = success_map(rule=rule, grid=grid, first=first, integrator="exact")
    maps_equal(mine, success_map(TOP_ANGLE, TOP_STIFFNESS, grid=grid, first=first, integrator="exact"))
    assert mine.integrator == "exact" and 0 < mine.successes < grid.size


def test_a_lifetime_through_the_contract_logs_the_same_episodes(tmp_path):
    rule = contract_form(tmp_path, TOP_ANGLE, None, DEFAULT)
    for integrator in ("euler", "exact"):
        mine = run_lifetime(80.0, 20000.0, rule=rule, integrator=integrator)
        built_in = run_lifetime(80.0, 20000.0, TOP_ANGLE, integrator=integrator)
        np.testing.assert_array_equal(mine.log, built_in.log)
        assert mine.end is built_in.end and mine.episodes == built_in.episodes > 3
        assert mine.rule == "paper_rule.py:update" and mine.angle_rule is None


# --- the contract --------------------------------------------------------------------------------

def write(tmp_path, body, name="rule.py"):
    path = tmp_path / name
    path.write_text(body)
    return str(path)


def test_memory_starts_at_zero_in_every_lifetime_and_the_arguments_are_as_documented(tmp_path):
    # NaN (which ends the lifetime as unsuitable) whenever memory or an argument is not what the contract says
    rule = load_rule_file(write(tmp_path, """
def update(alpha, stiffness, distance, delta, stable, episode, memory):
    memory[0] += 1.0
    ok = memory[0] == episode + 1 and not stable and abs(distance - 5.0 * memory[7] - delta) < 1e-9
    memory[7] = distance / 5.0
    return (alpha + 1.0 if ok else float("nan")), stiffness
"""))
    grid = Grid(alpha_min=20.0, alpha_max=40.0, n_alpha=20, stiffness_min=2000.0, stiffness_max=4000.0,
                n_stiffness=20)
    interp = DEFAULT.replace(max_episodes=6)
    for engine in ENGINES:
        smap = success_map(rule=rule, grid=grid, interpretation=interp, engine=engine)
        assert not (smap.end == int(LifetimeEnd.UNSUITABLE)).any()
        assert (smap.episodes == 6).all()  # α rose by 1° per episode and never reached the J


def test_delta_is_nan_after_the_first_episode_when_the_reading_skips_it(tmp_path):
    rule = load_rule_file(write(tmp_path, """
def update(alpha, stiffness, distance, delta, stable, episode, memory):
    first_has_none = (delta != delta) == (episode == 0)
    return (alpha + 0.5 if first_has_none else -1.0), stiffness
"""))
    skip = DEFAULT.replace(first_delta="skip", max_episodes=4)
    res = run_lifetime(30.0, 20000.0, rule=rule, interpretation=skip)
    assert res.episodes == 4 and res.end is LifetimeEnd.EXHAUSTED
    assert np.isnan(res.column("delta_distance")[0])
    assert run_lifetime(30.0, 20000.0, rule=rule, interpretation=skip.replace(first_delta="zero")).end \
        is LifetimeEnd.UNSUITABLE


@pytest.mark.parametrize("returned, end", [("float('inf'), stiffness", "unsuitable"),
                                           ("alpha, -1.0", "unsuitable"),
                                           ("100.0, stiffness", "unsuitable"),
                                           ("alpha + 0.01, stiffness * 1.01", "exhausted")])
def test_results_outside_the_range_or_not_finite_end_the_lifetime_as_unsuitable(tmp_path, returned, end):
    rule = load_rule_file(write(tmp_path, f"""
def update(alpha, stiffness, distance, delta, stable, episode, memory):
    if episode < 2:
        return alpha, stiffness
    return {returned}
"""))
    res = run_lifetime(30.0, 20000.0, rule=rule, interpretation=DEFAULT.replace(max_episodes=5))
    assert res.end.label == end
    assert res.episodes == (3 if end == "unsuitable" else 5)


def test_a_rule_can_call_its_own_jitted_helpers_and_module_constants(tmp_path):
    rule = load_rule_file(write(tmp_path, """
import math
import numba

STEP = 2.0


@numba.njit
def towards(alpha, target):
    return alpha + math.copysign(STEP, target - alpha)


def update(alpha, stiffness, distance, delta, stable, episode, memory):
    return towards(alpha, 68.0), stiffness
"""))
    res = run_lifetime(30.0, 20000.0, rule=rule)
    assert res.success and res.column("alpha_deg")[1] == 32.0


def test_a_python_function_compiles_as_a_rule_too():
    def update(alpha, stiffness, distance, delta, stable, episode, memory):
        return alpha + 1.0, stiffness

    rule = compile_rule(update)
    assert rule.name.endswith("update") and rule.sha256 is None
    assert rule(30.0, 2e4, 1.0, 1.0, False, 0, np.zeros(8)) == (31.0, 2e4)


def test_rule_specs():
    assert parse_rule_spec("my_rule.py:update") == (Path("my_rule.py"), "update")
    assert parse_rule_spec("dir/my_rule.py") == (Path("dir/my_rule.py"), "update")
    assert parse_rule_spec("a.py:other_rule") == (Path("a.py"), "other_rule")


# --- bad rules are refused before any work, with one line ---------------------------------------

BAD = {
    "missing function": ("def other(a, k, d, dd, s, e, m):\n    return a, k\n", "defines no function 'update'"),
    "syntax error": ("def update(:\n", "SyntaxError (line 1)"),
    "import error": ("import no_such_module_here\n", "ModuleNotFoundError"),
    "six arguments": ("def update(a, k, d, dd, s, e):\n    return a, k\n", "must take the 7 arguments"),
    "keyword arguments": ("def update(a, k, d, dd, s, e, m, *, x=1):\n    return a, k\n",
                          "must take the 7 arguments"),
    "not compilable": ("import os\n\ndef update(a, k, d, dd, s, e, m):\n    return a + len(os.getcwd()), k\n",
                       "cannot compile"),
    "one number": ("def update(a, k, d, dd, s, e, m):\n    return a\n", "must return two numbers"),
    "three numbers": ("def update(a, k, d, dd, s, e, m):\n    return a, k, 1.0\n", "must return two numbers"),
    "a string": ("def update(a, k, d, dd, s, e, m):\n    return 'a', k\n", "two numbers"),
    "raises": ("def update(a, k, d, dd, s, e, m):\n    if e == 0:\n        raise ValueError('no')\n    return a, k\n",
               "raised ValueError on a trial"),
    "never returns": ("def update(a, k, d, dd, s, e, m):\n    raise ValueError('no')\n", "it returns none"),
    "out of bounds": ("def update(a, k, d, dd, s, e, m):\n    m[8] = 1.0\n    return a, k\n",
                      "raised IndexError on a trial"),
    "not a function": ("update = 3\n", "not a Python function"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_rule_files_are_refused_with_one_line(tmp_path, case):
    body, message = BAD[case]
    with pytest.raises(RuleError, match=message.replace("(", r"\(").replace(")", r"\)")) as info:
        load_rule_file(write(tmp_path, body))
    assert "\n" not in str(info.value) and len(str(info.value)) < 300


def test_missing_or_wrong_files_are_refused(tmp_path):
    with pytest.raises(RuleError, match="does not exist"):
        load_rule_file(str(tmp_path / "nope.py"))
    with pytest.raises(RuleError, match="is a .py file"):
        load_rule_file(write(tmp_path, "x", name="rule.txt"))


def test_an_exception_in_the_middle_of_a_run_is_one_clear_error(tmp_path):
    rule = load_rule_file(write(tmp_path, """
def update(alpha, stiffness, distance, delta, stable, episode, memory):
    memory[episode + 6] = 1.0
    return alpha + 0.1, stiffness
"""))
    for engine in ENGINES:
        with pytest.raises(RuleError, match="raised IndexError during the run"):
            success_map(rule=rule, grid=Grid(n_alpha=4, n_stiffness=4), engine=engine)
    with pytest.raises(RuleError, match="raised IndexError during the run"):
        run_lifetime(30.0, 20000.0, rule=rule)


def test_rule_and_rule_sets_together_are_refused(tmp_path):
    rule = load_rule_file(str(EXAMPLE))
    from slipadapt.errors import InputError

    with pytest.raises(InputError, match="not both"):
        success_map(TOP_ANGLE, rule=rule, grid=Grid(n_alpha=2, n_stiffness=2))
    with pytest.raises(InputError, match="not both"):
        run_lifetime(30.0, 20000.0, TOP_ANGLE, rule=rule)


def test_the_path_length_reading_needs_euler(tmp_path):
    from slipadapt.errors import InputError

    with pytest.raises(InputError, match="path_length"):
        run_lifetime(30.0, 20000.0, TOP_ANGLE, interpretation=DEFAULT.replace(distance=Distance.PATH_LENGTH),
                     integrator="exact")


# --- the example -----------------------------------------------------------------------------------

def test_the_direction_rule_turns_back_where_the_paper_s_best_rule_zig_zags_away():
    # Fig. 5B: right of the J at k = 20,000 N/m the paper's best angle rule drifts to larger angles
    rule = load_rule_file(str(EXAMPLE))
    paper = run_lifetime(80.0, 20000.0, TOP_ANGLE)
    mine = run_lifetime(80.0, 20000.0, rule=rule)
    assert not paper.success and mine.success
    alpha = mine.column("alpha_deg")
    assert alpha[1] > alpha[0] and alpha[-1] < alpha[0]  # it tried larger angles first, then turned round
