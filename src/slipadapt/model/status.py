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
