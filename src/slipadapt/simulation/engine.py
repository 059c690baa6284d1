"""Many lifetimes at once: every rule pair of a learner from every start, on a lifetime engine.

Every lifetime starts with the episode at its start (α0, k0), which is the
same for every rule set: those first episodes are run once per grid
(:class:`FirstEpisodes`, which is also the §3.1 baseline) and reused.

A *learner* is the paper's rule sets (:class:`RulePairs`, one pair per row)
or a rule a user wrote (:class:`~slipadapt.simulation.userrule.UserRule`).

The engines give bit-identical results (``tests/test_lanes.py``,
``tests/test_user_rules.py``):

* ``"lanes"`` (the default): SIMD lanes, :mod:`slipadapt.kernels.lanes` for
  Euler and :mod:`slipadapt.kernels.exact_lanes` for ``exact``; for the
  ``path_length`` reading of D, which lanes do not track, it runs the scalar
  engine.
* ``"scalar"``: :func:`slipadapt.kernels.learning.lifetime_batch`, the readable
  reference, for every integrator.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..kernels.euler import euler_batch
from ..kernels.exact import exact_batch
from ..kernels.exact_ground import exact_ground_batch
from ..kernels.exact_lanes import exact_lanes_batch
from ..kernels.ground import ground_batch
from ..kernels.lanes import lanes_batch
from ..kernels.layout import (
    E_ALPHA,
    E_DELTA,
    E_DISTANCE,
    E_STABLE,
    E_STIFFNESS,
    L_ALPHA,
    L_DISTANCE,
    L_EPISODES,
    L_STIFFNESS,
    N_LIFE,
    N_LOG,
    N_OUT,
    N_RULE,
    O_DISTANCE,
    O_STEPS,
    P_VX0,
    P_Y0,
)
from ..kernels.learning import CACHE_ROWS, first_distances, lifetime_batch
from ..model.grid import Grid
from ..model.integrators import DEFAULT_INTEGRATOR, EULER, INTEGRATORS, check_integrator
from ..model.interpretation import Distance, Interpretation
from ..model.noise import Sensing
from ..model.params import SLIPParams
from ..model.rules import RuleSet
from ..model.status import EpisodeEnd, LifetimeEnd
from ..results.baseline import BaselineMap
from ..results.provenance import provenance
from .world import first_ground, kernel_env

LOG_ORDER = (E_ALPHA, E_STIFFNESS, E_DISTANCE, E_DELTA, E_STABLE)
"""Kernel log slots in the order of :data:`slipadapt.results.lifetime.LOG_COLUMNS`."""

ENGINES = ("lanes", "scalar")
"""Lifetime engines of :func:`run_lifetimes`."""


def check_reading(interpretation: Interpretation, integrator: str) -> None:
    """Refuse readings of D an integrator cannot give: ``path_length`` needs Euler's steps."""
    if interpretation.distance is Distance.PATH_LENGTH and integrator != EULER:
        raise InputError("the path_length reading of D sums |Δx| over Euler steps; "
                         f"the {integrator} integrator does not track it")


@dataclass(frozen=True)
class FirstEpisodes:
    """The first (non-learning) episode from each start, shared by all rule sets.

    ``alpha0`` (°) and ``stiffness0`` (N/m) are the starts, ``status`` their
    :class:`EpisodeEnd` codes; ``grid`` is set when the starts are a grid's.
    ``apex`` is None when every episode starts at the apex state of
    ``params`` (§2.1), or an (n, 2) array of each start's own apex height y0
    (m) and forward speed vx0 (m/s) (start-state noise,
    :class:`~slipadapt.model.noise.StartNoise`), which all of that start's
    episodes begin from.
    """

    alpha0: np.ndarray
    stiffness0: np.ndarray
    status: np.ndarray
    record: np.ndarray = field(repr=False)
    params: SLIPParams
    integrator: str
    grid: Grid | None = None
    apex: np.ndarray | None = field(default=None, repr=False)

    @classmethod
    def at(cls, alpha0: np.ndarray, stiffness0: np.ndarray, params: SLIPParams,
           integrator: str = DEFAULT_INTEGRATOR, grid: Grid | None = None,
           apex: np.ndarray | None = None) -> "FirstEpisodes":
        """Simulate one episode from each start (α0[i] in degrees, k0[i] in N/m), in parallel, from the
        apex state of ``params`` or each start's row of ``apex`` (y0 in m, vx0 in m/s)."""
        integrator = check_integrator(integrator)
        alpha0 = np.ascontiguousarray(alpha0, dtype=np.float64)
        stiffness0 = np.ascontiguousarray(stiffness0, dtype=np.float64)
        if apex is not None:
            apex = np.array(apex, dtype=np.float64)
            if apex.shape != (alpha0.size, 2) or not np.isfinite(apex).all():
                raise InputError(f"apex must hold a finite (y0, vx0) for each of the {alpha0.size} starts")
            apex.setflags(write=False)
        status = np.empty(alpha0.size, np.int64)
        record = np.empty((alpha0.size, N_OUT))
        first = cls(alpha0, stiffness0, status, record, params, integrator, grid, apex)
        ps, prow = first.start_params()
        ground = first_ground(params)
        if ground is not None and integrator == EULER:
            ground_batch(alpha0, stiffness0, ps, ground[0], ground[1], params.n_steps, status, record, prow)
        elif ground is not None:
            exact_ground_batch(alpha0, stiffness0, ps, ground[0], ground[1], status, record, prow)
        elif integrator == EULER:
            euler_batch(alpha0, stiffness0, ps, params.n_steps, status, record, prow)
        else:
            exact_batch(alpha0, stiffness0, ps, status, record, prow)
        return first

    @classmethod
    def run(cls, grid: Grid, params: SLIPParams, integrator: str = DEFAULT_INTEGRATOR,
            apex: np.ndarray | None = None) -> "FirstEpisodes":
        """Simulate the grid's starts once (the §3.1 baseline episodes), from ``apex`` as in :meth:`at`."""
        alpha0, k0 = grid.pairs()
        return cls.at(alpha0, k0, params, integrator, grid, apex)

    def start_params(self) -> tuple[np.ndarray, np.ndarray]:
        """The kernels' form of the starts' parameters: distinct rows and each start's row
        (:mod:`slipadapt.kernels.starts`); one row, the paper's, when ``apex`` is None."""
        p = self.params.as_array()
        if self.apex is None:
            return p[None, :], np.zeros(self.alpha0.size, np.int64)
        states, prow = np.unique(self.apex, axis=0, return_inverse=True)
        ps = np.repeat(p[None, :], states.shape[0], axis=0)
        ps[:, P_Y0], ps[:, P_VX0] = states[:, 0], states[:, 1]
        return ps, prow.reshape(-1).astype(np.int64)

    @property
    def stable(self) -> np.ndarray:
        """Whether each first episode reached the time limit."""
        return self.status == int(EpisodeEnd.TIME)

    def distances(self, interpretation: Interpretation) -> np.ndarray:
        """D (m) of each first episode as the learner measures it (the interpretation's choice 7)."""
        check_reading(interpretation, self.integrator)
        ps, prow = self.start_params()
        return first_distances(self.status, self.record, interpretation.as_array(), ps, prow)

    def baseline(self) -> BaselineMap:
        """These episodes as the baseline map of §3.1 (Fig. 3); needs the starts of a grid."""
        if self.grid is None:
            raise ValueError("the first episodes were not run on a grid")
        shape = self.grid.shape
        return BaselineMap(
            grid=self.grid, stable=self.stable.reshape(shape),
            distance=self.record[:, O_DISTANCE].reshape(shape),
            steps=self.record[:, O_STEPS].astype(np.int64).reshape(shape),
            integrator=self.integrator, params=self.params,
            metadata=provenance(params=self.params, grid=self.grid, integrator=self.integrator),
        )


def matching_first(first: FirstEpisodes | None, grid: Grid, params: SLIPParams | None,
                   integrator: str) -> FirstEpisodes:
    """``first`` if it holds the episodes of ``grid`` under ``params`` (if given) and ``integrator``, else run them.

    Experiments take the grid's first episodes from their caller, so that a
    command runs them once; a ``first`` made on another grid or with other
    constants is a programming error and raises ``ValueError``.
    """
    if first is None:
        return FirstEpisodes.run(grid, SLIPParams() if params is None else params, integrator)
    if first.grid != grid or (params is not None and first.params != params) or first.integrator != integrator:
        raise ValueError("first episodes of another grid, other model constants or another integrator")
    return first


@dataclass(frozen=True)
class RulePairs:
    """The paper's rule sets as a learner: row r of ``angle_rules`` with row r of ``stiffness_rules``.

    The arrays are :func:`~slipadapt.model.rules.rules_array` forms; a
    parameter that is not adapted takes zero rows, which are never read.
    ``readings``, if given, holds one interpretation per pair, under which
    that pair learns; they must agree with the batch's interpretation on what
    the engine reads outside the learning step (the meaning of D, episodes
    per lifetime), which :func:`run_lifetimes` checks.
    """

    angle_rules: np.ndarray
    stiffness_rules: np.ndarray
    adapt_angle: bool
    adapt_stiffness: bool
    readings: tuple[Interpretation, ...] | None = None

    def __post_init__(self) -> None:
        a = np.ascontiguousarray(self.angle_rules, dtype=np.float64).reshape(-1, N_RULE)
        s = np.ascontiguousarray(self.stiffness_rules, dtype=np.float64).reshape(-1, N_RULE)
        if a.shape != s.shape:
            raise ValueError("angle and stiffness rule arrays must pair up one to one")
        if self.readings is not None:
            object.__setattr__(self, "readings", tuple(self.readings))
            if len(self.readings) != a.shape[0]:
                raise ValueError("give one reading per rule pair")
        object.__setattr__(self, "angle_rules", a)
        object.__setattr__(self, "stiffness_rules", s)
        object.__setattr__(self, "adapt_angle", bool(self.adapt_angle))
        object.__setattr__(self, "adapt_stiffness", bool(self.adapt_stiffness))

    @classmethod
    def of(cls, angle_rule: RuleSet | None, stiffness_rule: RuleSet | None) -> "RulePairs":
        """One pair; a missing rule set means that parameter is not adapted."""
        zero = np.zeros(N_RULE)
        return cls(angle_rule.as_array() if angle_rule else zero,
                   stiffness_rule.as_array() if stiffness_rule else zero,
                   angle_rule is not None, stiffness_rule is not None)

    @classmethod
    def one_parameter(cls, parameter: str, rules: np.ndarray) -> "RulePairs":
        """Rule sets that adapt only ``parameter`` ("angle" or "stiffness"), one per row of ``rules``."""
        zero = np.zeros_like(rules)
        angle = parameter == "angle"
        return cls(rules if angle else zero, zero if angle else rules, angle, not angle)

    @property
    def n_pairs(self) -> int:
        """Number of rule pairs."""
        return self.angle_rules.shape[0]

    def kernel_form(self) -> tuple:
        """The tuple the kernels take (:mod:`slipadapt.kernels.learning`)."""
        if self.readings is None:
            return (self.angle_rules, self.stiffness_rules, self.adapt_angle, self.adapt_stiffness)
        rows = np.array([r.as_array() for r in self.readings]).reshape(len(self.readings), -1)
        return (self.angle_rules, self.stiffness_rules, self.adapt_angle, self.adapt_stiffness, rows)

    def check_readings(self, interpretation: Interpretation) -> None:
        """Refuse per-pair readings that differ from ``interpretation`` where the engine reads the batch's."""
        for r in self.readings or ():
            if r.distance != interpretation.distance or r.max_episodes != interpretation.max_episodes:
                raise ValueError("per-pair readings must share the batch's meaning of D and max_episodes")


@dataclass(frozen=True)
class LifetimeOutcomes:
    """Every lifetime of a batch, decoded: arrays shaped (n_pairs, n_starts).

    ``end`` holds :class:`LifetimeEnd` codes, ``episodes`` the episodes run,
    ``alpha`` (°) and ``stiffness`` (N/m) the parameters at the end (the
    out-of-range values if unsuitable), ``distance`` the last D (m).
    ``stats`` is the work the lane engine counted (empty for the scalar one).
    ``log``, where asked for, is every lifetime's per-episode log, shaped
    (n_pairs, n_starts, max_episodes, 5) in the columns of
    :data:`slipadapt.results.lifetime.LOG_COLUMNS` (NaN after its last episode).
    """

    end: np.ndarray
    episodes: np.ndarray
    alpha: np.ndarray
    stiffness: np.ndarray
    distance: np.ndarray
    stats: dict = field(default_factory=dict)
    log: np.ndarray | None = field(default=None, repr=False)

    @property
    def successes(self) -> np.ndarray:
        """Successful starts per rule pair."""
        return (self.end == int(LifetimeEnd.SUCCESS)).sum(axis=1)


def run_lifetimes(learner, first: FirstEpisodes, interpretation: Interpretation, engine: str = "lanes",
                  cache_rows: int = CACHE_ROWS, sensing: Sensing | None = None,
                  logs: bool = False, hold_stable: bool = False) -> LifetimeOutcomes:
    """Run the lifetimes of every rule pair of ``learner`` from every start of ``first`` (§2.2).

    ``learner`` is a :class:`RulePairs`, a :class:`~slipadapt.simulation.families.FamilyLearner`
    (a family that senses the fall runs on the scalar engine) or a
    :class:`~slipadapt.simulation.userrule.UserRule`.
    The integrator, the model constants and the start states are those of
    ``first``. ``engine`` is one of :data:`ENGINES`; all give the same
    results. ``cache_rows`` bounds each start's episode memo, which cannot
    change a result. ``sensing`` puts noise on the D the learner sees
    (:mod:`slipadapt.kernels.sensing`); the episodes, and so the memo, are
    unchanged, and the lifetime's recorded D is the one it saw.

    The environment of ``first.params`` (ground, wear, load:
    :class:`~slipadapt.model.environment.Environment`) runs on the scalar
    engine, whichever ``engine`` is asked for; the paper's flat world runs on
    ``engine``. ``logs`` keeps every lifetime's per-episode log (the scalar
    engine, whichever is asked for). ``hold_stable``: after a stable episode
    that does not end the lifetime, the learner keeps its parameters instead
    of applying its rule (:meth:`~slipadapt.model.interpretation.Interpretation.as_array`;
    the scalar engine).
    """
    from .families import FamilyLearner
    from .userrule import UserRule, run_guarded

    if engine not in ENGINES:
        raise InputError(f"engine must be one of {', '.join(ENGINES)}, got {str(engine)[:80]!r}")
    check_reading(interpretation, first.integrator)
    if isinstance(learner, UserRule):
        kernel_learner, n_pairs = learner.dispatcher, 1
    elif isinstance(learner, RulePairs):
        learner.check_readings(interpretation)
        kernel_learner, n_pairs = learner.kernel_form(), learner.n_pairs
    elif isinstance(learner, FamilyLearner):
        kernel_learner, n_pairs = learner.kernel_form(), learner.n_pairs
    else:
        raise TypeError(f"a learner is RulePairs, FamilyLearner or UserRule, not {type(learner).__name__}")
    # a family that senses the fall reads each episode's end velocity, which the scalar engine reports
    # for the episodes it runs: it runs every first episode itself too (once per start, through the memo)
    senses = isinstance(learner, FamilyLearner) and learner.senses_fall
    n_starts = first.alpha0.size
    status = np.empty((n_pairs, n_starts), np.int64)
    out = np.empty((n_pairs, n_starts, N_LIFE))
    interp = interpretation.as_array(0.0 if sensing is None else sensing.sigma,
                                     0 if sensing is None else sensing.seed, hold_stable)
    p, prow = first.start_params()
    first_d = first_distances(first.status, first.record, interp, p, prow)
    environment = first.params.environment
    env = kernel_env(first.params, interpretation.max_episodes)
    lanes = (engine == "lanes" and interpretation.distance is not Distance.PATH_LENGTH
             and environment.is_default and not logs and not hold_stable and not senses)
    log = np.full((n_pairs, n_starts, interpretation.max_episodes, N_LOG), np.nan) if logs else None
    stats = {}

    def run():
        nonlocal stats
        if lanes and first.integrator == EULER:
            stats = lanes_batch(kernel_learner, first.alpha0, first.stiffness0, first.status, first_d, interp, p,
                                first.params.n_steps, status, out, cache_rows=cache_rows, prow=prow)
        elif lanes:
            stats = exact_lanes_batch(kernel_learner, first.alpha0, first.stiffness0, first.status, first_d, interp,
                                      p, status, out, cache_rows=cache_rows, prow=prow)
        else:
            first_status = np.full_like(first.status, -1) if senses else first.status
            lifetime_batch(kernel_learner, INTEGRATORS[first.integrator].code, first.alpha0, first.stiffness0,
                           first_status, first_d, interp, p, first.params.n_steps, status, out,
                           cache_rows=cache_rows, prow=prow, env=env, logs=log)

    if isinstance(learner, UserRule):
        run_guarded(learner, run)
    else:
        run()
    return LifetimeOutcomes(end=status, episodes=out[:, :, L_EPISODES].astype(np.int64),
                            alpha=out[:, :, L_ALPHA], stiffness=out[:, :, L_STIFFNESS],
                            distance=out[:, :, L_DISTANCE], stats=stats,
                            log=None if log is None else log[..., list(LOG_ORDER)])
