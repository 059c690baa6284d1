"""Learning rules that users write: a plain Python function, compiled by numba, run in the engines.

The contract (``docs/rules.md``)::

    def update(alpha, stiffness, distance, delta, stable, episode, memory):
        ...
        return new_alpha, new_stiffness

is called after every episode of a lifetime that has not ended, with the
episode's attack angle (°) and stiffness (N/m), its distance D (m) and
ΔD = D_i − D_{i−1} (m, NaN where the interpretation has none) as the
interpretation reads them, whether it was stable, its index (from 0), and 8
float64 slots of ``memory`` that start at 0 in every lifetime. The lifetime
ends as it does for the paper's rules (§2.2). The function is compiled once
with the signature :data:`~slipadapt.kernels.learning.RULE_SIGNATURE` and
numpy's error model (a division by zero gives inf, which ends the lifetime
as unsuitable), with bounds checking on; the engines call it through a
function pointer, so one compiled engine serves every rule.
"""

from __future__ import annotations

import hashlib
import importlib.util
import inspect
import itertools
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numba as nb
import numpy as np

from ..errors import InputError
from ..kernels.learning import MEMORY_SLOTS, RULE_SIGNATURE

RULE_PARAMETERS = ("alpha", "stiffness", "distance", "delta", "stable", "episode", "memory")
"""The arguments of a rule, in order."""
DEFAULT_FUNCTION = "update"
"""The function a rule file is searched for when ``FILE.py`` is given without ``:NAME``."""

_SHOWN = 80
_modules = itertools.count()


class RuleError(InputError):
    """A user's rule cannot be loaded, compiled or run."""


def _short(text) -> str:
    text = str(text).strip().splitlines()[0] if str(text).strip() else ""
    return text if len(text) <= _SHOWN else text[:_SHOWN - 1] + "…"


@dataclass(frozen=True, eq=False)
class UserRule:
    """A user's learning rule, compiled and checked.

    Attributes
    ----------
    name : str
        ``file.py:function`` for a rule file, else the function's qualified name.
    sha256 : str or None
        Hash of the rule file's text, recorded with every result it makes.
    function : callable
        The Python function.
    dispatcher : numba dispatcher
        The function compiled for :data:`~slipadapt.kernels.learning.RULE_SIGNATURE`.
    """

    name: str
    sha256: str | None
    function: Callable = field(repr=False)
    dispatcher: Any = field(repr=False)

    def describe(self) -> dict:
        """What stored results record of the rule."""
        return {"name": self.name, "sha256": self.sha256}

    def __call__(self, alpha, stiffness, distance, delta, stable, episode, memory):
        """Call the compiled rule from Python (for tests and exploration)."""
        return self.dispatcher(float(alpha), float(stiffness), float(distance), float(delta), bool(stable),
                               int(episode), np.ascontiguousarray(memory, dtype=np.float64))


def compile_rule(function: Callable, name: str | None = None, sha256: str | None = None) -> UserRule:
    """Compile a Python function (or a numba-jitted one) as a learning rule and try it once.

    Raises :class:`RuleError` with one line if it does not take the seven
    arguments of the contract, numba cannot compile it, it does not return
    two numbers, or a trial call (α = 45°, k = 20,000 N/m, D = ΔD = 1 m,
    not stable, episode 0, memory zeros) raises.
    """
    py_func = getattr(function, "py_func", function)
    name = name or getattr(py_func, "__qualname__", repr(py_func))
    if not inspect.isfunction(py_func):
        raise RuleError(f"rule {_short(name)} is not a Python function")
    try:
        params = list(inspect.signature(py_func).parameters.values())
    except (TypeError, ValueError):
        params = []
    positional = [p for p in params if p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]
    if len(positional) != len(RULE_PARAMETERS) or len(params) != len(positional):
        raise RuleError(f"rule {_short(name)} must take the 7 arguments ({', '.join(RULE_PARAMETERS)}); "
                        f"it takes {len(params)}")
    options = dict(error_model="numpy", boundscheck=True)
    try:
        typed = nb.njit(**options)(py_func)
        typed.compile(RULE_SIGNATURE.args)
    except Exception as e:  # numba raises many types; each is a rule the engines cannot run
        raise RuleError(f"numba cannot compile rule {_short(name)}: {_short(_numba_reason(str(e)))}") from None
    returned = typed.overloads[RULE_SIGNATURE.args].signature.return_type
    if not (isinstance(returned, nb.types.BaseTuple) and len(returned) == 2
            and all(isinstance(t, (nb.types.Number, nb.types.Boolean)) for t in returned)):
        raise RuleError(f"rule {_short(name)} must return two numbers (alpha, stiffness); it returns {returned}")
    dispatcher = nb.njit(RULE_SIGNATURE, **options)(py_func)
    try:
        dispatcher(45.0, 20000.0, 1.0, 1.0, False, 0, np.zeros(MEMORY_SLOTS))
    except Exception as e:
        raise RuleError(f"rule {_short(name)} raised {type(e).__name__} on a trial call: {_short(e)}") from None
    return UserRule(name=name, sha256=sha256, function=py_func, dispatcher=dispatcher)


def _numba_reason(message: str) -> str:
    """The informative line of a numba error message."""
    lines = [ln.strip() for ln in message.splitlines() if ln.strip()]
    for ln in lines:
        if not ln.startswith(("Failed in", "During:", "File ", "^", "<source", "No implementation")):
            return ln
    return lines[0] if lines else "unknown error"


def parse_rule_spec(spec: str) -> tuple[Path, str]:
    """``FILE.py[:FUNCTION]`` → (path, function name; default :data:`DEFAULT_FUNCTION`)."""
    spec = str(spec)
    path, sep, func = spec.rpartition(":")
    if not sep or not func.isidentifier() or not path:
        path, func = spec, DEFAULT_FUNCTION
    return Path(path), func


def load_rule_file(spec: str) -> UserRule:
    """Load, compile and check the rule ``FILE.py:FUNCTION`` (see :func:`compile_rule`).

    The file is run as a module of its own. It may import numpy and math;
    the other plain functions it defines are compiled with numba too, so the
    rule may call them, and helpers imported from elsewhere must be jitted.
    """
    path, func = parse_rule_spec(spec)
    shown = f"{path.name}:{func}"
    if path.suffix != ".py":
        raise RuleError(f"a rule file is a .py file, got {_short(path)}")
    if not path.is_file():
        raise RuleError(f"rule file {_short(path)} does not exist")
    try:
        text = path.read_bytes()
    except OSError as e:
        raise RuleError(f"cannot read rule file {_short(path)}: {e.strerror}") from None
    module_name = f"slipadapt_user_rule_{next(_modules)}"
    try:
        module_spec = importlib.util.spec_from_file_location(module_name, path)
        module = importlib.util.module_from_spec(module_spec)
        module_spec.loader.exec_module(module)
    except Exception as e:
        where = f" (line {e.lineno})" if isinstance(e, SyntaxError) and e.lineno else ""
        raise RuleError(f"cannot load rule file {_short(path)}: {type(e).__name__}{where}: {_short(e)}") from None
    if not hasattr(module, func):
        raise RuleError(f"rule file {_short(path)} defines no function {func!r}")
    rule = getattr(module, func)
    for name, value in list(vars(module).items()):
        # the file's other plain functions are compiled too, so that the rule can call them
        if inspect.isfunction(value) and value.__module__ == module_name and value is not rule:
            setattr(module, name, nb.njit(error_model="numpy", boundscheck=True)(value))
    return compile_rule(rule, name=shown, sha256=hashlib.sha256(text).hexdigest())


def run_guarded(rule: UserRule, run: Callable[[], None]) -> None:
    """Run engine code that calls ``rule``, turning an exception raised inside it into a :class:`RuleError`.

    An exception raised by the rule inside a parallel kernel reaches Python
    as a ``SystemError`` whose cause is the original one; in a serial kernel
    it arrives as itself.
    """
    try:
        run()
    except Exception as e:
        cause = (e.__cause__ or e.__context__ or e) if isinstance(e, SystemError) else e
        raise RuleError(f"rule {_short(rule.name)} raised {type(cause).__name__} during the run: "
                        f"{_short(cause)}") from None
