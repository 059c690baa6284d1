"""Valid ranges of every number slipadapt takes, and caps on the work one request may ask for.

Every range lives here, once; the value types (:class:`~slipadapt.model.params.SLIPParams`,
:class:`~slipadapt.model.grid.Grid`, :class:`~slipadapt.model.interpretation.Interpretation`,
:class:`~slipadapt.model.rules.RuleSet`) and the command-line options check against them, and
``docs/limits.md`` lists them. Units are SI: kg, m, s, N/m, m/s, m/s²; attack angles are in
degrees from the ground.

The paper's values, which every range contains:

* §2.1 (after Seyfarth et al. 2003): m = 80 kg, l0 = 1 m, g = 9.81 m/s², Euler step
  dt = 1 ms, episodes of 10 s (10,000 steps), apex start y0 = 1 m with vx0 = 5 m/s,
  lifetimes of 100 episodes;
* §2.2: the grid α = 20…90° in 40 steps × k = 2000…60,000 N/m in 40 steps, and the
  rule amounts R4, R5 = 0.01…1.00 (Tables 1–3); footnote 1: stiffness amounts × 10^4;
* §3.4: the combined search over 800 × 800 = 640,000 rule pairs.

Two tiers differ on purpose. :class:`SLIPParams` accepts any finite start state and
gravity of either sign up to a magnitude cap (``*_MODEL`` ranges), because the kernels
are defined, and tested, for starts below ground or gravity pointing up; the command
line, which runs studies, asks for g > 0, vx0 > 0 and y0 > 0. Likewise a
:class:`RuleSet` built in code takes any finite amount ≥ 0 (a learned stiffness that
overflows ends its lifetime as unsuitable), while rule text, as users type it, is
held to :data:`RULE_AMOUNT`.

Work is refused before it starts when its memory estimate exceeds
:func:`memory_cap` (half of this machine's physical memory) or its step count one of
:data:`FIRST_EPISODE_STEPS`, :data:`LIFETIME_STEPS`, :data:`TOTAL_STEPS`.
"""

from __future__ import annotations

import math
import numbers
import os
import re
from dataclasses import dataclass

from ..errors import InputError, quote


def _fmt(v: float, integer: bool = False) -> str:
    """A bound or an estimate as short text: 10,000 or 1e+07."""
    if integer or (float(v).is_integer() and abs(v) < 1e6):
        return f"{int(v):,}"
    return f"{v:g}"


@dataclass(frozen=True)
class Range:
    """The valid values of one quantity: ``lo``…``hi`` (either end open or closed), with unit and reason.

    Attributes
    ----------
    name : str
        What the quantity is, for messages ("gravity g").
    lo, hi : float
        Bounds, in ``unit``.
    unit : str
        Unit of the bounds ("" for counts).
    why : str
        One clause saying why the range is what it is (shown in the error line).
    lo_open, hi_open : bool
        Whether the bound itself is excluded.
    integer : bool
        Whether the value must be an integer.
    """

    name: str
    lo: float
    hi: float
    unit: str = ""
    why: str = ""
    lo_open: bool = False
    hi_open: bool = False
    integer: bool = False

    def __str__(self) -> str:
        text = (f"{'(' if self.lo_open else '['}{_fmt(self.lo, self.integer)}, "
                f"{_fmt(self.hi, self.integer)}{')' if self.hi_open else ']'}")
        return f"{text} {self.unit}" if self.unit else text

    def contains(self, v: float) -> bool:
        """Whether the number ``v`` lies in the range (NaN never does)."""
        above = v > self.lo if self.lo_open else v >= self.lo
        below = v < self.hi if self.hi_open else v <= self.hi
        return bool(above and below)

    def complaint(self, value) -> str:
        """The error text for ``value``, without the quantity's name: what is valid, why, and what came."""
        kind = "an integer in" if self.integer else "in"
        why = f" ({self.why})" if self.why else ""
        return f"must be {kind} {self}{why}, got {shown(value)}"

    def check(self, value, name: str | None = None):
        """Return ``value`` as a float (an int for integer ranges), or raise :class:`InputError`.

        Accepts what ``float()`` accepts for real ranges and only integers (not bool) for
        integer ones; the value itself is not rounded or otherwise changed.
        """
        name = self.name if name is None else name
        if self.integer:
            if isinstance(value, bool) or not isinstance(value, numbers.Integral):
                raise InputError(f"{name} {self.complaint(value)}")
            v = int(value)
        else:
            try:
                v = float(value)
            except (TypeError, ValueError, OverflowError):
                raise InputError(f"{name} {self.complaint(value)}") from None
        if not self.contains(v):
            raise InputError(f"{name} {self.complaint(value)}")
        return v


def shown(value) -> str:
    """``value`` for an error line: text as a quoted repr (control characters escaped), at most ~80 chars."""
    return quote(repr(value) if isinstance(value, str) else str(value))


_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?", re.ASCII)
_INTEGER = re.compile(r"[+-]?\d+", re.ASCII)


def parse_number(text: str, integer: bool = False) -> float | int | None:
    """The number written in ``text`` with ASCII digits only, or None if it is not one.

    Unlike ``float()`` and ``int()``, refuses other scripts' digits, ``_`` separators,
    ``nan``, ``inf`` and hexadecimal; surrounding ASCII blanks are allowed. An integer of
    more than 30 characters is returned as ±inf, outside every range.
    """
    s = text.strip(" \t")
    if not (_INTEGER if integer else _NUMBER).fullmatch(s):
        return None
    if integer and len(s) > 30:  # beyond every range; int() refuses more than 4300 digits
        return -math.inf if s.startswith("-") else math.inf
    return int(s) if integer else float(s)


# ---------------------------------------------------------------- model constants (§2.1)

MASS = Range("mass m", 1e-3, 1e5, "kg", "1 g to 100 t; the paper's 80 kg, §2.1")
REST_LENGTH = Range("rest length l0", 1e-3, 100.0, "m", "1 mm to 100 m; the paper's 1 m, §2.1")
GRAVITY = Range("gravity g", 1e-3, 1e3, "m/s^2", "g > 0 pulls the body down, up to 100 × Earth's 9.81, §2.1")
GRAVITY_MODEL = Range("gravity g", -1e3, 1e3, "m/s^2", "a magnitude cap; SLIPParams also takes g <= 0")
DT = Range("time step dt", 1e-6, 0.05, "s",
           "the paper's Euler step is 1 ms, §2.1; coarser steps give a stance of ~0.2 s only a few")
DURATION = Range("episode duration", 1e-6, 1e4, "s", "at most 10^4 s; the paper's episodes last 10 s, §2.1")
N_STEPS = Range("steps per episode (duration / dt)", 1, 1e7, "", "the paper's 10,000, §2.1; each episode "
                "is simulated step by step", integer=True)
SPEED = Range("start speed vx0", 1e-3, 100.0, "m/s", "forward speed > 0, up to 100 m/s; the paper's 5 m/s, §2.1")
SPEED_MODEL = Range("start speed vx0", -100.0, 100.0, "m/s", "a magnitude cap")
HEIGHT = Range("start height y0", 1e-3, 100.0, "m", "above the ground, up to 100 m; the paper's 1 m, §2.1")
HEIGHT_MODEL = Range("start height y0", -100.0, 100.0, "m", "a magnitude cap")
VERTICAL_SPEED = Range("start vertical speed vy0", -100.0, 100.0, "m/s", "a magnitude cap; the paper's 0")
START_X = Range("start position x0", -1e6, 1e6, "m", "a magnitude cap; the paper's 0")

# ---------------------------------------------------------------- starts and learning (§2.2)

ALPHA = Range("attack angle alpha", 0.0, 180.0, "deg", "measured from the ground", lo_open=True, hi_open=True)
STIFFNESS = Range("stiffness k", 0.0, 1e7, "N/m", "k > 0, up to 10^7 N/m; the paper's grid is 2000 to 60,000, §2.2",
                  lo_open=True)
GRID_SIDE = Range("grid side", 1, 1000, "", "the paper's 40, §2.2", integer=True)
MAX_EPISODES = Range("max_episodes", 1, 10_000, "", "episodes per lifetime; the paper's 100, §2.1", integer=True)
STIFFNESS_FACTOR = Range("stiffness_factor", 1.0, 1e6, "",
                         "factor on stiffness amounts; the paper's 10^4, footnote 1")
RULE_AMOUNT = Range("rule amount", 0.0, 100.0, "",
                    "the paper's R4 and R5 are 0.01 to 1.00, §2.2")

# ---------------------------------------------------------------- commands (§3)

N_PAIRS = 800 * 800
"""Pairs of the combined search (§3.4); :data:`slipadapt.results.search.N_PAIRS`."""

SAMPLE = Range("--sample", 1, N_PAIRS, "", "pairs out of the 640,000 of §3.4", integer=True)
SEED = Range("--seed", 0, 2**32 - 1, "", "numpy's seeds are non-negative; 32 bits", integer=True)
CHUNK_PAIRS = Range("--chunk-pairs", 1, N_PAIRS, "", "pairs per chunk, at most all 640,000", integer=True)
WORKERS = Range("--workers", 1, 1024, "", "local worker processes", integer=True)
CALIBRATE_FULL = Range("--full", 0, 100, "", "readings to check with full sweeps", integer=True)
HEIGHT_SIGMA = Range("height sigma", 0.0, 0.25, "m", "start apex height noise; the issue's 1 and 5 cm; at most a "
                     "quarter of the paper's 1 m start height")
SPEED_SIGMA = Range("speed sigma", 0.0, 2.5, "m/s", "start forward speed noise; the issue's 0.1 and 0.5 m/s; at "
                    "most half the paper's 5 m/s")
SENSE_SIGMA = Range("sensing sigma", 0.0, 1000.0, "m", "noise on the D the learner sees; the issue's 0.1 and 1 m")
SEEDS = Range("--seeds", 1, 1000, "", "seeds of each noisy condition; the issue asks for at least 10", integer=True)

# ---------------------------------------------------------------- learners (issue 14, §4)

BUDGET = Range("--budget", 1, 10**6, "", "candidates one optimisation run evaluates", integer=True)
CAMPAIGN_SEEDS = Range("--seeds", 1, 100, "", "runs of each family and method; the issue asks for at least 5",
                       integer=True)
RANDOM_STARTS = Range("random starts N", 1, 10**6, "", "starts drawn at random; the issue's 4000", integer=True)

# ---------------------------------------------------------------- ground, wear and load (issue 13, §4)

STEP_X = Range("step position X", -1e4, 1e4, "m", "where the step or the stairs begin; a magnitude cap")
STEP_HEIGHT = Range("step height H", -100.0, 100.0, "m", "negative for a step down; |H| must also stay below the "
                    "start height y0")
STEP_LENGTH = Range("stair length L", 0.0, 1e4, "m", "one step every L metres", lo_open=True)
ROUGHNESS = Range("roughness sigma", 0.0, 1.0, "m", "standard deviation of the segment heights; the issue's "
                  "0 to 10 cm")
SEGMENT = Range("segment length L", 0.0, 1e4, "m", "length of each rough segment; the issue's 0.5 m",
                lo_open=True)
GROUND_CELLS = 10**6
"""Most rough segments one ground may hold (the episode's reach divided by the segment length)."""
WEAR = Range("wear W", 0.0, 1.0, "", "share of the stiffness lost per episode; the issue's 0 to 3%", hi_open=True)
LOAD = Range("load M", 0.0, 1e5, "kg", "mass added to the body; the issue's 20 kg")
CHANGE_EPISODE = Range("change episode N", 1, 10_000, "", "episodes before the change; at most max_episodes",
                       integer=True)

# ---------------------------------------------------------------- work

FIRST_EPISODE_STEPS = 1e10
"""Most Euler steps of a grid's first episodes (starts × steps); the paper's baseline takes 1.6·10^7."""
LIFETIME_STEPS = 1e9
"""Most steps of one lifetime (max_episodes × steps per episode); the paper's lifetimes take 10^6."""
TOTAL_STEPS = 1e16
"""Most steps of all lifetimes of one command, counted as if each ran all its episodes in full:
10 × the paper-sized combined search (640,000 pairs × 1600 starts × 100 × 10,000 ≈ 10^15), which takes
about an hour on 2 cores (most lifetimes end early)."""

TRAJECTORY_COLUMNS = 6
"""Columns of a trajectory: t, x, y, vx, vy, phase (:data:`slipadapt.kernels.layout.N_TRAJ`)."""
TRAJECTORY_COPIES = 3
"""Copies of a trajectory alive at once: the kernel's buffer, the table and the file writer's."""
BYTES_PER_START = 512
"""Memory per start of a grid's first episodes: starts, status, the 11-slot record, the baseline map,
and the JSON output of ``--json``."""
BYTES_PER_LIFETIME_RUN = 128
"""Memory per lifetime of one kernel call: its status and 4-slot record and their decoded copies."""
BYTES_PER_LIFETIME_KEPT = 64
"""Memory per lifetime a result keeps (end, episodes, α, k) and the tables written from it."""
BYTES_PER_DESCENT_STEP = 96
"""Memory per step of the shared ballistic descent the lane engine tabulates once per call."""
BYTES_PER_WORKER = 512 * 2**20
"""Memory of one Dask worker process before any work (Python, numpy, numba, the compiled kernels)."""

MEMORY_FRACTION = 0.5
"""Share of the machine's physical memory one command may plan to use."""
FALLBACK_MEMORY = 8 * 2**30
"""Physical memory assumed where the system does not say (bytes)."""


def physical_memory() -> int:
    """This machine's physical memory in bytes, or :data:`FALLBACK_MEMORY` where it cannot be read."""
    try:
        total = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, ValueError, OSError):
        return FALLBACK_MEMORY
    return int(total) if total > 0 else FALLBACK_MEMORY


def memory_cap() -> int:
    """Most bytes one command may plan to use: :data:`MEMORY_FRACTION` of :func:`physical_memory`."""
    return int(MEMORY_FRACTION * physical_memory())


def _gib(n: float) -> str:
    return f"{n / 2**30:.3g} GiB"


def check_memory(what: str, nbytes: float) -> None:
    """Raise :class:`InputError` if ``what`` would need more than :func:`memory_cap` bytes."""
    cap = memory_cap()
    if nbytes > cap:
        raise InputError(f"{what} would need about {_gib(nbytes)} of memory, over the limit of {_gib(cap)} "
                         f"(half of this machine's {_gib(physical_memory())}); ask for less work")


def check_steps(what: str, steps: float, cap: float, advice: str) -> None:
    """Raise :class:`InputError` if ``what`` takes more than ``cap`` integration steps."""
    if steps > cap:
        raise InputError(f"{what} would take {_fmt(steps)} steps, over the limit of {_fmt(cap)} "
                         f"(hours or more of computing); {advice}")


def check_trajectory(n_steps: int) -> None:
    """Refuse a recorded trajectory of ``n_steps`` steps that would not fit in memory.

    Its size is (n_steps + 1) rows × :data:`TRAJECTORY_COLUMNS` × 8 bytes, times
    :data:`TRAJECTORY_COPIES`.
    """
    nbytes = (n_steps + 1) * TRAJECTORY_COLUMNS * 8 * TRAJECTORY_COPIES
    check_memory(f"a trajectory of {_fmt(n_steps + 1)} rows", nbytes)


def check_first_episodes(n_starts: int, n_steps: int) -> None:
    """Refuse first episodes (the §3.1 baseline) of ``n_starts`` starts × ``n_steps`` steps that are too big.

    Steps: n_starts × n_steps ≤ :data:`FIRST_EPISODE_STEPS`; memory: n_starts × :data:`BYTES_PER_START`.
    """
    check_steps(f"the first episodes of {_fmt(n_starts)} starts × {_fmt(n_steps)} steps",
                float(n_starts) * n_steps, FIRST_EPISODE_STEPS,
                "use a smaller grid, a shorter --duration or a larger --dt")
    check_memory(f"the first episodes of {_fmt(n_starts)} starts", float(n_starts) * BYTES_PER_START)


def check_lifetimes(n_lifetimes: int, max_episodes: int, n_steps: int, in_flight: int, kept: int = 0,
                    extra_bytes: float = 0.0) -> None:
    """Refuse lifetimes that would take too long or not fit in memory (§2.2).

    Parameters
    ----------
    n_lifetimes : int
        Lifetimes the command runs in all (rule pairs × starts).
    max_episodes, n_steps : int
        Episodes per lifetime and steps per episode.
    in_flight : int
        Most lifetimes of one kernel call (:data:`BYTES_PER_LIFETIME_RUN` each).
    kept : int
        Lifetimes whose outcomes the result keeps (:data:`BYTES_PER_LIFETIME_KEPT` each).
    extra_bytes : float
        Any other memory the command needs, in bytes.
    """
    check_steps(f"a lifetime of {_fmt(max_episodes)} episodes × {_fmt(n_steps)} steps",
                float(max_episodes) * n_steps, LIFETIME_STEPS,
                "use fewer --max-episodes, a shorter --duration or a larger --dt")
    check_steps(f"{_fmt(n_lifetimes)} lifetimes of up to {_fmt(max_episodes)} episodes × {_fmt(n_steps)} steps",
                float(n_lifetimes) * max_episodes * n_steps, TOTAL_STEPS,
                "use a smaller grid, a sample, fewer --max-episodes or fewer steps per episode")
    nbytes = (float(in_flight) * BYTES_PER_LIFETIME_RUN + float(kept) * BYTES_PER_LIFETIME_KEPT
              + float(n_steps) * BYTES_PER_DESCENT_STEP + extra_bytes)
    check_memory(f"{_fmt(n_lifetimes)} lifetimes", nbytes)


def check_workers(workers: int, in_flight: int) -> None:
    """Refuse ``workers`` local Dask worker processes that would not fit in memory together.

    Each needs :data:`BYTES_PER_WORKER` and holds up to ``in_flight`` lifetimes of one task.
    """
    per_worker = BYTES_PER_WORKER + float(in_flight) * BYTES_PER_LIFETIME_RUN
    check_memory(f"{_fmt(workers)} worker processes", workers * per_worker)


def check_starts_in_learning_range(grid_alpha: tuple[float, float], learn_alpha: tuple[float, float]) -> None:
    """Refuse a grid whose attack angles (deg) leave the learning range (deg) of the interpretation (§2.2).

    A lifetime that starts outside the range could only end as unsuitable at once.
    """
    (g0, g1), (l0, l1) = grid_alpha, learn_alpha
    if g0 < l0 or g1 > l1:
        raise InputError(f"grid angles [{g0:g}, {g1:g}]° must lie inside the learning range [{l0:g}, {l1:g}]° "
                         "(--alpha-min/--alpha-max within --learn-alpha-min/--learn-alpha-max)")


def n_steps(duration: float, dt: float) -> int:
    """Steps of an episode, round(duration / dt), checked against :data:`N_STEPS` before rounding.

    ``duration`` and ``dt`` must already lie in :data:`DURATION` and :data:`DT`, so the ratio is finite.
    """
    ratio = duration / dt
    if not ratio <= N_STEPS.hi:
        raise InputError(f"duration / dt = {_fmt(duration)} s / {_fmt(dt)} s = {_fmt(ratio)} steps per episode, "
                         f"over the limit of {_fmt(N_STEPS.hi)} ({N_STEPS.why}); use a larger dt or a shorter "
                         "duration")
    return int(round(ratio))


__all__ = ["Range", "parse_number", "shown", "physical_memory", "memory_cap", "check_memory", "check_steps",
           "check_trajectory", "check_first_episodes", "check_lifetimes", "check_workers",
           "check_starts_in_learning_range", "n_steps"]

# ---------------------------------------------------------------- dynamics (issue 15)

ENERGY = Range("energy E", 0.0, 1e9, "J", "the body's mechanical energy m·g·y + m·v²/2 at an apex; the paper's start "
               "(y = 1 m, vx = 5 m/s, m = 80 kg) has 1784.8 J", lo_open=True)
APEX_SAMPLES = Range("--samples", 2, 100_000, "", "apex heights sampled between touchdown height and the highest apex",
                     integer=True)
APEX_SCALE = Range("E/(m·g·l0)", 0.0, 1e4, "", "the highest apex in leg lengths; beyond 10,000 the stride's "
                   "positions lose the precision its events need", lo_open=True)
ORBIT_STRIDES = Range("max_strides", 1, 100_000, "", "strides an orbit of the return map may take", integer=True)

# ---------------------------------------------------------------- animations (issue 16)

FPS = Range("--fps", 0.01, 120.0, "frames/s", "frames per second of the video; below 0.01 a GIF cannot hold a "
            "frame's duration (at most 655.35 s) and ffmpeg's MP4 muxer fails")
EXPLORER_LIFETIMES = Range("--lifetimes", 0, 100, "", "best rule sets per sweep held episode by episode; each adds "
                           "up to about 0.3 MB to the page", integer=True)
EXPLORER_SEARCH_MAPS = Range("--search-maps", 0, 1000, "", "the search's best pairs whose maps the page holds; each "
                             "adds about 0.5 kB", integer=True)
PLAYBACK = Range("--playback-speed", 0.0, 1000.0, "", "simulated seconds per second of video (1: real time); "
                 "raised where the video would last over a minute", lo_open=True)
