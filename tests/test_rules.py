"""Rule sets: parsing, printing and enumeration (§2.2, Fig. 2)."""

import pytest
from hypothesis import given
from hypothesis import strategies as st

from slipadapt.errors import InputError
from slipadapt.model.rules import AMOUNTS, RuleSet, all_rule_sets


def test_amounts_are_the_tables_values():
    assert AMOUNTS == (0.01, 0.12, 0.23, 0.34, 0.45, 0.56, 0.67, 0.78, 0.89, 1.0)


def test_800_distinct_rule_sets_in_8_columns_of_100():
    rules = all_rule_sets()
    assert len(rules) == 800 and len(set(rules)) == 800
    columns = [r.column for r in rules]
    assert [columns.count(c) for c in range(8)] == [100] * 8
    assert columns == sorted(columns)


@pytest.mark.parametrize("rule", all_rule_sets())
def test_round_trip_of_every_rule_set(rule):
    assert RuleSet.parse(str(rule)) == rule


@given(st.booleans(), st.booleans(), st.booleans(), st.sampled_from(AMOUNTS), st.sampled_from(AMOUNTS))
def test_round_trip_property(r1, r2, r3, r4, r5):
    rule = RuleSet(r1, r2, r3, r4, r5)
    assert RuleSet.parse(str(rule)) == rule
    assert str(RuleSet.parse(str(rule))) == str(rule)


def test_parses_the_papers_notation_with_brackets_and_case():
    assert RuleSet.parse("[Increase, Fixed, Fixed, 0.89, 1]") == RuleSet(True, True, True, 0.89, 1.0)
    assert str(RuleSet.parse("decrease, unfixed, FIXED, 0.67, 0.23")) == "Decrease, Unfixed, Fixed, 0.67, 0.23"


@pytest.mark.parametrize("text", [
    "", "Increase, Unfixed, Fixed, 0.67", "Increase, Unfixed, Fixed, 0.67, 0.23, 1",
    "Up, Unfixed, Fixed, 0.67, 0.23", "Increase, Maybe, Fixed, 0.67, 0.23",
    "Increase, Unfixed, Loose, 0.67, 0.23", "Increase, Unfixed, Fixed, abc, 0.23",
    "Increase, Unfixed, Fixed, 0.67, nan", "Increase, Unfixed, Fixed, -0.1, 0.23",
    "Increase, Unfixed, Fixed, 0.67, inf",
])
def test_malformed_rule_sets_are_refused(text):
    with pytest.raises(InputError):
        RuleSet.parse(text)


def test_when_r5_is_used_depends_on_the_pairing():
    from slipadapt.model.interpretation import AmountPairing

    bw, inc_dec = AmountPairing.BETTER_WORSE, AmountPairing.INCREASE_DECREASE
    assert not RuleSet.parse("Increase, Unfixed, Unfixed, 0.12, 0.45").uses_r5(bw)
    assert RuleSet.parse("Increase, Fixed, Unfixed, 0.12, 0.45").behaviour(bw) == "Increase, Fixed, Unfixed, 0.12, ·"
    assert RuleSet.parse("Increase, Unfixed, Fixed, 0.12, 0.45").uses_r5(bw)
    assert RuleSet.parse("Decrease, Fixed, Unfixed, 0.12, 0.45").uses_r5(bw)
    assert not RuleSet.parse("Decrease, Fixed, Unfixed, 0.12, 0.45").uses_r5(inc_dec)
    decrease = "Decrease, Unfixed, Fixed, 0.12, 0.45"
    assert RuleSet.parse(decrease).behaviour(inc_dec) == decrease
