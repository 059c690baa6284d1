"""The ground under the SLIP model, and what changes over a lifetime: ground, leg wear, load (issue 13).

§4 of the paper: "While in this work the environment was fixed, it is clear
that having this capability to learn, can enable SLIP-model-based machines to
deal with a wide range of changing environments. In addition, it would allow
to cope with morphological changes, e.g., wearing off stiffness in the
locomotion system due to age."

* :class:`Ground` is a piecewise-constant height profile h(x) in metres:
  flat (the paper's, h ≡ 0), one step, stairs, or rough (independent normal
  heights on segments of equal length from x = 0 on, drawn with numpy's
  ``default_rng``). The touchdown, stance and fall rules with a ground
  height are in ``docs/conventions.md``.
* :class:`Environment` says which ground each episode of a lifetime meets
  (one ground; a new rough ground every episode; flat ground that changes to
  the profile after N episodes), how the leg's stiffness wears (the leg has
  k·(1 − W)^i in episode i while the learner commands k) and when a load is
  added to the body's mass.

Episodes are counted from 0, as the kernels count them: the first episode
(the baseline's) is episode 0, unworn and unloaded; "after episode N" means
that episodes N, N + 1, … (0-based) meet the change. The default
:class:`Environment` is the paper's fixed world and gives bit-identical
results to the engine without one.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from enum import IntEnum

import numpy as np

from ..errors import InputError
from . import limits


class GroundKind(IntEnum):
    """Ground profiles (``--ground``)."""

    FLAT = 0
    STEP = 1
    STAIRS = 2
    ROUGH = 3


GROUND_KINDS = tuple(k.name.lower() for k in GroundKind)
"""Names of the ground profiles, as ``--ground`` takes them."""

GROUND_FIELDS = ("kind", "x", "length", "height", "cells", "top")
"""Slots of a ground row as the kernels take it (:meth:`Ground.row`); the cell heights (m) follow.
``top`` is the highest the ground gets (m, inf for stairs that climb): above it nothing can touch it."""

_PARAMETERS = {GroundKind.FLAT: (), GroundKind.STEP: ("step_x", "step_height"),
               GroundKind.STAIRS: ("step_x", "step_length", "step_height"),
               GroundKind.ROUGH: ("roughness", "segment")}
"""The parameters each profile needs; the others must stay unset (None)."""
_ALL = ("step_x", "step_length", "step_height", "roughness", "segment")
_RANGES = {"step_x": limits.STEP_X, "step_length": limits.STEP_LENGTH, "step_height": limits.STEP_HEIGHT,
           "roughness": limits.ROUGHNESS, "segment": limits.SEGMENT}
_FLAGS = {"step_x": "--step-x", "step_length": "--step-length", "step_height": "--step-height",
          "roughness": "--roughness", "segment": "--segment"}


@dataclass(frozen=True)
class Ground:
    """A piecewise-constant ground height profile h(x), m.

    Attributes
    ----------
    kind : str
        ``flat`` (h ≡ 0, the paper's), ``step`` (h = 0 for x < X, H for x ≥ X),
        ``stairs`` (one step of height H every L metres from X on:
        h = H·(⌊(x − X)/L⌋ + 1) for x ≥ X, else 0) or ``rough`` (segment i,
        L·i ≤ x < L·(i + 1), has height z_i ~ N(0, σ²) independently; h = 0 for x < 0).
    step_x : float or None
        X, m (step, stairs).
    step_length : float or None
        L of the stairs, m.
    step_height : float or None
        H, m (step, stairs); negative steps down.
    roughness : float or None
        σ of the rough segments, m.
    segment : float or None
        L of the rough segments, m.
    seed : int
        Seed of the rough heights: ``numpy.random.default_rng(seed)``, one
        normal draw per segment in order.
    """

    kind: str = "flat"
    step_x: float | None = None
    step_length: float | None = None
    step_height: float | None = None
    roughness: float | None = None
    segment: float | None = None
    seed: int = 0

    def __post_init__(self) -> None:
        if self.kind not in GROUND_KINDS:
            raise InputError(f"ground must be one of {', '.join(GROUND_KINDS)}, got {limits.shown(self.kind)}")
        needed = _PARAMETERS[self.code]
        for name in _ALL:
            value = getattr(self, name)
            if name in needed:
                if value is None:
                    raise InputError(f"--ground {self.kind} needs {_FLAGS[name]}")
                object.__setattr__(self, name, _RANGES[name].check(value))
            elif value is not None:
                users = [k.name.lower() for k, names in _PARAMETERS.items() if name in names]
                raise InputError(f"{_FLAGS[name]} applies to --ground {' or '.join(users)}, not {self.kind}")
        object.__setattr__(self, "seed", limits.SEED.check(self.seed, "ground seed"))

    @property
    def code(self) -> GroundKind:
        """The profile's :class:`GroundKind`."""
        return GroundKind[self.kind.upper()]

    @property
    def is_flat(self) -> bool:
        """Whether this is the flat profile (rough ground with σ = 0 is not: its heights are drawn, ±0)."""
        return self.code is GroundKind.FLAT

    def cell_heights(self, n: int, episode: int | None = None) -> np.ndarray:
        """The first ``n`` rough segment heights (m): ``default_rng(seed)``, or ``default_rng([seed, episode])``
        for the ground of one episode of a lifetime that meets new ground every episode."""
        rng = np.random.default_rng(self.seed if episode is None else [self.seed, int(episode)])
        return rng.normal(0.0, self.roughness, int(n))

    def cells_for(self, reach: float) -> int:
        """Rough segments that cover 0 ≤ x ≤ ``reach`` (m), with one to spare; 0 for other profiles."""
        if self.code is not GroundKind.ROUGH:
            return 0
        n = math.ceil(reach / self.segment) + 1
        if n > limits.GROUND_CELLS:
            raise InputError(f"segment length L {self.segment:g} m is too short: an episode reaches {reach:.0f} m, "
                             f"which would take {n:,} segments (at most {limits.GROUND_CELLS:,})")
        return n

    def row(self, reach: float, episode: int | None = None) -> np.ndarray:
        """The profile as the kernels take it: :data:`GROUND_FIELDS`, then the segment heights (m).

        Past the last segment the ground keeps the last segment's height; the
        segments cover ``reach`` (m), further than an episode can go.
        """
        n = self.cells_for(reach)
        cells = self.cell_heights(n, episode) if n else np.zeros(0)
        h = self.step_height or 0.0
        top = {GroundKind.FLAT: 0.0, GroundKind.STEP: max(h, 0.0),
               GroundKind.STAIRS: math.inf if h > 0.0 else 0.0,
               GroundKind.ROUGH: max(float(cells.max()) if n else 0.0, 0.0)}[self.code]
        head = [float(self.code), self.step_x or 0.0, self.step_length or self.segment or 0.0, h, float(n), top]
        return np.concatenate([np.array(head, dtype=np.float64), cells])

    def to_dict(self) -> dict:
        """The profile's kind and its parameters (those it uses)."""
        d = {"kind": self.kind}
        d.update({k: getattr(self, k) for k in _PARAMETERS[self.code]})
        if self.code is GroundKind.ROUGH:
            d["seed"] = self.seed
        return d


FLAT = Ground()
"""The paper's ground, h ≡ 0."""


@dataclass(frozen=True)
class Environment:
    """What each episode of a lifetime meets: its ground, the leg's wear, the body's load (issue 13, §4).

    Attributes
    ----------
    ground : Ground
        The profile (the only one, or the one after the change).
    per_episode : bool
        Each episode meets new rough ground, drawn from ``default_rng([seed, i])``
        for episode i (rough ground only); every lifetime meets the same sequence.
    change_after : int or None
        The ground is flat for episodes 0 … N − 1 and ``ground`` from episode N on.
    wear : float
        W: in episode i the leg has stiffness k·(1 − W)^i while the learner
        commands, sees and adapts k; 0 ≤ W < 1.
    load_after : int or None
        From episode N on the body carries ``load``.
    load : float
        M, kg, added to the mass m from episode ``load_after`` on.
    """

    ground: Ground = field(default_factory=Ground)
    per_episode: bool = False
    change_after: int | None = None
    wear: float = 0.0
    load_after: int | None = None
    load: float = 0.0

    def __post_init__(self) -> None:
        if isinstance(self.ground, dict):
            object.__setattr__(self, "ground", Ground(**self.ground))
        if not isinstance(self.ground, Ground):
            raise InputError("ground must be a Ground")
        object.__setattr__(self, "per_episode", bool(self.per_episode))
        object.__setattr__(self, "wear", limits.WEAR.check(self.wear))
        object.__setattr__(self, "load", limits.LOAD.check(self.load))
        if self.per_episode and self.ground.code is not GroundKind.ROUGH:
            raise InputError("--ground-per-episode needs --ground rough")
        if self.change_after is not None:
            object.__setattr__(self, "change_after", limits.CHANGE_EPISODE.check(self.change_after,
                                                                                "--ground-change-after"))
            if self.ground.is_flat:
                raise InputError("--ground-change-after needs a --ground to change to (not flat)")
            if self.per_episode:
                raise InputError("give --ground-per-episode or --ground-change-after, not both")
        if self.load_after is not None:
            object.__setattr__(self, "load_after", limits.CHANGE_EPISODE.check(self.load_after, "--load-after"))
        elif self.load != 0.0:
            raise InputError("--load needs --load-after N, the episode from which the body carries it")

    @property
    def is_default(self) -> bool:
        """Whether this is the paper's fixed world: flat ground, no wear, no load."""
        return self == Environment()

    def check_height(self, y0: float) -> None:
        """Refuse a step as high as the start height ``y0`` (m) or higher: |H| < y0."""
        h = self.ground.step_height
        if h is not None and abs(h) >= abs(y0):
            raise InputError(f"step height |H| = {abs(h):g} m must be below the start height y0 = {y0:g} m")

    def check_episodes(self, max_episodes: int) -> None:
        """Refuse a change that no episode of a ``max_episodes`` lifetime would meet."""
        for flag, n in (("--ground-change-after", self.change_after), ("--load-after", self.load_after)):
            if n is not None and n >= max_episodes:
                raise InputError(f"{flag} {n} leaves no episode after the change (max_episodes {max_episodes})")

    def ground_index(self, max_episodes: int) -> np.ndarray:
        """Each episode's row of :meth:`grounds` (int64, length ``max_episodes``)."""
        e = np.arange(max_episodes, dtype=np.int64)
        if self.per_episode:
            return e
        if self.change_after is not None:
            return (e >= self.change_after).astype(np.int64)
        return np.zeros(max_episodes, np.int64)

    def grounds(self, reach: float, max_episodes: int) -> list[np.ndarray]:
        """The ground rows (:meth:`Ground.row`) the episodes use, indexed by :meth:`ground_index`."""
        if self.per_episode:
            return [self.ground.row(reach, episode=e) for e in range(max_episodes)]
        if self.change_after is not None:
            return [FLAT.row(reach), self.ground.row(reach)]
        return [self.ground.row(reach)]

    def decay(self, max_episodes: int) -> np.ndarray:
        """(1 − W)^i for episode i = 0 … max_episodes − 1: the share of the commanded stiffness the leg has.

        Each is Python's ``(1.0 - W) ** i`` (the C library's pow), not numpy's
        vectorised power, whose last bit may differ by machine.
        """
        return np.array([(1.0 - self.wear) ** i for i in range(max_episodes)], dtype=np.float64)

    def load_from(self, max_episodes: int) -> int:
        """The first episode that carries the load (``max_episodes`` if none does)."""
        return max_episodes if self.load_after is None else min(self.load_after, max_episodes)

    def to_dict(self) -> dict:
        """Plain-dict form, for metadata of stored results."""
        d = asdict(self)
        d["ground"] = self.ground.to_dict()
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "Environment":
        """The inverse of :meth:`to_dict` (``__post_init__`` makes the ground's dict a :class:`Ground`)."""
        return cls(**d)


def reach(x0: float, y0: float, vx0: float, vy0: float, gravity: float, duration: float, rest_length: float,
          depth: float = 0.0) -> float:
    """How far (m, from x = 0) an episode's body or foot could get: a bound that the ground's segments cover.

    The speed is bounded by the energy of a fall from the start height to
    ``depth`` (m) below the ground's zero, with a margin for Euler's energy
    drift; the rest is the episode's length and one leg.
    """
    drop = abs(y0) + abs(depth) + rest_length
    speed = math.sqrt(vx0 * vx0 + vy0 * vy0 + 2.0 * abs(gravity) * drop)
    return abs(x0) + 1.25 * speed * duration + rest_length + 5.0
