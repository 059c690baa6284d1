"""Shared test helpers built on the public engine."""

import numpy as np

from slipadapt.simulation.engine import RulePairs, run_lifetimes


def run_pairs(angle_rules, stiffness_rules, adapt_angle, adapt_stiffness, first, interp, engine="lanes"):
    """(end codes, records) of every rule pair from every start; a record is (episodes, α, k, D)."""
    o = run_lifetimes(RulePairs(angle_rules, stiffness_rules, adapt_angle, adapt_stiffness), first, interp, engine)
    return o.end, np.stack([o.episodes.astype(float), o.alpha, o.stiffness, o.distance], axis=-1)
