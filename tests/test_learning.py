"""Lifetimes and the learning rules (§2.2, Eq. 1) against hand computations and naive.py."""

import math

import numpy as np
import pytest
from helpers import run_pairs
from hypothesis import given, settings
from hypothesis import strategies as st
from naive import naive_lifetime

from slipadapt import SLIPParams
from slipadapt.kernels.euler import euler_episode
from slipadapt.kernels.layout import N_OUT, N_RULE, R_DECREASE_FIXED, R_DIRECTION, R_INCREASE_FIXED, R_R4, R_R5
from slipadapt.kernels.learning import episode_distance, outcome_sign, rule_at, rule_change
from slipadapt.model.grid import Grid
from slipadapt.model.interpretation import (
    DEFAULT,
    INTERPRETATION_FIELDS,
    PAPER_LITERAL,
    AmountPairing,
    AngleUnit,
    Distance,
    Eq1Denominator,
    FirstDelta,
    Interpretation,
    JointUpdate,
    SuccessCriterion,
    UnfixedScaling,
    ZeroDelta,
)
from slipadapt.model.rules import RuleSet, all_rule_sets, rules_array
from slipadapt.model.status import LifetimeEnd
from slipadapt.simulation.engine import FirstEpisodes, RulePairs, run_lifetimes
from slipadapt.simulation.episode import run_episode
from slipadapt.simulation.lifetime import run_lifetime

TOP_ANGLE = RuleSet.parse("Increase, Unfixed, Fixed, 0.67, 0.23")
TOP_STIFFNESS = RuleSet.parse("Increase, Fixed, Fixed, 0.89, 1.00")


def change(rule, sign, delta, interp=PAPER_LITERAL, fixed=1.0, unfixed=1.0):
    return rule_change(rule.as_array(), sign, delta, interp.as_array(), fixed, unfixed)


# --- Eq. 1 and the fixed amounts ---------------------------------------------------------

def test_fixed_amounts_after_improvement_and_worsening():
    inc = RuleSet.parse("Increase, Fixed, Fixed, 0.89, 0.23")
    assert change(inc, +1, 5.0) == 0.89       # better -> increase by R4
    assert change(inc, -1, -5.0) == -0.23     # worse -> decrease by R5
    dec = RuleSet.parse("Decrease, Fixed, Fixed, 0.89, 0.23")
    assert change(dec, +1, 5.0) == -0.89      # better -> decrease by R4 (text: R4 "if better")
    assert change(dec, -1, -5.0) == 0.23      # worse -> increase by R5


def test_amount_pairing_increase_decrease_swaps_for_decrease_rules():
    dec = RuleSet.parse("Decrease, Fixed, Fixed, 0.89, 0.23")
    alt = PAPER_LITERAL.replace(amount_pairing=AmountPairing.INCREASE_DECREASE)
    assert change(dec, +1, 5.0, alt) == -0.23  # a decrease uses R5
    assert change(dec, -1, -5.0, alt) == 0.89  # an increase uses R4
    inc = RuleSet.parse("Increase, Fixed, Fixed, 0.89, 0.23")
    assert change(inc, +1, 5.0, alt) == change(inc, +1, 5.0)  # same for Increase rules


@pytest.mark.parametrize("delta", [-1.5, -0.3, 0.0, 0.5, 3.0, 40.0])
def test_eq1_as_written_for_moderate_delta(delta):
    inc = RuleSet.parse("Increase, Unfixed, Unfixed, 0.67, 0.23")
    assert change(inc, +1 if delta >= 0 else -1, delta) == pytest.approx(
        (0.67 if delta >= 0 else -0.67) / (2 + delta), rel=1e-15)


def test_eq1_as_written_flips_sign_and_diverges_below_minus_two():
    inc = RuleSet.parse("Increase, Unfixed, Unfixed, 0.67, 0.23")
    assert change(inc, -1, -2.0) == -math.inf
    assert change(inc, -1, -4.0) == pytest.approx(-0.67 / (2 - 4.0))  # a "decrease" that increases
    assert change(inc, -1, -4.0) > 0


def test_eq1_with_absolute_delta():
    inc = RuleSet.parse("Increase, Unfixed, Unfixed, 0.67, 0.23")
    absolute = PAPER_LITERAL.replace(eq1_denominator=Eq1Denominator.ABS)
    for delta in (-2.0, -4.0, -0.5):
        assert change(inc, -1, delta, absolute) == pytest.approx(-0.67 / (2 + abs(delta)))
    assert change(inc, +1, 3.0, absolute) == change(inc, +1, 3.0)


def test_unit_scales_apply_to_fixed_and_unfixed():
    rule = RuleSet.parse("Increase, Unfixed, Fixed, 0.67, 0.23")
    assert change(rule, -1, -1.0, fixed=1e4, unfixed=1.0) == -0.23 * 1e4
    assert change(rule, +1, 1.0, fixed=1e4, unfixed=1e4) == pytest.approx(0.67 / 3 * 1e4)
    assert change(rule, +1, 1.0, fixed=1e4, unfixed=1.0) == pytest.approx(0.67 / 3)


@pytest.mark.parametrize("mode,expected", [(ZeroDelta.HOLD, 0), (ZeroDelta.WORSE, -1), (ZeroDelta.BETTER, 1)])
def test_zero_delta_options(mode, expected):
    interp = PAPER_LITERAL.replace(zero_delta=mode).as_array()
    assert outcome_sign(0.0, interp) == expected
    assert outcome_sign(1e-12, interp) == 1 and outcome_sign(-1e-12, interp) == -1


def test_distance_readings():
    p = SLIPParams()
    rec = np.empty(N_OUT)
    status = euler_episode(40.0, 20000.0, p.as_array(), p.n_steps, rec)  # falls backwards
    res = run_episode(40.0, 20000.0)
    assert res.distance < 0
    d = {m: episode_distance(status, rec, PAPER_LITERAL.replace(distance=m).as_array(), p.as_array())
         for m in Distance}
    assert d[Distance.BODY_X] == res.distance
    assert d[Distance.ABS_BODY_X] == -res.distance
    assert d[Distance.NOMINAL] == pytest.approx(p.vx0 * res.duration)
    assert d[Distance.PATH_LENGTH] >= abs(res.distance)


# --- lifetimes --------------------------------------------------------------------------

def test_lifetime_by_hand_for_three_episodes():
    # literal reading (degrees, D = body x, D_0 = 0) and the best angle rule set
    interp = PAPER_LITERAL.replace(max_episodes=3)
    res = run_lifetime(50.0, 20000.0, TOP_ANGLE, None, interp)
    d1 = run_episode(50.0, 20000.0).distance
    a2 = 50.0 + 0.67 / (2.0 + d1)             # ΔD = D1 − 0 > 0: increase per Eq. 1
    d2 = run_episode(a2, 20000.0).distance
    a3 = a2 - 0.23 if d2 < d1 else a2 + 0.67 / (2.0 + (d2 - d1))
    d3 = run_episode(a3, 20000.0).distance
    np.testing.assert_allclose(res.log[:, 0], [50.0, a2, a3], rtol=0, atol=1e-12)
    np.testing.assert_allclose(res.log[:, 2], [d1, d2, d3], rtol=0, atol=1e-12)
    np.testing.assert_allclose(res.log[1:, 3], [d2 - d1, d3 - d2], atol=1e-12)
    assert res.end is LifetimeEnd.EXHAUSTED and res.episodes == 3


def test_stable_start_succeeds_in_one_episode():
    res = run_lifetime(68.0, 20000.0, TOP_ANGLE)
    assert res.success and res.episodes == 1


def test_leaving_the_angle_range_is_unsuitable():
    res = run_lifetime(20.0, 20000.0, RuleSet.parse("Decrease, Fixed, Fixed, 1.0, 1.0"), interpretation=PAPER_LITERAL)
    assert res.end is LifetimeEnd.UNSUITABLE and res.alpha < 20.0


def test_infinite_stiffness_is_unsuitable_not_stable():
    huge = RuleSet(True, True, True, 1e306, 1e306)  # × 10^4 overflows to inf
    res = run_lifetime(40.0, 20000.0, None, huge, PAPER_LITERAL)
    assert res.end is LifetimeEnd.UNSUITABLE and math.isinf(res.stiffness)


OPTION = st.fixed_dictionaries({
    "first_delta": st.sampled_from(FirstDelta), "zero_delta": st.sampled_from(ZeroDelta),
    "eq1_denominator": st.sampled_from(Eq1Denominator), "amount_pairing": st.sampled_from(AmountPairing),
    "angle_unit": st.sampled_from(AngleUnit), "success": st.sampled_from(SuccessCriterion),
    "distance": st.sampled_from(Distance), "unfixed_scaling": st.sampled_from(UnfixedScaling),
    "joint_update": st.sampled_from(JointUpdate),
})
RULE = st.sampled_from(all_rule_sets())


@settings(max_examples=25, deadline=None)
@given(opt=OPTION, alpha=st.floats(20.0, 90.0), k=st.floats(2000.0, 60000.0),
       angle=st.one_of(st.none(), RULE), stiffness=st.one_of(st.none(), RULE))
def test_kernel_lifetime_matches_naive_reference(opt, alpha, k, angle, stiffness):
    interp = Interpretation(max_episodes=6, **opt)
    params = SLIPParams(duration=2.0)
    res = run_lifetime(alpha, k, angle, stiffness, interp, params)
    end, log = naive_lifetime(alpha, k, angle, stiffness, interp, params)
    assert res.end.label == end
    np.testing.assert_array_equal(res.log, np.array(log))  # bit for bit, NaN where ΔD is undefined


def test_batch_matches_single_lifetimes_with_and_without_memo():
    grid = Grid(n_alpha=6, n_stiffness=5)
    params = SLIPParams()
    first = FirstEpisodes.run(grid, params)
    rules = rules_array(all_rule_sets()[::37])
    a_status, a_out = run_pairs(rules, rules, True, True, first, DEFAULT)
    for r in (0, 5, len(rules) - 1):
        for s in (0, 7, 29):
            single = run_lifetime(first.alpha0[s], first.stiffness0[s], all_rule_sets()[::37][r],
                                  all_rule_sets()[::37][r], DEFAULT, params)
            assert int(single.end) == a_status[r, s]
            assert single.episodes == a_out[r, s, 0]
    no_memo = run_lifetimes(RulePairs(rules, rules, True, True), first, DEFAULT, engine="scalar", cache_rows=0)
    np.testing.assert_array_equal(no_memo.end, a_status)
    np.testing.assert_array_equal(no_memo.episodes, a_out[:, :, 0])
    np.testing.assert_array_equal(no_memo.alpha, a_out[:, :, 1])
    np.testing.assert_array_equal(no_memo.stiffness, a_out[:, :, 2])
    np.testing.assert_array_equal(no_memo.distance, a_out[:, :, 3])


def test_batch_is_the_same_on_one_thread():
    import numba

    grid = Grid(n_alpha=8, n_stiffness=6)
    params = SLIPParams()
    first = FirstEpisodes.run(grid, params)
    rules = rules_array(all_rule_sets()[::50])
    zero = np.zeros_like(rules)
    s2, o2 = run_pairs(rules, zero, True, False, first, DEFAULT)
    old = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        s1, o1 = run_pairs(rules, zero, True, False, first, DEFAULT)
    finally:
        numba.set_num_threads(old)
    np.testing.assert_array_equal(s1, s2)
    np.testing.assert_array_equal(o1, o2)


def test_interpretation_round_trips_and_validates():
    for interp in (DEFAULT, PAPER_LITERAL):
        assert Interpretation.from_dict(interp.to_dict()) == interp
        # then the sensing noise's σ and seed, and whether the learner holds after a stable episode
        assert len(interp.as_array()) == len(INTERPRETATION_FIELDS) + 3
        assert interp.as_array()[-3:].tolist() == [0.0, 0.0, 0.0]
        assert interp.as_array(0.5, 7, True)[-3:].tolist() == [0.5, 7.0, 1.0]
    with pytest.raises(ValueError):
        Interpretation(angle_unit="gradians")
    with pytest.raises(ValueError):
        Interpretation(max_episodes=0)


@pytest.mark.parametrize("pairing", list(AmountPairing))
def test_r5_changes_lifetimes_only_where_uses_r5_says(pairing):
    grid = Grid(n_alpha=6, n_stiffness=5)
    params = SLIPParams(duration=3.0)
    first = FirstEpisodes.run(grid, params)
    interp = PAPER_LITERAL.replace(amount_pairing=pairing)
    differs = []
    for column in ("Increase, Fixed, Unfixed", "Increase, Unfixed, Fixed", "Decrease, Fixed, Unfixed",
                   "Decrease, Unfixed, Fixed", "Increase, Unfixed, Unfixed", "Decrease, Fixed, Fixed"):
        rules = [RuleSet.parse(f"{column}, 0.34, {r5}") for r5 in (0.01, 0.67)]
        outs = [run_pairs(rules_array([r]), rules_array([r]), True, True, first, interp)[1] for r in rules]
        same = np.array_equal(outs[0], outs[1])
        if not rules[0].uses_r5(pairing):
            assert same, column
        differs.append(not same)
    assert any(differs)  # where R5 is used it does matter


def test_rule_at_is_the_rule_row_in_its_layout():
    assert (R_DIRECTION, R_INCREASE_FIXED, R_DECREASE_FIXED, R_R4, R_R5) == tuple(range(N_RULE))
    rules = rules_array(all_rule_sets())
    for r in (0, 417, 799):
        assert rule_at(rules, r) == tuple(rules[r])
