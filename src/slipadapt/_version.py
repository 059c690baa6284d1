"""The version of slipadapt: the one place it is written (``pyproject.toml`` reads it from here)."""

__version__ = "1.0.0"
