"""The paper's baseline (§3.1, Fig. 3) as a regression test."""

import numpy as np
import pytest

from slipadapt import Grid, SLIPParams, baseline_map, load_baseline, save_baseline
from slipadapt.simulation.episode import run_episode


def test_baseline_is_60_of_1600():
    bmap = baseline_map()
    assert bmap.grid.size == 1600
    assert bmap.stable_count == 60
    assert bmap.success_rate == pytest.approx(3.75)


def test_baseline_map_agrees_with_single_episodes():
    bmap = baseline_map()
    rng = np.random.default_rng(0)
    for i, j in rng.integers(0, 40, size=(20, 2)):
        res = run_episode(bmap.grid.alpha_deg[i], bmap.grid.stiffness[j])
        assert res.stable == bmap.stable[i, j]
        assert res.distance == bmap.distance[i, j]


def test_stable_region_is_a_j_shape():
    # §3.1: "This area of stability is ... referred as J-Figure": a narrow band
    # whose angle grows with stiffness, nothing stable at shallow angles
    bmap = baseline_map()
    a, k = np.meshgrid(bmap.grid.alpha_deg, bmap.grid.stiffness, indexing="ij")
    soft = bmap.stable & (k < 20000)
    stiff = bmap.stable & (k > 40000)
    assert soft.any() and stiff.any()
    assert a[stiff].mean() > a[soft].mean() + 10.0
    assert not bmap.stable[bmap.grid.alpha_deg < 45].any()


def test_baseline_round_trips_through_store(tmp_path):
    bmap = baseline_map(Grid(n_alpha=7, n_stiffness=5), SLIPParams(duration=2.0))
    save_baseline(bmap, tmp_path)
    back = load_baseline(tmp_path)
    assert back.grid == bmap.grid and back.params == bmap.params
    np.testing.assert_array_equal(back.stable, bmap.stable)
    np.testing.assert_array_equal(back.distance, bmap.distance)
    assert back.metadata["integrator"] == "euler"
    assert "slipadapt_version" in back.metadata
