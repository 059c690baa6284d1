"""Metadata attached to every stored result: what made it, with what, and when."""

from __future__ import annotations

import datetime as _dt
import platform

from .._version import __version__


def package_version() -> str:
    """The version of slipadapt that is running (:data:`slipadapt.__version__`)."""
    return __version__


def provenance(**parts) -> dict:
    """Provenance record: package version, UTC time, Python, machine, plus ``parts``.

    Objects with a ``to_dict`` method are stored as their dicts.
    """
    record = {
        "slipadapt_version": package_version(),
        "created_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "python": platform.python_version(),
        "machine": platform.machine(),
    }
    for key, value in parts.items():
        record[key] = value.to_dict() if hasattr(value, "to_dict") else value
    return record
