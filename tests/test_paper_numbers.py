"""The chosen interpretation's numbers, as regression tests (issue 3).

These pin what this code computes, not what the paper prints: the report
sets the two side by side. Counts are out of 1600 starts.
"""

import pytest

from slipadapt.experiments.success import success_map
from slipadapt.model import paper
from slipadapt.model.grid import Grid
from slipadapt.model.interpretation import DEFAULT, PAPER_LITERAL
from slipadapt.model.params import SLIPParams
from slipadapt.simulation.engine import FirstEpisodes


@pytest.fixture(scope="module")
def first():
    return FirstEpisodes.run(Grid(), SLIPParams())


def successes(first, angle=None, stiffness=None, interp=DEFAULT):
    return success_map(angle, stiffness, interpretation=interp, first=first).successes


def test_table1_rule_sets(first):
    assert [successes(first, r) for r, _ in paper.TABLE1] == [1185, 1123, 1087, 1123, 1067]


def test_table2_rule_sets(first):
    assert [successes(first, None, r) for r, _ in paper.TABLE2] == [784, 778, 744, 719, 776]


def test_fig7_pair(first):
    assert successes(first, paper.TABLE1[0][0], paper.TABLE2[0][0]) == 1091


def test_literal_reading_numbers_quoted_in_the_issue(first):
    # issue 3: "about 15% for the top angle rule set ... about 48% for the top
    # stiffness rule set ... about 39% for the Fig. 7 combination"
    assert successes(first, paper.TABLE1[0][0], interp=PAPER_LITERAL) == 243
    assert successes(first, None, paper.TABLE2[0][0], interp=PAPER_LITERAL) == 763
    assert successes(first, paper.TABLE1[0][0], paper.TABLE2[0][0], interp=PAPER_LITERAL) == 629


@pytest.mark.slow
def test_full_sweeps_of_the_default_reading(tmp_path):
    from slipadapt.experiments.sweep import run_sweep

    angle = run_sweep("angle", tmp_path / "a")
    stiffness = run_sweep("stiffness", tmp_path / "s")
    assert angle.successes.max() == 1351
    assert (stiffness.successes > 60).all()
    assert [str(r) for r, _ in stiffness.top(1)] == ["Increase, Fixed, Fixed, 0.89, 1.00"]
