"""Exception types raised by slipadapt's public functions."""


class SlipadaptError(Exception):
    """Base class of every error slipadapt raises on purpose."""


class InputError(SlipadaptError, ValueError):
    """An argument is outside the domain of the model (bad number, unknown name...)."""
