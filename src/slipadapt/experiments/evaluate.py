"""Judging learners on any set of starts (issue 14): the training grid or starts they never saw.

A learner is scored as the paper scores it (§2.2): the share of starts
whose lifetime ends in success. Every candidate of a batch runs in one
engine call, so that each start's episode memo serves them all. The
starts' first episodes are run once per (start set, constants, integrator)
and kept for the next batch.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..model.integrators import DEFAULT_INTEGRATOR
from ..model.interpretation import Interpretation
from ..model.params import SLIPParams
from ..model.startset import StartSet
from ..model.status import LifetimeEnd
from ..simulation.engine import FirstEpisodes, run_lifetimes
from ..simulation.families import learner_for


@functools.lru_cache(maxsize=8)
def first_episodes(starts: StartSet, params: SLIPParams, integrator: str, part: int = 0,
                   parts: int = 1) -> FirstEpisodes:
    """The first episodes of ``starts`` (or of its share ``part`` of ``parts``: every ``parts``-th start from
    ``part``), kept for the next call with the same arguments."""
    alpha0, k0 = starts.pairs()
    grid = starts.grid if starts.kind == "grid" and parts == 1 else None
    return FirstEpisodes.at(alpha0[part::parts], k0[part::parts], params, integrator, grid)


@dataclass(frozen=True)
class Scores:
    """Outcomes of a batch of candidates on one start set: counts per candidate."""

    starts: StartSet
    successes: np.ndarray
    unsuitable: np.ndarray
    exhausted: np.ndarray

    @property
    def rates(self) -> np.ndarray:
        """Success rates, % of the starts."""
        return 100.0 * self.successes / self.starts.size

    def __add__(self, other: "Scores") -> "Scores":
        return Scores(self.starts, self.successes + other.successes, self.unsuitable + other.unsuitable,
                      self.exhausted + other.exhausted)


def score(name: str, candidates: list[dict], starts: StartSet, interpretation: Interpretation | None = None,
          params: SLIPParams | None = None, integrator: str = DEFAULT_INTEGRATOR, part: int = 0,
          parts: int = 1) -> Scores:
    """Run every candidate of family ``name`` from every start of ``starts`` (or of its share ``part`` of
    ``parts``, which sum to the whole: results never depend on how the starts are shared)."""
    interp = Interpretation() if interpretation is None else interpretation
    params = SLIPParams() if params is None else params
    first = first_episodes(starts, params, integrator, part, parts)
    out = run_lifetimes(learner_for(name, candidates, interp), first, interp)
    counts = [(out.end == int(code)).sum(axis=1).astype(np.int64)
              for code in (LifetimeEnd.SUCCESS, LifetimeEnd.UNSUITABLE, LifetimeEnd.EXHAUSTED)]
    return Scores(starts, *counts)


def score_part(chunk, name, candidates, starts, interpretation, params, integrator, parts) -> Scores:
    """:func:`score` on share ``chunk`` of ``parts`` (a Dask task body)."""
    return score(name, candidates, starts, interpretation, params, integrator, int(chunk), int(parts))


def success_on(learner, starts: StartSet, interpretation: Interpretation | None = None,
               params: SLIPParams | None = None, integrator: str = DEFAULT_INTEGRATOR) -> dict:
    """Outcome counts of one learner (any learner :func:`~slipadapt.simulation.engine.run_lifetimes` takes,
    its first row) from every start of ``starts``: successes, success rate (%), unsuitable, exhausted."""
    interp = Interpretation() if interpretation is None else interpretation
    params = SLIPParams() if params is None else params
    alpha0, _ = starts.pairs()
    if alpha0.size and (alpha0.min() < interp.alpha_min or alpha0.max() > interp.alpha_max):
        raise InputError(f"start angles must lie inside the learning range [{interp.alpha_min}, "
                         f"{interp.alpha_max}]°")
    out = run_lifetimes(learner, first_episodes(starts, params, integrator), interp)
    end = out.end[0]
    n = int((end == int(LifetimeEnd.SUCCESS)).sum())
    return {**starts.to_dict(), "successes": n, "success_rate": 100.0 * n / starts.size,
            "unsuitable": int((end == int(LifetimeEnd.UNSUITABLE)).sum()),
            "exhausted": int((end == int(LifetimeEnd.EXHAUSTED)).sum()), "integrator": integrator}
