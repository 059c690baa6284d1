"""Status codes returned by the kernels, and what they mean.

Kernels never raise: an episode that falls or times out returns one of these
integer codes, and Python code turns it into a message for people.
"""

from __future__ import annotations

from enum import IntEnum


class EpisodeEnd(IntEnum):
    """Why an episode ended (paper §2.1)."""

    TIME = 0
    """The body was still above ground when the episode time ran out: stable."""
    FALL = 1
    """The body's height dropped below ground level (y < 0)."""

    @property
    def label(self) -> str:
        """Short machine-readable label: ``"time"`` or ``"fall"``."""
        return _EPISODE_LABELS[self]

    @property
    def message(self) -> str:
        """One sentence for people."""
        return _EPISODE_MESSAGES[self]


_EPISODE_LABELS = {EpisodeEnd.TIME: "time", EpisodeEnd.FALL: "fall"}
_EPISODE_MESSAGES = {
    EpisodeEnd.TIME: "reached the end of the episode without falling (stable)",
    EpisodeEnd.FALL: "fell: the body dropped below ground level (y < 0)",
}

PHASE_FLIGHT = 0
"""Phase code of a ballistic flight phase in trajectories."""
PHASE_STANCE = 1
"""Phase code of a stance phase (foot on the ground) in trajectories."""


class LifetimeEnd(IntEnum):
    """How a lifetime of up to 100 episodes ended (paper §2.1–2.2)."""

    SUCCESS = 0
    """Stable locomotion was reached (see the interpretation's success criterion)."""
    EXHAUSTED = 1
    """All episodes were used without reaching stable locomotion."""
    UNSUITABLE = 2
    """A parameter left its range (α < 20° or > 90°, k ≤ 0, or non-finite): "the
    learning process is terminated … and the rule set is determined unsuitable"."""

    @property
    def label(self) -> str:
        """Short machine-readable label."""
        return self.name.lower()

    @property
    def message(self) -> str:
        """One sentence for people."""
        return _LIFETIME_MESSAGES[self]


_LIFETIME_MESSAGES = {
    LifetimeEnd.SUCCESS: "reached stable locomotion",
    LifetimeEnd.EXHAUSTED: "used every episode without reaching stable locomotion",
    LifetimeEnd.UNSUITABLE: "a parameter left its allowed range; the lifetime was terminated",
}


class StrideEnd(IntEnum):
    """How one stride of the apex return map ended (issue 15; Seyfarth et al. 2002).

    A stride runs from one apex (vy = 0) through flight, touchdown, stance
    and lift-off to the next apex. Every code but ``APEX`` makes the map
    undefined there (NaN).
    """

    APEX = 0
    """The next apex was reached."""
    FALL = 1
    """The body reached the ground (y = 0) in stance."""
    NO_TOUCHDOWN = 2
    """The apex is at or below the touchdown height l0·sin α: the leg never touches down."""
    LIFTOFF_DOWN = 3
    """The body left the ground with vy ≤ 0, so it never reaches another apex."""
    BACKWARDS = 4
    """The body left the ground moving backwards (vx ≤ 0)."""
    NO_LIFTOFF = 5
    """The stance lasted longer than an episode (the duration of :class:`SLIPParams`) without lift-off."""

    @property
    def label(self) -> str:
        """Short machine-readable label, e.g. ``"no_touchdown"``."""
        return self.name.lower()

    @property
    def message(self) -> str:
        """One sentence for people."""
        return _STRIDE_MESSAGES[self]


_STRIDE_MESSAGES = {
    StrideEnd.APEX: "reached the next apex",
    StrideEnd.FALL: "fell: the body reached the ground in stance",
    StrideEnd.NO_TOUCHDOWN: "no touchdown: the apex is not above the touchdown height l0·sin α",
    StrideEnd.LIFTOFF_DOWN: "lift-off with vy ≤ 0: the body never reaches another apex",
    StrideEnd.BACKWARDS: "the body left the ground moving backwards (vx ≤ 0)",
    StrideEnd.NO_LIFTOFF: "no lift-off within an episode's duration",
}
