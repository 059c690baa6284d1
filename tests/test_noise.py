"""Start-state and sensing noise (issue 12): the draws, their references, and bit-identity when off."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from naive import naive_lifetime
from scipy import stats

from slipadapt.errors import InputError
from slipadapt.kernels.sensing import sense_normals
from slipadapt.model.grid import Grid
from slipadapt.model.interpretation import DEFAULT, PAPER_LITERAL, Interpretation
from slipadapt.model.noise import Sensing, StartNoise
from slipadapt.model.params import SLIPParams
from slipadapt.model.rules import RuleSet, all_rule_sets, rules_array
from slipadapt.simulation.engine import FirstEpisodes, RulePairs, run_lifetimes
from slipadapt.simulation.lifetime import run_lifetime

MASK = (1 << 64) - 1
GOLDEN = 0x9E3779B97F4A7C15


def _mix(h: int) -> int:
    h = ((h ^ (h >> 30)) * 0xBF58476D1CE4E5B9) & MASK
    h = ((h ^ (h >> 27)) * 0x94D049BB133111EB) & MASK
    return h ^ (h >> 31)


def reference_normal(seed: int, s: int, e: int) -> float:
    """The sensing draw written with Python's integers, straight from kernels/sensing.py's description."""
    h = _mix((seed + GOLDEN) & MASK)
    h = _mix(h ^ ((s + GOLDEN) & MASK))
    h = _mix(h ^ ((e + GOLDEN) & MASK))
    g = _mix((h + GOLDEN) & MASK)
    u1 = ((h >> 11) + 0.5) * 2.0 ** -53
    u2 = (g >> 11) * 2.0 ** -53
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


@settings(max_examples=200, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), s=st.integers(0, 10**6), e=st.integers(0, 10**4))
def test_sensing_draw_matches_reference(seed, s, e):
    got = sense_normals(seed, np.array([s]), np.array([e]))[0]
    assert got == pytest.approx(reference_normal(seed, s, e), rel=1e-14, abs=1e-14)


def test_sensing_draws_are_standard_normal_and_independent():
    s = np.repeat(np.arange(400), 250)
    e = np.tile(np.arange(250), 400)
    z = sense_normals(3, s, e)
    assert abs(z.mean()) < 0.01 and abs(z.std() - 1.0) < 0.01
    assert stats.kstest(z, "norm").pvalue > 1e-3
    # neighbouring starts, episodes and seeds are uncorrelated
    grid = z.reshape(400, 250)
    assert abs(np.corrcoef(grid[:-1].ravel(), grid[1:].ravel())[0, 1]) < 0.02
    assert abs(np.corrcoef(grid[:, :-1].ravel(), grid[:, 1:].ravel())[0, 1]) < 0.02
    assert abs(np.corrcoef(z, sense_normals(4, s, e))[0, 1]) < 0.02


def test_start_noise_is_reproducible_and_shares_draws_across_sigma():
    a = StartNoise(0.01, 0.1, seed=5).draw(1600)
    assert np.array_equal(a, StartNoise(0.01, 0.1, seed=5).draw(1600))
    assert not np.array_equal(a, StartNoise(0.01, 0.1, seed=6).draw(1600))
    b = StartNoise(0.05, 0.5, seed=5).draw(1600)
    np.testing.assert_allclose(b - [1.0, 5.0], 5 * (a - [1.0, 5.0]), rtol=1e-9, atol=1e-12)
    assert abs(a[:, 0].std() - 0.01) < 0.001 and abs(a[:, 1].std() - 0.1) < 0.01
    only_height = StartNoise(0.05, 0.0, seed=5).draw(1600)
    assert (only_height[:, 1] == 5.0).all()


@pytest.mark.parametrize("bad", [dict(height_sigma=-0.01), dict(speed_sigma=-1), dict(height_sigma=float("nan")),
                                 dict(speed_sigma=10.0), dict(seed=-1), dict(seed=2**32), dict(seed=1.5)])
def test_start_noise_refuses_bad_values(bad):
    with pytest.raises(InputError):
        StartNoise(**bad)


@pytest.mark.parametrize("bad", [dict(sigma=-0.1), dict(sigma=float("inf")), dict(seed=-3), dict(seed="1")])
def test_sensing_refuses_bad_values(bad):
    with pytest.raises(InputError):
        Sensing(**bad)


GRID = Grid(n_alpha=8, n_stiffness=6)
RULES = all_rule_sets()[::53]


@pytest.mark.parametrize("integrator", ["euler", "exact"])
def test_start_states_match_one_start_at_a_time(integrator):
    """The reference for start-state noise: each start run alone with its drawn apex as the model's own."""
    params = SLIPParams(duration=3.0)
    apex = StartNoise(0.05, 0.5, seed=2).draw(GRID.size, params)
    first = FirstEpisodes.run(GRID, params, integrator, apex)
    learner = RulePairs.one_parameter("angle", rules_array(RULES))
    batch = {e: run_lifetimes(learner, first, DEFAULT, engine=e) for e in ("lanes", "scalar")}
    alpha0, k0 = GRID.pairs()
    for s in range(0, GRID.size, 5):
        own = dataclasses.replace(params, y0=apex[s, 0], vx0=apex[s, 1])
        alone = FirstEpisodes.at(alpha0[s:s + 1], k0[s:s + 1], own, integrator)
        assert alone.status[0] == first.status[s]
        np.testing.assert_array_equal(alone.record[0], first.record[s])
        one = run_lifetimes(learner, alone, DEFAULT, engine="scalar")
        for engine, out in batch.items():
            np.testing.assert_array_equal(out.end[:, s], one.end[:, 0], err_msg=engine)
            np.testing.assert_array_equal(out.alpha[:, s], one.alpha[:, 0], err_msg=engine)
            np.testing.assert_array_equal(out.episodes[:, s], one.episodes[:, 0], err_msg=engine)


def test_no_noise_is_bit_identical_to_the_noiseless_engine():
    params = SLIPParams(duration=3.0)
    plain = FirstEpisodes.run(GRID, params)
    same = FirstEpisodes.run(GRID, params, apex=np.tile([params.y0, params.vx0], (GRID.size, 1)))
    np.testing.assert_array_equal(plain.record, same.record)
    learner = RulePairs.one_parameter("stiffness", rules_array(RULES))
    a = run_lifetimes(learner, plain, PAPER_LITERAL)
    for b in (run_lifetimes(learner, same, PAPER_LITERAL), run_lifetimes(learner, plain, PAPER_LITERAL,
                                                                          sensing=Sensing(0.0, 9))):
        for k in ("end", "episodes", "alpha", "stiffness", "distance"):
            np.testing.assert_array_equal(getattr(a, k), getattr(b, k))


@settings(max_examples=15, deadline=None)
@given(alpha=st.floats(25.0, 85.0), k=st.floats(3000.0, 50000.0), sigma=st.sampled_from([0.1, 1.0, 5.0]),
       seed=st.integers(0, 2**32 - 1), start=st.integers(0, 5000), rule=st.sampled_from(all_rule_sets()))
def test_sensing_lifetime_matches_naive_reference(alpha, k, sigma, seed, start, rule):
    interp = Interpretation(max_episodes=8)
    params = SLIPParams(duration=2.0)
    res = run_lifetime(alpha, k, rule, None, interp, params, sensing=Sensing(sigma, seed), start=start)
    end, log = naive_lifetime(alpha, k, rule, None, interp, params,
                              noise=lambda e: sigma * reference_normal(seed, start, e))
    assert res.end.label == end
    np.testing.assert_allclose(res.log, np.array(log), rtol=1e-12, atol=1e-12)


def test_sensing_engines_agree_and_keep_episodes_deterministic():
    params = SLIPParams(duration=3.0)
    first = FirstEpisodes.run(GRID, params)
    learner = RulePairs(rules_array(RULES), rules_array(RULES[::-1]), True, True)
    sensing = Sensing(0.5, 11)
    a = run_lifetimes(learner, first, DEFAULT, sensing=sensing)
    b = run_lifetimes(learner, first, DEFAULT, engine="scalar", sensing=sensing)
    c = run_lifetimes(learner, first, DEFAULT, engine="scalar", sensing=sensing, cache_rows=0)
    for k in ("end", "episodes", "alpha", "stiffness"):
        np.testing.assert_array_equal(getattr(a, k), getattr(b, k))
        np.testing.assert_array_equal(getattr(a, k), getattr(c, k))  # the memo serves noisy runs unchanged
    assert not np.array_equal(a.alpha, run_lifetimes(learner, first, DEFAULT).alpha)


def test_the_memo_still_serves_most_episodes_under_sensing_noise():
    first = FirstEpisodes.run(Grid(), SLIPParams())
    learner = RulePairs.one_parameter("angle", rules_array(all_rule_sets()[:40]))
    for sensing in (None, Sensing(1.0, 0)):
        stats = run_lifetimes(learner, first, DEFAULT, sensing=sensing).stats
        assert stats["memo_episodes"] > 2 * stats["simulated_episodes"]


def test_sensing_rerun_with_a_seed_is_identical_and_seeds_differ():
    first = FirstEpisodes.run(GRID, SLIPParams(duration=3.0))
    learner = RulePairs.one_parameter("angle", rules_array(RULES))
    a = run_lifetimes(learner, first, DEFAULT, sensing=Sensing(1.0, 4))
    b = run_lifetimes(learner, first, DEFAULT, sensing=Sensing(1.0, 4))
    c = run_lifetimes(learner, first, DEFAULT, sensing=Sensing(1.0, 5))
    np.testing.assert_array_equal(a.alpha, b.alpha)
    assert not np.array_equal(a.alpha, c.alpha)


def test_run_lifetime_refuses_a_bad_start_index():
    with pytest.raises(InputError):
        run_lifetime(60.0, 20000.0, RuleSet.parse(str(all_rule_sets()[0])), None, DEFAULT,
                     sensing=Sensing(0.1, 1), start=-1)
