"""Optimising a rule family's parameters on the training starts (issue 14; §4: "Nonlinear optimization
approaches, like Genetic Algorithms, could be used to explore this big parameter space").

Methods, each from its library:

* ``random`` — Optuna's ``RandomSampler`` (the control), batches of 32;
* ``ga`` — a genetic algorithm with DEAP's operators: population 32,
  tournament selection (3), simulated binary crossover (η = 15, p = 0.9),
  polynomial mutation (η = 20, 1/d per coordinate, p = 0.3), one elite; only
  new individuals are evaluated;
* ``cmaes`` — the ``cma`` package's CMA-ES from the centre of the unit cube,
  σ0 = 0.3, bounds [0, 1], its default population; it restarts (same
  population, next seed) when it stops;
* ``tpe`` — Optuna's multivariate ``TPESampler`` with the constant liar,
  batches of 8: it handles the categorical choices natively.

Every method searches the family's unit cube (:meth:`~slipadapt.model.families.Family.decode`;
a choice is ⌊u·n⌋, so CMA-ES and the GA treat the categorical part as
relaxed coordinates), and maximises the success rate on the training
starts (the paper's grid).

*Deterministic replay.* A run is a pure function of its settings and seed:
each method draws from its own seeded generator (the GA's and CMA-ES's
global ``random``/``numpy.random`` states are swapped in and out around
every call). A resumed run replays the method from the start and takes
every candidate it has already evaluated from the store
(:class:`~slipadapt.results.trials.TrialStore`) instead of evaluating it
again, so a run killed and resumed proposes exactly the candidates an
uninterrupted one would, and a larger ``--budget`` extends a run (the run
with budget N is the first N candidates of the run with budget M > N).
Candidates are scored in batches, over the starts shared among the
``--workers`` (Dask processes, as the search runs), and counts of successes
add up the same however the starts are shared.
"""

from __future__ import annotations

import random
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..model import limits
from ..model.families import Family, family
from ..model.integrators import DEFAULT_INTEGRATOR, check_integrator
from ..model.interpretation import Interpretation
from ..model.params import SLIPParams
from ..model.startset import StartSet
from ..results.provenance import provenance
from ..results.store import make_dir, write_json
from ..results.trials import TrialStore, distributions, quiet_optuna
from .evaluate import Scores, score, score_part

METHODS = ("random", "ga", "cmaes", "tpe")
"""Optimisation methods of :func:`optimize`."""
BATCH = {"random": 32, "ga": 32, "tpe": 8}
"""Candidates proposed at once (CMA-ES: its own default population, 4 + ⌊3 ln d⌋)."""
STORE = "trials.db"
RESULT = "optimize.json"


@dataclass(frozen=True)
class Settings:
    """What a run's candidates depend on; a store holds one run's settings and refuses others."""

    family: str
    method: str
    seed: int
    integrator: str = DEFAULT_INTEGRATOR
    interpretation: Interpretation = Interpretation()
    params: SLIPParams = SLIPParams()
    starts: StartSet = StartSet()

    def __post_init__(self) -> None:
        family(self.family)
        if self.method not in METHODS:
            raise InputError(f"method must be one of {', '.join(METHODS)}, got {limits.shown(self.method)}")
        limits.SEED.check(self.seed, "--seed")
        object.__setattr__(self, "integrator", check_integrator(self.integrator))

    def to_dict(self) -> dict:
        """The settings as stored with the trials."""
        return {"family": self.family, "method": self.method, "seed": self.seed, "integrator": self.integrator,
                "interpretation": self.interpretation.to_dict(), "params": self.params.to_dict(),
                "starts": self.starts.label, "grid": self.starts.grid.to_dict(), "format": 1}


class _Optuna:
    """Random or TPE proposals from an in-memory Optuna study (replayed from the start on resume)."""

    def __init__(self, fam: Family, method: str, seed: int):
        optuna = quiet_optuna()
        sampler = (optuna.samplers.RandomSampler(seed=seed) if method == "random" else
                   optuna.samplers.TPESampler(seed=seed, multivariate=True, constant_liar=True))
        self.study = optuna.create_study(direction="maximize", sampler=sampler)
        self.dists = distributions(fam)
        self.batch = BATCH[method]
        self.asked = []

    def ask(self) -> list[dict]:
        self.asked = [self.study.ask(self.dists) for _ in range(self.batch)]
        return [dict(t.params) for t in self.asked]

    def tell(self, values: list[float]) -> None:
        for t, v in zip(self.asked, values):
            self.study.tell(t, v)


class _Swapped:
    """Runs a library call with its own global generator state (``random`` or ``numpy.random``)."""

    def __init__(self, module, seed: int):
        self.module = module
        outer = self._get()
        if module is random:
            random.seed(seed)
        else:
            np.random.seed(seed)
        self.state = self._get()
        self._set(outer)

    def _get(self):
        return random.getstate() if self.module is random else np.random.get_state()

    def _set(self, state) -> None:
        random.setstate(state) if self.module is random else np.random.set_state(state)

    def __call__(self, fn, *args, **kw):
        outer = self._get()
        self._set(self.state)
        try:
            return fn(*args, **kw)
        finally:
            self.state = self._get()
            self._set(outer)


class _GA:
    """DEAP's operators on a population in the unit cube."""

    def __init__(self, fam: Family, seed: int):
        from deap import base, creator, tools

        if not hasattr(creator, "SlipFitness"):
            creator.create("SlipFitness", base.Fitness, weights=(1.0,))
            creator.create("SlipIndividual", list, fitness=creator.SlipFitness)
        self.tools = tools
        self.fam = fam
        self.size = BATCH["ga"]
        d = fam.dimension
        self.toolbox = base.Toolbox()
        self.toolbox.register("mate", tools.cxSimulatedBinaryBounded, eta=15.0, low=0.0, up=1.0)
        self.toolbox.register("mutate", tools.mutPolynomialBounded, eta=20.0, low=0.0, up=1.0, indpb=1.0 / d)
        self.rng = _Swapped(random, seed)
        self.population = self.rng(lambda: [creator.SlipIndividual([random.random() for _ in range(d)])
                                            for _ in range(self.size)])
        self.asked = []

    def _breed(self) -> list:
        from deap import algorithms

        elite = self.toolbox.clone(self.tools.selBest(self.population, 1)[0])  # keeps its fitness
        chosen = self.tools.selTournament(self.population, self.size - 1, tournsize=3)
        return [elite] + algorithms.varAnd(chosen, self.toolbox, cxpb=0.9, mutpb=0.3)

    def ask(self) -> list[dict]:
        if all(ind.fitness.valid for ind in self.population):
            self.population = self.rng(self._breed)
        self.asked = [ind for ind in self.population if not ind.fitness.valid]
        return [self.fam.decode(ind) for ind in self.asked]

    def tell(self, values: list[float]) -> None:
        for ind, v in zip(self.asked, values):
            ind.fitness.values = (v,)


class _CMA:
    """The ``cma`` package's ask and tell in the unit cube, restarted when it stops."""

    def __init__(self, fam: Family, seed: int):
        self.fam = fam
        self.seed = seed
        self.restarts = 0
        self._start()

    def _start(self) -> None:
        import cma

        # cma treats seed 0 as "from the clock": its own seed is ours + 1 (+ restarts), wrapped into
        # 1 … 2**32 − 1, numpy's range less 0
        cma_seed = (self.seed + self.restarts) % (2**32 - 1) + 1
        self.rng = _Swapped(np.random, cma_seed)
        self.es = self.rng(cma.CMAEvolutionStrategy, self.fam.dimension * [0.5], 0.3,
                           {"bounds": [0.0, 1.0], "seed": cma_seed, "verbose": -9})

    def ask(self) -> list[dict]:
        if self.rng(self.es.stop):
            self.restarts += 1
            self._start()
        self.asked = self.rng(self.es.ask)
        return [self.fam.decode(x) for x in self.asked]

    def tell(self, values: list[float]) -> None:
        self.rng(self.es.tell, self.asked, [-v for v in values])


def proposer(settings: Settings):
    """The method's proposer: ``ask()`` gives a batch of candidates, ``tell(values)`` their rates."""
    fam = family(settings.family)
    if settings.method == "ga":
        return _GA(fam, settings.seed)
    if settings.method == "cmaes":
        return _CMA(fam, settings.seed)
    return _Optuna(fam, settings.method, settings.seed)


@dataclass(frozen=True)
class OptimizeResult:
    """A finished (or extended) run: every evaluated candidate in order, and the best."""

    settings: Settings
    candidates: list[dict]
    values: np.ndarray
    evaluated: int
    seconds: float
    scoring: list = field(default_factory=list)
    """(candidates, seconds) of each batch scored in this run: the engine's time, without the optimiser's
    and the store's."""

    @property
    def best_index(self) -> int:
        """Index of the first candidate with the highest training rate."""
        return int(np.argmax(self.values))

    @property
    def best(self) -> dict:
        return self.candidates[self.best_index]

    @property
    def curve(self) -> np.ndarray:
        """Best training rate so far (%) after each evaluation."""
        return np.maximum.accumulate(self.values)

    def summary(self) -> dict:
        return {"settings": self.settings.to_dict(), "budget": len(self.candidates), "evaluated_now": self.evaluated,
                "best": {"candidate": self.best, "index": self.best_index,
                         "training_rate": float(self.values[self.best_index])},
                "curve": [float(v) for v in self.curve], "values": [float(v) for v in self.values],
                "seconds": self.seconds,
                "scoring_seconds": {"batches": len(self.scoring), "candidates": sum(n for n, _ in self.scoring),
                                    "seconds": sum(t for _, t in self.scoring)}}


def _same(a: dict, b: dict) -> bool:
    return a.keys() == b.keys() and all(a[k] == b[k] for k in a)


def optimize(settings: Settings, budget: int, out: Path, workers: int | None = None, executor=None,
             progress=None) -> OptimizeResult:
    """Run (or resume, or extend) ``settings``' optimisation for ``budget`` candidates, trials in ``out``.

    ``executor`` is a :class:`~slipadapt.experiments.distributed.DaskExecutor` (or None to score here);
    ``workers`` the shares the starts are split into for it. ``progress(done, budget, best)`` is called
    after each batch.
    """
    budget = limits.BUDGET.check(budget, "--budget")
    out = make_dir(Path(out))
    store = TrialStore(out / STORE, settings.to_dict(), family(settings.family))
    done = store.finished()
    method = proposer(settings)
    candidates: list[dict] = []
    values: list[float] = []
    evaluated = 0
    scoring: list[tuple[int, float]] = []
    t0 = time.perf_counter()
    while len(candidates) < budget:
        batch = method.ask()[:budget - len(candidates)]
        first = len(candidates)
        batch_values = [None] * len(batch)
        todo = []
        for i, cand in enumerate(batch):
            stored = done.get(first + i)
            if stored is not None:
                if not _same(stored[0], cand):
                    raise InputError(f"the trial store in {out} does not match this run's candidate {first + i}; "
                                     "it was made by another version or other settings: use another --out")
                batch_values[i] = stored[1]
            else:
                todo.append(i)
        if todo:
            t_score = time.perf_counter()
            rates = _score([batch[i] for i in todo], settings, executor, workers).rates
            scoring.append((len(todo), time.perf_counter() - t_score))
            for i, r in zip(todo, rates):
                batch_values[i] = float(r)
            store.add([(first + i, batch[i], batch_values[i]) for i in todo])
            evaluated += len(todo)
        candidates.extend(batch)
        values.extend(batch_values)
        if len(batch) == len(method.asked):  # a batch cut short by the budget ends the run untold
            method.tell(batch_values)
        if progress is not None:
            progress(len(candidates), budget, max(values))
    result = OptimizeResult(settings, candidates, np.array(values), evaluated, time.perf_counter() - t0, scoring)
    write_json(out / RESULT, dict(result.summary(), metadata=provenance()))
    return result


def _score(candidates: list[dict], settings: Settings, executor, workers: int | None) -> Scores:
    args = (settings.family, candidates, settings.starts, settings.interpretation, settings.params,
            settings.integrator)
    if executor is None:
        return score(*args)
    parts = int(workers or 1)
    total = None
    for _, part in executor.map_unordered(score_part, [(c, c) for c in range(parts)], args + (parts,)):
        total = part if total is None else total + part
    return total

