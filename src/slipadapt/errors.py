"""Exception types raised by slipadapt's public functions."""


class SlipadaptError(Exception):
    """Base class of every error slipadapt raises on purpose."""


class InputError(SlipadaptError, ValueError):
    """An argument is outside the domain of the model (bad number, unknown name...)."""


def quote(text, limit: int = 80) -> str:
    """``text`` as a string of at most about ``limit`` characters, for error lines.

    Longer text is cut, and the cut marked with how many characters were left out.
    """
    s = str(text)
    if len(s) <= limit:
        return s
    return f"{s[:limit]}… ({len(s) - limit} more characters)"


class SlipadaptWarning(UserWarning):
    """Base class of slipadapt's warnings (the command line prints each as one ``warning:`` line)."""


def quote_path(path, limit: int = 80) -> str:
    """A file path for an error line: its last ``limit`` characters (the file's name is the informative part)."""
    s = str(path)
    return s if len(s) <= limit else f"…{s[-limit:]}"
