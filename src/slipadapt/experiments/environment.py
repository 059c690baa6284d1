"""Do the learners cope with changing ground and ageing legs? (issue 13, the paper's further work in §4)

The baseline and five learners run from every start of the grid under each
condition of :func:`default_conditions`:

* rough ground, σ ∈ {0, 1, 2, 5, 10} cm on segments of 0.5 m, one ground per
  seed (10 seeds), the same ground for every episode;
* one step down or up of 5 cm and 10 cm at x = 10 m;
* leg wear W ∈ {0, 0.1%, 1%, 3%} per episode;
* a load of +20 kg from episode 20 on, and flat ground that turns rough
  (σ = 2 cm) from episode 20 on (the changes in mid-life).

The learners: the paper's best angle rule set (Table 1), best stiffness rule
set (Table 2) and their pair (Fig. 7); the best pair of our 640,000-pair
search (:data:`SEARCH_BEST`); and issue 5's direction-memory rule
(``examples/direction_rule.py``). The baseline is the non-learning SLIP,
repeated: a lifetime with no rule, which succeeds if any of its episodes is
stable (on fixed ground that is the first one, as in §3.1).

Success rates are the paper's: the share of starts whose lifetime reaches a
stable episode (the interpretation's success criterion). For the changes in
mid-life a lifetime must go on after success, so the recovery runs use
``success = final_stable`` with ``hold_stable``: after a stable episode the
learner keeps its parameters (the paper's lifetime stops learning at
success), and it learns again after a fall. :func:`recovery` then counts the
lifetimes that were stable in the last episode before the change, the share
of them that have a stable episode again at or after it, and how many
episodes that took (1: the first episode after the change was stable).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Callable

import numpy as np

from ..model import paper, presets
from ..model.environment import Environment, Ground
from ..model.grid import Grid
from ..model.interpretation import DEFAULT, Interpretation, SuccessCriterion
from ..model.params import SLIPParams
from ..model.rules import RuleSet
from ..model.status import LifetimeEnd
from ..results.lifetime import LOG_COLUMNS
from ..simulation.engine import FirstEpisodes, RulePairs, run_lifetimes
from ..simulation.userrule import UserRule
from .robustness import spread

SEARCH_BEST = tuple(RuleSet.parse(text) for text in presets.SEARCH_BEST)
"""The best pair of the 640,000-pair search under the default reading (94.94%, README; R5 of the angle rule
set is never read, since both its amounts follow Eq. 1): the ``search-best`` preset's rule sets."""

STABLE = LOG_COLUMNS.index("stable")
"""Column of a lifetime's log that says whether the episode was stable."""

ROUGHNESS = (0.0, 0.01, 0.02, 0.05, 0.10)
"""σ of the rough conditions, m."""
SEGMENT = 0.5
"""Segment length of the rough conditions, m."""
STEPS = (-0.10, -0.05, 0.05, 0.10)
"""Heights of the one-step conditions, m (negative: down)."""
STEP_X = 10.0
"""Where the one step is, m."""
WEAR = (0.0, 0.001, 0.01, 0.03)
"""Wear per episode of the wear conditions."""
CHANGE_EPISODE = 20
"""The episode (0-based) from which the mid-life changes apply."""
LOAD = 20.0
"""The mid-life load, kg."""
CHANGE_ROUGHNESS = 0.02
"""σ of the rough ground the flat ground turns into in mid-life, m."""


@dataclass(frozen=True)
class EnvCondition:
    """One condition of the study: its name, its family and value (for the figures), and its environment.

    ``make(seed)`` gives the environment of one seed; ``seeds`` is how many
    seeds it runs (1 where nothing in it is drawn). ``midlife`` marks a
    change in mid-life, whose recovery is measured too.
    """

    name: str
    family: str
    value: float
    make: Callable[[int], Environment]
    seeds: int = 1
    midlife: bool = False


def _rough(sigma: float) -> Callable[[int], Environment]:
    return lambda seed: Environment(Ground("rough", roughness=sigma, segment=SEGMENT, seed=seed))


def _step(h: float) -> Callable[[int], Environment]:
    return lambda seed: Environment(Ground("step", step_x=STEP_X, step_height=h))


def _wear(w: float) -> Callable[[int], Environment]:
    return lambda seed: Environment(wear=w)


def default_conditions(seeds: int = 10) -> list[EnvCondition]:
    """The issue's conditions, rough ones with ``seeds`` ground seeds each (0 … seeds − 1)."""
    out = [EnvCondition(f"rough-{s * 100:g}cm", "roughness", s, _rough(s), seeds) for s in ROUGHNESS]
    out += [EnvCondition(f"step-{'down' if h < 0 else 'up'}-{abs(h) * 100:g}cm", "step", h, _step(h))
            for h in STEPS]
    out += [EnvCondition(f"wear-{w * 100:g}%", "wear", w, _wear(w)) for w in WEAR]
    out.append(EnvCondition(f"load-{LOAD:g}kg-after-{CHANGE_EPISODE}", "load", LOAD,
                            lambda seed: Environment(load_after=CHANGE_EPISODE, load=LOAD), midlife=True))
    out.append(EnvCondition(f"rough-{CHANGE_ROUGHNESS * 100:g}cm-after-{CHANGE_EPISODE}", "change",
                            CHANGE_ROUGHNESS,
                            lambda seed: Environment(Ground("rough", roughness=CHANGE_ROUGHNESS, segment=SEGMENT,
                                                            seed=seed), change_after=CHANGE_EPISODE),
                            seeds, midlife=True))
    return out


def learners(rule: UserRule | None = None) -> dict:
    """The study's learners by name: :class:`RulePairs`, and the user's ``rule`` if given."""
    best_angle, best_stiffness = paper.TABLE1[0][0], paper.TABLE2[0][0]
    out = {
        "baseline": RulePairs.of(None, None),
        "best angle (Table 1)": RulePairs.of(best_angle, None),
        "best stiffness (Table 2)": RulePairs.of(None, best_stiffness),
        "Fig. 7 pair": RulePairs.of(best_angle, best_stiffness),
        "best search pair": RulePairs.of(*SEARCH_BEST),
    }
    if rule is not None:
        out["direction memory"] = rule
    return out


LEARNERS = ("baseline", "best angle (Table 1)", "best stiffness (Table 2)", "Fig. 7 pair", "best search pair",
            "direction memory")
"""The learners' names, in the order of tables and figures (stored runs keep their rates by name)."""


def _ordered(names) -> list[str]:
    return sorted(names, key=lambda n: (LEARNERS.index(n) if n in LEARNERS else len(LEARNERS), n))


def recovery(stable: np.ndarray, change: int) -> dict:
    """Recovery from a change at episode ``change`` (0-based) of lifetimes whose per-episode stability is
    ``stable`` (bool, (lifetimes, episodes)).

    Returns the lifetimes stable in the last episode before the change
    (``stable_before``), those of them with a stable episode at or after it
    (``recovered``), those whose first episode after it was already stable
    (``unaffected``), and each recovered lifetime's episodes to the first
    stable one after the change (1 for the first episode after it).
    """
    before = stable[:, change - 1]
    after = stable[before, change:]
    again = after.any(axis=1)
    episodes = np.argmax(after[again], axis=1) + 1
    return {"stable_before": int(before.sum()), "recovered": int(again.sum()),
            "unaffected": int(after[:, 0].sum()) if after.shape[1] else 0, "episodes": episodes.tolist()}


def run_condition(condition: EnvCondition, seed: int, grid: Grid, interpretation: Interpretation,
                  params: SLIPParams, rule: UserRule | None = None) -> dict:
    """One seed of one condition: each learner's success rate (%), and its recovery for a mid-life change."""
    world = replace(params, environment=condition.make(seed))
    first = FirstEpisodes.run(grid, world)
    going_on = interpretation.replace(success=SuccessCriterion.FINAL_STABLE)
    change = world.environment.change_after or world.environment.load_after
    rates, recoveries = {}, {}
    for name, learner in learners(rule).items():
        out = run_lifetimes(learner, first, interpretation)
        rates[name] = 100.0 * float((out.end == int(LifetimeEnd.SUCCESS)).mean())
        if condition.midlife:
            logs = run_lifetimes(learner, first, going_on, logs=True, hold_stable=True).log
            recoveries[name] = recovery(logs[0, :, :, STABLE] == 1.0, change)
    return {"condition": condition.name, "seed": seed, "rates": rates, "recovery": recoveries}


def summarise(condition: EnvCondition, runs: list[dict]) -> dict:
    """A condition's runs over its seeds: each learner's mean success rate with a 95% t-interval (None
    for one seed), in the ``--json`` form of issue 13."""
    names = _ordered(runs[0]["rates"])
    env = condition.make(0)
    results = []
    for name in names:
        s = spread([r["rates"][name] for r in runs])
        results.append({"learner": name, "success_rate": s["mean"], "ci95": s["ci95"], "min": s["min"],
                        "max": s["max"], "per_seed": [r["rates"][name] for r in runs]})
    return {"name": condition.name, "family": condition.family, "value": condition.value,
            "ground": env.ground.to_dict() | ({"per_seed": True} if condition.seeds > 1 else {}),
            "wear": env.wear, "load": {"mass": env.load, "after": env.load_after} if env.load_after else None,
            "change_after": env.change_after, "seeds": len(runs), "results": results}


def summarise_recovery(condition: EnvCondition, runs: list[dict]) -> list[dict]:
    """Recovery of each learner from a mid-life change, pooled over the seeds."""
    out = []
    for name in _ordered(runs[0]["recovery"]):
        parts = [r["recovery"][name] for r in runs]
        before = sum(p["stable_before"] for p in parts)
        recovered = sum(p["recovered"] for p in parts)
        episodes = [e for p in parts for e in p["episodes"]]
        out.append({"change": condition.name, "learner": name, "stable_before": before, "recovered": recovered,
                    "recovered_share": recovered / before if before else None,
                    "unaffected_share": sum(p["unaffected"] for p in parts) / before if before else None,
                    "median_episodes": float(np.median(episodes)) if episodes else None,
                    "seeds": len(runs)})
    return out


def run_environment(grid: Grid | None = None, interpretation: Interpretation = DEFAULT,
                    params: SLIPParams | None = None, rule: UserRule | None = None,
                    conditions: list[EnvCondition] | None = None, progress: bool = False,
                    done: Callable[[dict], None] | None = None, previous: dict | None = None) -> dict:
    """Run every condition (every seed) and summarise: ``{conditions: [...], recovery: [...]}``.

    ``previous`` maps (condition, seed) to runs already made (resuming);
    ``done(run)`` is called after each new run, so the caller can store it.
    """
    from tqdm import tqdm

    grid = Grid() if grid is None else grid
    params = SLIPParams() if params is None else params
    conditions = default_conditions() if conditions is None else conditions
    previous = previous or {}
    units = [(c, s) for c in conditions for s in range(c.seeds)]
    runs: dict = {}
    for c, s in tqdm(units, desc="environment", unit="run", disable=not progress):
        run = previous.get((c.name, s))
        if run is None:
            run = run_condition(c, s, grid, interpretation, params, rule)
            if done is not None:
                done(run)
        runs.setdefault(c.name, []).append(run)
    summary = {"conditions": [summarise(c, runs[c.name]) for c in conditions], "recovery": []}
    for c in conditions:
        if c.midlife:
            summary["recovery"] += summarise_recovery(c, runs[c.name])
    return summary
