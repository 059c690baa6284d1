"""Rule families (issue 14): the compiled steps against the naive reference, the engines against each other,
and the paper family against the paper's rule sets."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from naive import naive_family_lifetime

from slipadapt import SLIPParams
from slipadapt.errors import InputError
from slipadapt.model.families import FAMILIES, family
from slipadapt.model.grid import Grid
from slipadapt.model.interpretation import (
    DEFAULT,
    Distance,
    FirstDelta,
    Interpretation,
    JointUpdate,
    SuccessCriterion,
    ZeroDelta,
)
from slipadapt.model.rules import RuleSet
from slipadapt.simulation.engine import FirstEpisodes, RulePairs, run_lifetimes
from slipadapt.simulation.families import FamilyLearner, learner_for
from slipadapt.simulation.lifetime import run_lifetime

COMPILED = ("direction", "adaptive", "fall")
UNIT = st.lists(st.floats(0.0, 1.0, exclude_max=True), min_size=12, max_size=12)
OPTION = st.fixed_dictionaries({
    "first_delta": st.sampled_from(FirstDelta), "zero_delta": st.sampled_from(ZeroDelta),
    "success": st.sampled_from(SuccessCriterion),
    "distance": st.sampled_from([Distance.BODY_X, Distance.NOMINAL, Distance.FOOT_X, Distance.ABS_BODY_X]),
})


def _candidate(name, u):
    fam = family(name)
    return fam.decode(u[:fam.dimension])


@settings(max_examples=40, deadline=None)
@given(name=st.sampled_from(COMPILED), u=UNIT, opt=OPTION, alpha=st.floats(20.0, 90.0),
       k=st.floats(2000.0, 60000.0))
def test_family_lifetime_matches_naive_reference(name, u, opt, alpha, k):
    interp = Interpretation(max_episodes=8, **opt)
    params = SLIPParams(duration=2.0)
    values = _candidate(name, u)
    res = run_lifetime(alpha, k, interpretation=interp, params=params, family=learner_for(name, [values], interp))
    end, log = naive_family_lifetime(alpha, k, name, values, interp, params)
    assert res.end.label == end
    np.testing.assert_array_equal(res.log, np.array(log))


@pytest.mark.parametrize("name", FAMILIES)
def test_batch_engines_agree_with_single_lifetimes(name):
    grid = Grid(n_alpha=7, n_stiffness=6)
    params = SLIPParams()
    first = FirstEpisodes.run(grid, params)
    rng = np.random.default_rng(5)
    fam = family(name)
    cands = [fam.decode(rng.random(fam.dimension)) for _ in range(6)]
    learner = learner_for(name, cands, DEFAULT)
    scalar = run_lifetimes(learner, first, DEFAULT, engine="scalar")
    lanes = run_lifetimes(learner, first, DEFAULT, engine="lanes")
    for field in ("end", "episodes", "alpha", "stiffness", "distance"):
        np.testing.assert_array_equal(getattr(scalar, field), getattr(lanes, field))
    for r in (0, 3, 5):
        for s in (0, 11, 41):
            one = run_lifetime(first.alpha0[s], first.stiffness0[s], params=params,
                               family=learner_for(name, [cands[r]], DEFAULT))
            assert int(one.end) == scalar.end[r, s]
            assert one.episodes == scalar.episodes[r, s]
            assert one.alpha == scalar.alpha[r, s] and one.stiffness == scalar.stiffness[r, s]


@settings(max_examples=8, deadline=None)
@given(name=st.sampled_from(tuple(FAMILIES)), u=UNIT, opt=OPTION, seed=st.integers(0, 2**16))
def test_batch_engines_match_single_lifetimes_under_any_reading(name, u, opt, seed):
    interp = Interpretation(max_episodes=12, **opt)
    first = FirstEpisodes.run(Grid(n_alpha=3, n_stiffness=3), SLIPParams(duration=3.0))
    fam = family(name)
    rng = np.random.default_rng(seed)
    cands = [fam.decode(u[:fam.dimension])] + [fam.decode(rng.random(fam.dimension)) for _ in range(2)]
    batch = run_lifetimes(learner_for(name, cands, interp), first, interp, engine="scalar")
    lanes = run_lifetimes(learner_for(name, cands, interp), first, interp, engine="lanes")
    np.testing.assert_array_equal(batch.end, lanes.end)
    np.testing.assert_array_equal(batch.alpha, lanes.alpha)
    for r in range(3):
        for s in (0, 4, 8):
            one = run_lifetime(first.alpha0[s], first.stiffness0[s], interpretation=interp,
                               params=SLIPParams(duration=3.0), family=learner_for(name, [cands[r]], interp))
            assert int(one.end) == batch.end[r, s] and one.episodes == batch.episodes[r, s]
            assert one.alpha == batch.alpha[r, s] and one.stiffness == batch.stiffness[r, s]


def test_results_do_not_depend_on_the_threads():
    import numba

    first = FirstEpisodes.run(Grid(n_alpha=6, n_stiffness=6), SLIPParams())
    fam = family("fall")
    rng = np.random.default_rng(2)
    learner = learner_for("fall", [fam.decode(rng.random(fam.dimension)) for _ in range(4)], DEFAULT)
    many = run_lifetimes(learner, first, DEFAULT)
    old = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        one = run_lifetimes(learner, first, DEFAULT)
    finally:
        numba.set_num_threads(old)
    np.testing.assert_array_equal(many.end, one.end)
    np.testing.assert_array_equal(many.alpha, one.alpha)


@pytest.mark.parametrize("joint", ["simultaneous", "alternating"])
def test_paper_family_is_the_papers_rule_sets(joint):
    grid = Grid(n_alpha=8, n_stiffness=8)
    first = FirstEpisodes.run(grid, SLIPParams())
    angle = RuleSet.parse("Increase, Unfixed, Fixed, 0.67, 0.23")
    stiffness = RuleSet.parse("Increase, Fixed, Fixed, 0.89, 1.00")

    def values(adapt):
        return {"angle_r1": "Increase", "angle_r2": "Unfixed", "angle_r3": "Fixed", "angle_r4": 0.67,
                "angle_r5": 0.23, "stiffness_r1": "Increase", "stiffness_r2": "Fixed", "stiffness_r3": "Fixed",
                "stiffness_r4": 0.89, "stiffness_r5": 1.0, "joint_update": joint, "adapt": adapt}

    interp = DEFAULT.replace(joint_update=JointUpdate.ALTERNATING if joint == "alternating" else
                             JointUpdate.SIMULTANEOUS)
    family_run = run_lifetimes(learner_for("paper", [values(a) for a in ("both", "angle", "stiffness")], DEFAULT),
                               first, DEFAULT)
    for row, (a, s) in enumerate([(angle, stiffness), (angle, None), (None, stiffness)]):
        # a single-parameter rule set has no joint update; the family learns it as the paper does
        reading = interp if row == 0 else DEFAULT
        direct = run_lifetimes(RulePairs.of(a, s), first, reading)
        np.testing.assert_array_equal(family_run.end[row], direct.end[0])
        np.testing.assert_array_equal(family_run.alpha[row], direct.alpha[0])
        np.testing.assert_array_equal(family_run.stiffness[row], direct.stiffness[0])


def test_fall_family_reads_the_fall_side():
    # a rule that climbs after a backward fall and descends after a forward one reaches the J from both
    # sides; the mirror image runs away from it
    values = dict(forward_alpha=-6.0, forward_stiffness=0.0, backward_alpha=6.0, backward_stiffness=0.0,
                  gamma=0.9)
    mirror = dict(values, forward_alpha=6.0, backward_alpha=-6.0)
    first = FirstEpisodes.run(Grid(n_alpha=10, n_stiffness=10), SLIPParams())
    out = run_lifetimes(learner_for("fall", [values, mirror], DEFAULT), first, DEFAULT)
    good, bad = out.successes
    assert good > 80 and bad < 30


def test_unit_cube_coding_covers_each_space():
    for fam in FAMILIES.values():
        low = fam.decode(np.zeros(fam.dimension))
        high = fam.decode(np.full(fam.dimension, 1.0))
        for p in fam.parameters:
            if p.kind == "choice":
                assert low[p.name] == p.choices[0] and high[p.name] == p.choices[-1]
            else:
                assert low[p.name] == pytest.approx(p.low) and high[p.name] == pytest.approx(p.high)
        assert fam.check(low) == low


def test_bad_candidates_are_refused_with_their_reason():
    fam = family("direction")
    good = fam.decode(np.full(fam.dimension, 0.5))
    with pytest.raises(InputError, match="step_alpha"):
        fam.check(dict(good, step_alpha=100.0))
    with pytest.raises(InputError, match="missing first_alpha"):
        fam.check({k: v for k, v in good.items() if k != "first_alpha"})
    with pytest.raises(InputError, match="unknown"):
        fam.check(dict(good, colour="red"))
    with pytest.raises(InputError, match="first_stiffness must be one of"):
        fam.check(dict(good, first_stiffness="sideways"))
    with pytest.raises(InputError, match="family must be one of"):
        family("genetic")


def test_family_learner_is_a_learner_of_its_rows():
    learner = learner_for("adaptive", [family("adaptive").decode(np.full(6, 0.3))] * 3)
    assert isinstance(learner, FamilyLearner) and learner.n_pairs == 3 and not learner.senses_fall
    assert learner_for("fall", [family("fall").decode(np.full(5, 0.3))]).senses_fall
