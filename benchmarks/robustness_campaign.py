"""Robustness campaign: use the ``slipadapt`` CLI the way a careful hostile user would, and count outcomes.

Run it from the repository root with the project's virtual environment::

    . .venv/bin/activate
    python benchmarks/robustness_campaign.py --out /tmp/campaign                 # full run
    python benchmarks/robustness_campaign.py --out /tmp/campaign \\
        --bad 60 --borderline 10 --kills 3 --races 3                              # a quick check

It is not a pytest module (its name does not start with ``test_``); it drives the
installed console script in subprocesses, exactly as a user's shell would, and
writes ``OUT/campaign.json`` plus a summary table on stdout. The same ``--seed``
gives the same command lines, kill delays and race orders.

Four parts:

1. **Bad inputs** (``--bad N``). A seeded generator takes a small valid base
   command for every command (``episode``, ``baseline``, ``lifetime``,
   ``success``, ``sweep angle``, ``sweep stiffness``, ``combine``,
   ``calibrate``, ``reproduce``, ``report``, ``search combined``) and makes one
   or two values hostile: huge, tiny, zero, negative, nan/inf, text, other
   scripts' digits, empty, 100 kB, bad rule sets and rule files, unphysical
   physics, bad paths, unknown options, missing required options, unreachable
   schedulers, work that would not fit. Only inputs that docs/limits.md (or
   plain sense) says are invalid are used; each must fail *cleanly*:

   ``clean``
       exit status 2, stderr is exactly one non-empty line starting with
       ``slipadapt: error:`` (at most 300 characters: the line quotes at most
       ~80 characters of what was typed), no ``Traceback``, and nothing in the
       case's fresh working directory was created, changed or removed.

   Anything else is counted as, in this order of precedence: ``hang`` (no
   exit within ``--timeout`` s, 60 by default), ``traceback``, ``exit-0`` (the
   bad input was accepted and computed), ``other-exit`` (neither 0 nor 2,
   signals included), ``multi-line`` (exit 2 but not exactly one stderr line),
   ``bad-prefix`` (one line not starting ``slipadapt: error:``),
   ``wrote-files`` (exit 2 but files left behind), ``long-line`` (a clean
   failure whose line is over 300 characters).

   A separate **borderline** set (``--borderline B``) holds inputs that may be
   valid (extreme but in-range values, ``+3``, ``2.0`` for integers, an
   upper-case choice, ...): exit 0 (``ok-0``) or a clean exit 2 are both fine,
   a traceback, hang or other exit is not. They are reported apart.

   Every case runs in its own fresh temporary directory as the working
   directory (relative ``--out`` paths land there), ``--jobs`` at a time.

2. **Kills** (``--kills K``). A sweep (``sweep stiffness`` on 8 × 8) and a
   search (``search combined`` on 4 × 4, 4000 sampled pairs in chunks of 100)
   run once uninterrupted as references. Then the same commands are started
   into work directories and killed after a seeded random delay between 0.3 s
   and the reference's wall time, alternately with SIGKILL and SIGINT (sent to
   the process group, as a terminal's Ctrl-C is). One work directory takes 3 or
   4 kills that land (the command still running when the signal comes), each
   start resuming the last, before a final run to completion, so resumes of
   resumed runs are tested; a start that finishes before its signal ends its
   work directory early. K counts kills that landed. The finished
   ``starts.parquet`` (sweep; key rule_index, start_index) and
   ``pairs.parquet`` (search; key pair) are compared row by row with the
   reference: rows lost, duplicated, changed, extra. A SIGINT that reaches a
   running command must give exit status 130 and one stderr line, no
   traceback (counted strictly, and also with blank lines ignored).

3. **Races** (``--races R``). Two ``sweep angle`` runs on a 2 × 2 grid with
   different settings (``--max-episodes 50`` and ``100``) start together on one
   ``--out``. Recorded: both exit codes (how often both exited 0), whether the
   stored settings agree everywhere (``chunks/manifest.json``, ``sweep.json``,
   the ``b"slipadapt"`` schema metadata of ``rule_sets.parquet`` and
   ``starts.parquet``, the chunks' ``settings_sha256``), whether the stored rows
   are the uninterrupted reference's for the stored setting, and whether
   rerunning the winner's command exits 0 and changes no file.

4. A summary table on stdout and ``OUT/campaign.json`` with all counts, every
   non-clean case's command line (at most 200 characters) and stderr tail, the
   machine and the date.

Only the standard library and pyarrow (a dependency of slipadapt) are used;
nothing of slipadapt is imported, so the campaign tests the installed CLI as a
user would meet it.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import datetime
import hashlib
import json
import os
import platform
import random
import shlex
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import pyarrow.parquet as pq

REPO = Path(__file__).resolve().parents[1]
ERROR_PREFIX = "slipadapt: error:"
MAX_LINE = 300
"""An error line longer than this quotes too much of the input (the promise is ~80 characters)."""

# ----------------------------------------------------------------------------- values

X100K = "x" * 100_000
"""A 100 kB argument (Linux takes up to 128 kB per argument)."""
NINES = "9" * 400
RULE = "Increase, Unfixed, Fixed, 0.67, 0.23"
"""The paper's best angle rule set, a valid base value."""

NUM_BAD = ["nan", "-nan", "NaN", "inf", "-inf", "Infinity", "1e308", "-1e308", "1e400", "abc", "", " ",
           "\u0663", "\uff11\uff12", "\u0660\u066b\u0665", "\u0969", "1_000", "0x10", "5\n5", "1e", "1,5",
           "0", "-0", "-1", "100000000", X100K, "1" + "0" * 400, "5 m"]
"""Invalid for every real-valued option (every range excludes 0, negatives and 1e8; see docs/limits.md)."""
INT_BAD = ["nan", "inf", "-inf", "1.5", "abc", "", " ", "\u0663", "\uff11\uff12", "1_000", "0x10", "1e308",
           X100K, NINES, "-1", "3 pairs"]
"""Invalid for every integer option (every integer range starts at 0 or 1)."""

TINY_BAD = ["1e-308", "1e-9", "5e-324"]
"""Below every lower bound of the model constants and of --stiffness-factor."""
ANGLE_BAD = ["180", "181", "360", "-90", "1e8", "180.0000001"]
STIFF_BAD = ["10000001", "1e8", "-20000", "1e308"]

RANGE_BAD = {
    "--mass": TINY_BAD + ["0.0009", "100001", "1e6"],
    "--rest-length": TINY_BAD + ["0.0009", "101", "1e4"],
    "--gravity": TINY_BAD + ["-9.81", "-1000", "1001"],
    "--dt": TINY_BAD + ["0.051", "1", "9e-7"],
    "--duration": TINY_BAD + ["10001", "1e5"],
    "--speed": TINY_BAD + ["-5", "101"],
    "--height": TINY_BAD + ["-1", "101"],
    "--alpha": ANGLE_BAD, "--alpha-min": ANGLE_BAD, "--alpha-max": ANGLE_BAD,
    "--learn-alpha-min": ANGLE_BAD, "--learn-alpha-max": ANGLE_BAD,
    "--stiffness": STIFF_BAD, "--stiffness-min": STIFF_BAD, "--stiffness-max": STIFF_BAD,
    "--stiffness-factor": TINY_BAD + ["0.5", "0.999", "1000001"],
    "--n-alpha": ["0", "1001", "100000000"], "--n-stiffness": ["0", "1001", "100000000"],
    "--max-episodes": ["0", "10001", "100000000"],
    "--sample": ["0", "640001", "100000000"],
    "--seed": ["4294967296", "-4294967296", "1" + "0" * 30],
    "--chunk-pairs": ["0", "640001", "100000000"],
    "--workers": ["0", "1025", "100000000"],
    "--full": ["101", "100000000"],
}
"""Range-specific invalid values, on top of NUM_BAD / INT_BAD."""

REAL_OPTIONS = {"--mass", "--rest-length", "--gravity", "--dt", "--duration", "--speed", "--height", "--alpha",
                "--alpha-min", "--alpha-max", "--learn-alpha-min", "--learn-alpha-max", "--stiffness",
                "--stiffness-min", "--stiffness-max", "--stiffness-factor"}
INT_OPTIONS = {"--n-alpha", "--n-stiffness", "--max-episodes", "--sample", "--seed", "--chunk-pairs", "--workers",
               "--full"}
CHOICES = {
    "--first-delta": ["zero", "skip"], "--zero-delta": ["hold", "worse", "better"],
    "--eq1-denominator": ["as_written", "abs"], "--amount-pairing": ["better_worse", "increase_decrease"],
    "--angle-unit": ["degrees", "radians"], "--success": ["first_stable", "final_stable"],
    "--distance": ["body_x", "foot_x", "abs_body_x", "path_length", "nominal"],
    "--unfixed-scaling": ["all", "fixed_only"], "--joint-update": ["simultaneous", "alternating"],
}
CHOICE_BAD = ["bogus", "", " ", "\u0663", X100K, "zero|skip", "nominal,body_x"]
INTEGRATOR_BAD = ["rk4", "", "EULER", "eu ler", "exact,euler", "\u0663", X100K]
RULE_BAD = [
    "Sideways, Fixed, Fixed, 0.5, 0.5", "Increase, Bogus, Fixed, 0.5, 0.5", "Increase, Fixed, Sometimes, 0.5, 0.5",
    "Increase, Fixed, Fixed, 0.5", "Increase, Fixed, Fixed, 0.5, 0.5, 0.5", "Increase, Unfixed",
    "Increase, Unfixed, Fixed, 1e308, 0.23", "Increase, Unfixed, Fixed, -0.1, 0.23",
    "Increase, Unfixed, Fixed, 0.67, -1e-9", "Increase, Unfixed, Fixed, 100.5, 0.23",
    "Increase, Unfixed, Fixed, \u0660\u066b\u0666\u0667, 0.23", "Increase, Unfixed, Fixed, \uff10.5, 0.23",
    "Increase, Unfixed, Fixed, 0.67, nan", "Increase, Unfixed, Fixed, inf, 0.23",
    "Increase, Fixed, Fixed, 1_0, 1", "Increase, Fixed, Fixed, 0x1, 1", "", " ", ",,,,", X100K,
    "Increase, Unfixed, Fixed, 0.67, " + "9" * 5000, "Increase; Unfixed; Fixed; 0.67; 0.23",
]
SCHEDULER_BAD = ["tcp://127.0.0.1:1", "127.0.0.1:1", "tcp://", "tcp://127.0.0.1:0", "tcp://127.0.0.1:99999",
                 "http://127.0.0.1:1", "tcp://\u0661:1", "tcp://127.0.0.1:-5", "", X100K,
                 "tcp://10.255.255.1:8786"]

OUT_BAD = ["afile", "afile/sub", "/proc/slipadapt-campaign/out", "/dev/null/out", "x" * 300, "a/" * 2100 + "x",
           "ok/" + "y" * 256]
"""Bad --out values: an existing regular file, below one, below /proc and /dev/null (nothing can be created
there, root or not), a 300-byte name, a 4200-byte path, a 256-byte last name."""
TRAJECTORY_BAD = ["t.txt", "t", "t.csv.bak", "adir", "afile/t.csv", "/proc/slipadapt-campaign/t.csv",
                  "x" * 300 + ".csv", ""]
REPORT_OUT_BAD = ["missing-dir", "afile", "emptydir", "/proc/slipadapt-campaign", "x" * 300, "a/" * 2100 + "x"]

RULE_FILES = {
    "syntax.py": "def update(:\n",
    "nofunc.py": "def other(alpha):\n    return alpha\n",
    "twoargs.py": "def update(alpha, stiffness):\n    return alpha, stiffness\n",
    "uncompilable.py": ("def update(alpha, stiffness, distance, delta, stable, episode, memory):\n"
                        "    return {'a': alpha}, object()\n"),
    "onevalue.py": "def update(alpha, stiffness, distance, delta, stable, episode, memory):\n    return alpha\n",
    "raises.py": ("def update(alpha, stiffness, distance, delta, stable, episode, memory):\n"
                  "    raise ValueError('no')\n"),
    "outofbounds.py": ("def update(alpha, stiffness, distance, delta, stable, episode, memory):\n"
                       "    return alpha + memory[episode + 20], stiffness\n"),
    "importerror.py": "import no_such_module_xyz\n\ndef update(a, k, d, dd, s, e, m):\n    return a, k\n",
}
"""Rule files that cannot run (docs/rules.md: refused before any work, one line, exit 2)."""
GOOD_RULE = ("def update(alpha, stiffness, distance, delta, stable, episode, memory):\n"
             "    return alpha + 1.0, stiffness\n")


# ----------------------------------------------------------------------------- commands

SMALL_GRID = ["--n-alpha", "2", "--n-stiffness", "2"]
SHORT = ["--max-episodes", "5", "--duration", "1"]


@dataclass(frozen=True)
class Command:
    """A valid, quick base command line and the options a mutation may make hostile."""

    name: str
    base: tuple[str, ...]
    options: tuple[str, ...]
    required: tuple[str, ...] = ()
    """Options of ``base`` whose removal must be refused (missing required option)."""
    writes: bool = True
    """Whether the command takes ``--out`` as an output directory."""


MODEL = ("--mass", "--rest-length", "--gravity", "--dt", "--duration", "--speed", "--height", "--integrator")
GRID = ("--alpha-min", "--alpha-max", "--n-alpha", "--stiffness-min", "--stiffness-max", "--n-stiffness")
LEARN = tuple(CHOICES) + ("--stiffness-factor", "--max-episodes", "--learn-alpha-min", "--learn-alpha-max")

COMMANDS = [
    Command("episode", ("episode", "--alpha", "68", "--stiffness", "20000", "--duration", "1"),
            ("--alpha", "--stiffness", "--trajectory") + MODEL, required=("--alpha", "--stiffness"), writes=False),
    Command("baseline", ("baseline", *SMALL_GRID, "--duration", "1", "--out", "out"), GRID + MODEL + ("--out",)),
    Command("lifetime", ("lifetime", "--alpha", "60", "--stiffness", "20000", "--angle-rule", RULE, *SHORT),
            ("--alpha", "--stiffness", "--angle-rule", "--stiffness-rule", "--rule-file") + LEARN + MODEL,
            required=("--alpha", "--stiffness"), writes=False),
    Command("success", ("success", "--angle-rule", RULE, *SMALL_GRID, *SHORT, "--out", "out"),
            ("--angle-rule", "--stiffness-rule", "--rule-file") + GRID + LEARN + MODEL + ("--out",)),
    Command("sweep angle", ("sweep", "angle", *SMALL_GRID, *SHORT, "--out", "out"), GRID + LEARN + MODEL + ("--out",),
            required=("--out",)),
    Command("sweep stiffness", ("sweep", "stiffness", *SMALL_GRID, *SHORT, "--out", "out"),
            GRID + LEARN + MODEL + ("--out",), required=("--out",)),
    Command("combine", ("combine", *SMALL_GRID, *SHORT, "--out", "out"), GRID + LEARN + MODEL + ("--out",),
            required=("--out",)),
    Command("calibrate", ("calibrate", "--duration", "1", "--out", "out"), ("--full",) + MODEL + ("--out",)),
    Command("reproduce", ("reproduce", "--skip-calibrate", *SMALL_GRID, *SHORT, "--out", "out"),
            GRID + LEARN + MODEL + ("--out",), required=("--out",)),
    Command("report", ("report", "--out", "rp"), ("--out",), required=("--out",)),
    Command("search combined", ("search", "combined", *SMALL_GRID, *SHORT, "--sample", "10", "--out", "out"),
            ("--sample", "--seed", "--chunk-pairs", "--workers", "--scheduler") + GRID + LEARN + MODEL + ("--out",),
            required=("--out",)),
]
"""``report``'s base reads ``rp``, a copy of a small ``reproduce`` result (made once, see :func:`make_templates`)."""


@dataclass
class Case:
    """One command line to try, with the files to prepare in its working directory first."""

    id: int
    command: str
    argv: list[str]
    what: list[str]
    """Short labels of the mutations, e.g. ``--mass=nan``."""
    setup: list[tuple[str, str]] = field(default_factory=list)
    """(kind, relative path): kind is ``file``, ``dir``, ``rule:<name>``, ``good-rule`` or ``template``."""
    borderline: bool = False


def label(value: str) -> str:
    """A short printable form of a value for labels and command lines."""
    if len(value) > 40:
        return f"{value[:12]!r}…<{len(value)} chars>"
    return repr(value) if (not value or not value.isprintable() or " " in value) else value


def values_for(option: str, cmd: Command) -> list[tuple[str, list[tuple[str, str]]]]:
    """Every invalid value of ``option`` for ``cmd``, each with the setup it needs."""
    if option in REAL_OPTIONS:
        return [(v, []) for v in NUM_BAD + RANGE_BAD.get(option, [])]
    if option in INT_OPTIONS:
        extra = list(RANGE_BAD.get(option, []))
        return [(v, []) for v in INT_BAD + extra]
    if option in CHOICES:
        return [(v, []) for v in CHOICE_BAD]
    if option == "--integrator":
        return [(v, []) for v in INTEGRATOR_BAD]
    if option in ("--angle-rule", "--stiffness-rule"):
        return [(v, []) for v in RULE_BAD]
    if option == "--rule-file":
        out = [(name, [(f"rule:{name}", name)]) for name in RULE_FILES]
        out += [("missing.py", []), ("", []), ("good.py:nosuch", [("good-rule", "good.py")]),
                ("rules.py", [("dir", "rules.py")]), ("afile/x.py", [("file", "afile")]),
                ("x" * 300 + ".py", [])]
        return out
    if option == "--scheduler":
        return [(v, []) for v in SCHEDULER_BAD]
    if option == "--trajectory":
        return [(v, [("file", "afile"), ("dir", "adir")]) for v in TRAJECTORY_BAD]
    if option == "--out":
        if cmd.name == "report":
            return [(v, [("file", "afile"), ("dir", "emptydir")]) for v in REPORT_OUT_BAD]
        return [(v, [("file", "afile")]) for v in OUT_BAD]
    raise KeyError(option)


def structural(cmd: Command) -> list[tuple[list[str], str, list[tuple[str, str]]]]:
    """Whole-command mutations: unknown options, extra arguments, missing values and required options,
    cross-field contradictions and work that would not fit. Each is (argv, label, setup)."""
    base = list(cmd.base)
    has = set(cmd.options)
    out = [(base + ["--bogus", "1"], "unknown option --bogus"),
           (base + ["--alph", "60"], "misspelt option --alph"),
           (base + ["extra-argument"], "extra positional argument"),
           (base + ["--json=yes"], "flag given a value"),
           (base + ["--" + "x" * 5000], "5000-char option name")]
    if "--mass" in has:
        out.append((base + ["--mass"], "--mass without a value"))
    for opt in cmd.required:
        i = base.index(opt)
        out.append((base[:i] + base[i + 2:], f"missing required {opt}"))
    if "--alpha-min" in has:
        out.append((base + ["--alpha-min", "60", "--alpha-max", "30"], "alpha-min > alpha-max"))
        out.append((base + ["--stiffness-min", "50000", "--stiffness-max", "3000"], "stiffness-min > stiffness-max"))
    if "--learn-alpha-min" in has:
        out.append((base + ["--learn-alpha-min", "60", "--learn-alpha-max", "60"], "learn-alpha-min = max"))
        out.append((base + ["--learn-alpha-min", "80", "--learn-alpha-max", "30"], "learn-alpha-min > max"))
    if "--dt" in has:
        out.append((base + ["--dt", "0.01", "--duration", "0.001"], "dt > duration"))
        out.append((base + ["--duration", "10000", "--dt", "1e-5"], "1e9 steps per episode"))
        out.append((base + ["--gravity", "-9.81", "--speed", "0", "--height", "-1"], "unphysical g, vx0, y0"))
    if "--n-alpha" in has:
        work = ["--n-alpha", "1000", "--n-stiffness", "1000", "--duration", "10000", "--dt", "0.001"]
        if "--max-episodes" in has:
            work += ["--max-episodes", "10000"]
        out.append((base + work, "work over the step caps"))
    if cmd.name == "lifetime":
        out.append((base + ["--max-episodes", "10000", "--duration", "10000", "--dt", "0.001"],
                    "one lifetime over 1e9 steps"))
    if cmd.name == "search combined":
        out.append((base + ["--sample", "640000", "--n-alpha", "1000", "--n-stiffness", "1000",
                            "--max-episodes", "100", "--duration", "10"], "search over 1e16 steps"))
        out.append((base + ["--workers", "1000000"], "a million workers"))
        out.append((base + ["--workers", "1024", "--n-alpha", "2"], "1024 workers (512 MiB each) over memory"))
    if cmd.name.startswith("sweep"):
        out.append(([a for a in base if a not in ("angle", "stiffness")], "sweep without PARAMETER"))
        for p in ("speed", "", "ANGLE", "angle,stiffness"):
            out.append((["sweep", p] + base[2:], f"sweep PARAMETER {label(p)}"))
    if cmd.name == "episode":
        out.append((["episodes"] + base[1:], "unknown command 'episodes'"))
    if cmd.name == "search combined":
        out.append((["search", "bogus"] + base[2:], "unknown search 'bogus'"))
        out.append((["search"] + base[2:], "search without a subcommand"))
    setup = [("template", "rp")] if cmd.name == "report" else []
    return [(argv, what, setup) for argv, what in out]


def borderline_pool(cmd: Command) -> list[tuple[list[str], str, list[tuple[str, str]]]]:
    """Inputs that may be valid: exit 0 or a clean exit 2 are both fine, never a traceback or a hang."""
    base, has = list(cmd.base), set(cmd.options)
    pool: list[tuple[list[str], str]] = []
    extremes = {"--mass": ["0.001", "100000"], "--rest-length": ["0.001", "100"], "--gravity": ["0.001", "1000"],
                "--speed": ["0.001", "100"], "--height": ["0.001", "100"], "--dt": ["0.05"],
                "--alpha": ["1e-9", "1e-308", "179.999999"], "--stiffness": ["1e-9", "1e-308", "1e7"],
                "--stiffness-factor": ["1", "1000000"], "--max-episodes": ["1"],
                "--stiffness-min": ["1e-308"], "--alpha-max": ["179.9999"]}
    for opt, vals in extremes.items():
        if opt in has:
            pool += [(base + [opt, v], f"{opt}={v} (extreme, in range)") for v in vals]
    if "--dt" in has:
        pool.append((base + ["--duration", "1e-6", "--dt", "1e-6"], "one step of 1 µs"))
        pool.append((base + ["--integrator", "exact", "--mass", "0.001", "--height", "100"], "exact at extremes"))
    for opt, vals in (("--n-alpha", ["+2", " 2", "002", "2.0", "1e0"]), ("--sample", ["+5", "5.0"]),
                      ("--full", ["0.0", "+0"])):
        if opt in has:
            pool += [(base + [opt, v], f"{opt}={label(v)} (integer spelling)") for v in vals]
    for opt, vals in (("--mass", ["+80", ".8e2", " 80 ", "80.", "8E1"]), ("--alpha", ["+68", "6.8e1"])):
        if opt in has:
            pool += [(base + [opt, v], f"{opt}={label(v)} (number spelling)") for v in vals]
    if "--first-delta" in has:
        pool.append((base + ["--first-delta", "ZERO"], "upper-case choice"))
    if "--integrator" in has:
        pool.append((base + ["--integrator", " euler"], "blank before the integrator"))
    if "--angle-rule" in has:
        for r in ("[Increase, Unfixed, Fixed, 0.67, 0.23]", "increase, unfixed, fixed, 0.67, 0.23",
                  "Increase,\nUnfixed, Fixed, 0.1, 0.1", "Increase, Unfixed, Fixed, 100, 0",
                  "Increase, Unfixed, Fixed, 1e2, 0e0"):
            pool.append((base + ["--angle-rule", r], f"rule {label(r)}"))
        pool.append((base + ["--rule-file", "good.py"], "--rule-file with --angle-rule"))
        pool.append((base + ["--rule-file", "good.txt"], "rule file named .txt"))
        pool.append((base + ["--rule-file", "good.py:"], "rule file with an empty function name"))
    if "--out" in has and cmd.writes and cmd.name != "report":
        pool.append((base + ["--out", ""], "empty --out"))
        pool.append((base + ["--out", "é-out"], "non-ASCII --out"))
        pool.append((base + ["--out", "-out"], "--out starting with a dash"))
    if "--scheduler" in has:
        pool.append((base + ["--scheduler", "nonsense"], "scheduler without scheme or port"))
        pool.append((base + ["--workers", "1", "--scheduler", "tcp://127.0.0.1:1"], "--workers with --scheduler"))
    if cmd.name == "report":
        pool.append((base, "report on a damaged copy"))
    setup = [("good-rule", "good.py"), ("good-rule", "good.txt")]
    if cmd.name == "report":
        setup = [("damaged-template", "rp")]
    return [(argv, what, setup) for argv, what in pool]


def generate(n_bad: int, n_borderline: int, seed: int) -> list[Case]:
    """``n_bad`` invalid command lines (round-robin over the commands, one or two hostile values each,
    no duplicates) and ``n_borderline`` borderline ones, the same for the same seed."""
    rng = random.Random(seed)
    singles: dict[str, list] = {}
    for cmd in COMMANDS:
        items = [(argv, what, setup, None) for argv, what, setup in structural(cmd)]
        for opt in cmd.options:
            for value, setup in values_for(opt, cmd):
                setup = setup + ([("template", "rp")] if cmd.name == "report" and value != "rp" else [])
                items.append((list(cmd.base) + [opt, value], f"{opt}={label(value)}", setup, opt))
        rng.shuffle(items)
        singles[cmd.name] = items
    cases: list[Case] = []
    seen: set[tuple[str, ...]] = set()
    order = [c.name for c in COMMANDS]
    cursor = {c: 0 for c in order}
    by_name = {c.name: c for c in COMMANDS}
    stalled = 0
    while len(cases) < n_bad and stalled < len(order):
        stalled = 0
        for name in order:
            if len(cases) >= n_bad:
                break
            items = singles[name]
            if cursor[name] >= len(items):
                stalled += 1
                continue
            argv, what, setup, opt = items[cursor[name]]
            cursor[name] += 1
            argv, what, setup = list(argv), [what], list(setup)
            if opt is not None and rng.random() < 0.3:  # a second hostile value, for another option
                others = [o for o in by_name[name].options if o != opt]
                if others:
                    opt2 = rng.choice(others)
                    value2, setup2 = rng.choice(values_for(opt2, by_name[name]))
                    argv += [opt2, value2]
                    what.append(f"{opt2}={label(value2)}")
                    setup += [s for s in setup2 if s not in setup]
            key = tuple(argv)
            if key in seen:
                continue
            seen.add(key)
            cases.append(Case(len(cases), name, argv, what, setup))
    pool = [(name, it) for name in order for it in borderline_pool(by_name[name]) if name != "calibrate"]
    rng.shuffle(pool)
    for name, (argv, what, setup) in pool[:n_borderline]:
        cases.append(Case(len(cases), name, argv, [what], setup, borderline=True))
    return cases


# ----------------------------------------------------------------------------- running

@dataclass
class Result:
    """What one subprocess did."""

    rc: int | None
    stdout: str
    stderr: str
    wall: float
    timed_out: bool


def run(cli: str, argv: list[str], cwd: Path, timeout: float) -> Result:
    """Run ``cli argv`` in ``cwd`` in its own session; on timeout kill its whole process group."""
    t0 = time.monotonic()
    p = subprocess.Popen([cli, *argv], cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         stdin=subprocess.DEVNULL, start_new_session=True)
    try:
        out, err = p.communicate(timeout=timeout)
        timed_out = False
    except subprocess.TimeoutExpired:
        kill_group(p, signal.SIGKILL)
        out, err = p.communicate()
        timed_out = True
    return Result(None if timed_out else p.returncode, out.decode(errors="replace"), err.decode(errors="replace"),
                  time.monotonic() - t0, timed_out)


def kill_group(p: subprocess.Popen, sig: int) -> None:
    """Send ``sig`` to the process group that ``p`` leads (it was started with a new session)."""
    try:
        os.killpg(p.pid, sig)
    except ProcessLookupError:
        pass


def snapshot(root: Path) -> dict[str, tuple]:
    """Every file and directory under ``root``: relative path -> (kind, size, mtime_ns)."""
    found = {}
    for d, dirs, files in os.walk(root):
        for n in dirs + files:
            p = Path(d, n)
            try:
                st = p.lstat()
            except OSError:
                continue
            kind = "dir" if p.is_dir() and not p.is_symlink() else "file"
            found[str(p.relative_to(root))] = (kind, 0 if kind == "dir" else st.st_size,
                                               0 if kind == "dir" else st.st_mtime_ns)
    return found


def changes(before: dict, after: dict) -> list[str]:
    """Paths created (+), removed (-) or changed (~) between two snapshots."""
    out = [f"+{p}" for p in after if p not in before]
    out += [f"-{p}" for p in before if p not in after]
    out += [f"~{p}" for p in after if p in before and after[p] != before[p]]
    return sorted(out)


def prepare(case: Case, cwd: Path, templates: dict[str, Path]) -> None:
    """Create the files and directories ``case.setup`` asks for in ``cwd``."""
    for kind, rel in case.setup:
        path = cwd / rel
        if kind == "file":
            path.write_text("not a directory\n")
        elif kind == "dir":
            path.mkdir(exist_ok=True)
        elif kind.startswith("rule:"):
            path.write_text(RULE_FILES[kind[5:]])
        elif kind == "good-rule":
            path.write_text(GOOD_RULE)
        elif kind in ("template", "damaged-template"):
            shutil.copytree(templates[kind], path, symlinks=True)


def shown_argv(argv: list[str], limit: int = 200) -> str:
    """The command line as a shell would take it, long arguments abbreviated, at most ``limit`` chars."""
    parts = [a if len(a) <= 40 else f"{a[:12]}…<{len(a)} chars>" for a in argv]
    text = "slipadapt " + shlex.join(parts)
    return text if len(text) <= limit else text[:limit - 1] + "…"


def classify(res: Result, wrote: list[str], borderline: bool) -> tuple[str, list[str]]:
    """(category, every problem seen) for one bad-input run; see the module docstring."""
    lines = res.stderr.splitlines()
    problems = []
    if res.timed_out:
        problems.append("hang")
    if "Traceback" in res.stderr or "Traceback" in res.stdout:
        problems.append("traceback")
    if res.rc == 0:
        if not borderline:
            problems.append("exit-0")
    elif res.rc is not None and res.rc != 2:
        problems.append("other-exit")
    if res.rc == 2:
        if len(lines) != 1 or not lines[0].strip():
            problems.append("multi-line")
        elif not lines[0].startswith(ERROR_PREFIX):
            problems.append("bad-prefix")
        if wrote:
            problems.append("wrote-files")
        if lines and max(len(ln) for ln in lines) > MAX_LINE:
            problems.append("long-line")
    if not problems:
        return ("ok-0" if res.rc == 0 else "clean"), []
    return problems[0], problems


def try_case(case: Case, cli: str, scratch: Path, templates: dict[str, Path], timeout: float) -> dict:
    """Run one case in a fresh directory under ``scratch`` and return its record."""
    cwd = Path(tempfile.mkdtemp(prefix=f"case{case.id:04d}-", dir=scratch))
    try:
        prepare(case, cwd, templates)
        before = snapshot(cwd)
        res = run(cli, case.argv, cwd, timeout)
        wrote = changes(before, snapshot(cwd))
    finally:
        shutil.rmtree(cwd, ignore_errors=True)
    category, problems = classify(res, wrote, case.borderline)
    lines = res.stderr.splitlines()
    suspect = suspicious(case, lines) if category == "clean" else None
    return {"id": case.id, "command": case.command, "what": case.what, "borderline": case.borderline,
            "argv": shown_argv(case.argv), "rc": res.rc, "wall_s": round(res.wall, 2), "category": category,
            "problems": problems, "stderr_lines": len(lines),
            "error_line_length": len(lines[0]) if len(lines) == 1 else max(map(len, lines), default=0),
            "stderr_tail": res.stderr[-600:], "wrote": wrote[:20], "suspect": suspect}


WORK_WORDS = ("work", "workers", "steps", "memory", "search over")


def suspicious(case: Case, lines: list[str]) -> str | None:
    """A reason to doubt a clean error line: it blames memory for an input that asks for no large work."""
    text = " ".join(lines).lower()
    if "out of memory" in text and not any(w in " ".join(case.what) for w in WORK_WORDS):
        return "says 'out of memory' for an input that asks for no large work"
    return None


def make_templates(cli: str, root: Path) -> dict[str, Path]:
    """A small ``reproduce`` result for ``report`` cases, and a damaged copy of it (one parquet truncated)."""
    root.mkdir(parents=True, exist_ok=True)
    good = root / "reproduce"
    if not (good / "report.md").exists():
        shutil.rmtree(good, ignore_errors=True)
        res = run(cli, ["reproduce", "--skip-calibrate", *SMALL_GRID, *SHORT, "--out", str(good)], root, 600)
        if res.rc != 0:
            raise SystemExit(f"could not make the reproduce template: {res.stderr[-2000:]}")
    damaged = root / "reproduce-damaged"
    shutil.rmtree(damaged, ignore_errors=True)
    shutil.copytree(good, damaged)
    victims = sorted(damaged.rglob("*.parquet"))
    if victims:
        data = victims[0].read_bytes()
        victims[0].write_bytes(data[: len(data) // 2])
    return {"template": good, "damaged-template": damaged}


def bad_inputs(cli: str, out: Path, n_bad: int, n_borderline: int, seed: int, jobs: int, timeout: float) -> dict:
    """Part 1: generate the cases, run them ``jobs`` at a time, count the categories."""
    cases = generate(n_bad, n_borderline, seed)
    scratch = out / "scratch"
    scratch.mkdir(parents=True, exist_ok=True)
    templates = make_templates(cli, out / "templates")
    t0 = time.monotonic()
    records = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=jobs) as pool:
        futures = [pool.submit(try_case, c, cli, scratch, templates, timeout) for c in cases]
        for i, fut in enumerate(concurrent.futures.as_completed(futures), 1):
            records.append(fut.result())
            if i % 50 == 0 or i == len(cases):
                print(f"  bad inputs: {i}/{len(cases)} done, {time.monotonic() - t0:.0f} s", flush=True)
    records.sort(key=lambda r: r["id"])
    summary = {}
    for part, keep in (("bad", False), ("borderline", True)):
        rs = [r for r in records if r["borderline"] == keep]
        counts: dict[str, int] = {}
        per_command: dict[str, dict[str, int]] = {}
        for r in rs:
            counts[r["category"]] = counts.get(r["category"], 0) + 1
            per_command.setdefault(r["command"], {}).setdefault(r["category"], 0)
            per_command[r["command"]][r["category"]] += 1
        summary[part] = {"tried": len(rs), "counts": dict(sorted(counts.items())), "per_command": per_command,
                         "max_error_line_length": max((r["error_line_length"] for r in rs if r["rc"] == 2),
                                                      default=0),
                         "failures": [r for r in rs if r["category"] not in ("clean", "ok-0")],
                         "clean_but_suspect": [r for r in rs if r.get("suspect")]}
    summary["cases"] = [{"id": r["id"], "command": r["command"], "what": r["what"], "borderline": r["borderline"],
                         "category": r["category"], "rc": r["rc"], "wall_s": r["wall_s"],
                         "stderr_first_line": (r["stderr_tail"].strip().splitlines() or [""])[0][:200]}
                        for r in records]
    summary["slowest"] = sorted(({"argv": r["argv"], "wall_s": r["wall_s"], "category": r["category"]}
                                 for r in records), key=lambda r: -r["wall_s"])[:10]
    summary["wall_s"] = round(time.monotonic() - t0, 1)
    summary["cpu_s_per_case"] = round(sum(r["wall_s"] for r in records) / max(len(records), 1), 2)
    shutil.rmtree(scratch, ignore_errors=True)
    return summary


# ----------------------------------------------------------------------------- kills

SWEEP_ARGS = ["sweep", "stiffness", "--n-alpha", "8", "--n-stiffness", "8"]
SEARCH_ARGS = ["search", "combined", "--n-alpha", "4", "--n-stiffness", "4", "--sample", "4000", "--chunk-pairs", "100"]
TARGETS = {"sweep": (SWEEP_ARGS, "starts.parquet", ("rule_index", "start_index")),
           "search": (SEARCH_ARGS, "pairs.parquet", ("pair",))}
SWEEP_COLUMNS = ("rule_index", "start_index", "success", "end", "episodes", "alpha", "stiffness")
SEARCH_COLUMNS = ("pair", "successes")


def read_rows(path: Path, key: tuple[str, ...], columns: tuple[str, ...]) -> list[tuple]:
    """The rows of a parquet file as (key tuple, value tuple) pairs, in file order."""
    table = pq.read_table(path)
    cols = [c for c in columns if c in table.column_names]
    data = {c: table.column(c).to_pylist() for c in cols}
    values = [c for c in cols if c not in key]
    return [(tuple(data[k][i] for k in key), tuple(data[v][i] for v in values)) for i in range(table.num_rows)]


def compare_rows(ref: list[tuple], got: list[tuple]) -> dict:
    """Rows lost, duplicated (occurrences beyond the first), changed (first occurrence differs) and extra."""
    want = dict(ref)
    have: dict = {}
    duplicated = 0
    for k, v in got:
        if k in have:
            duplicated += 1
        else:
            have[k] = v
    lost = sum(1 for k in want if k not in have)
    extra = sum(1 for k in have if k not in want)
    changed = sum(1 for k, v in have.items() if k in want and want[k] != v)
    return {"reference_rows": len(ref), "rows": len(got), "lost": lost, "duplicated": duplicated,
            "changed": changed, "extra": extra}


def kills(cli: str, out: Path, n_kills: int, seed: int) -> dict:
    """Part 2: uninterrupted references, then groups of 3–4 kills per work directory and a final resume."""
    rng = random.Random(seed + 1)
    root = out / "kills"
    shutil.rmtree(root, ignore_errors=True)
    root.mkdir(parents=True)
    columns = {"sweep": SWEEP_COLUMNS, "search": SEARCH_COLUMNS}
    refs = {}
    for name, (args, table, key) in TARGETS.items():
        res = run(cli, [*args, "--out", str(root / f"ref-{name}")], root, 600)
        if res.rc != 0:
            return {"error": f"reference {name} failed (exit {res.rc}): {res.stderr[-1000:]}"}
        refs[name] = {"wall_s": res.wall, "rows": read_rows(root / f"ref-{name}" / table, key, columns[name])}
    want = {"sweep": (n_kills + 1) // 2, "search": n_kills // 2}
    signal_no = 0  # advanced per kill that lands, so SIGKILL and SIGINT alternate
    groups = []
    for name, target in want.items():
        args, table, key = TARGETS[name]
        landed = tries = 0
        while landed < target and tries < 4 * target + 4:
            work = root / f"work-{len(groups):02d}-{name}"
            argv = [*args, "--out", str(work)]
            per_dir = min(target - landed, rng.choice((3, 4)))
            attempts: list[dict] = []
            while sum(a["landed"] for a in attempts) < per_dir:
                sig = signal.SIGKILL if signal_no % 2 == 0 else signal.SIGINT
                delay = rng.uniform(0.3, max(0.31, refs[name]["wall_s"]))
                finished_before = (work / table).exists()
                attempt = kill_once(cli, argv, root, sig, delay)
                attempt["result_existed_before"] = finished_before
                attempts.append(attempt)
                tries += 1
                if not attempt["landed"]:
                    break  # it ran to the end before the signal: this work dir is complete
                signal_no += 1
            landed += sum(a["landed"] for a in attempts)
            groups.append(finish_work_dir(cli, root, name, work, argv, attempts, refs[name]["rows"]))
            g = groups[-1]
            print(f"  kills: work dir {len(groups)} ({name}, {sum(a['landed'] for a in attempts)} kills landed of "
                  f"{len(attempts)} tries) final exit {g['final_rc']}, rows {g['rows']}", flush=True)
    return summarize_kills(groups, refs)


def finish_work_dir(cli: str, root: Path, name: str, work: Path, argv: list[str], attempts: list[dict],
                    ref_rows: list[tuple]) -> dict:
    """Run ``argv`` to completion in ``work`` and compare its result with the reference rows."""
    _, table, key = TARGETS[name]
    columns = SWEEP_COLUMNS if name == "sweep" else SEARCH_COLUMNS
    final = run(cli, argv, root, 600)
    record = {"target": name, "work_dir": str(work), "attempts": attempts, "final_rc": final.rc,
              "final_stderr_tail": final.stderr[-600:], "final_wall_s": round(final.wall, 2)}
    result = work / table
    if final.rc == 0 and result.exists():
        try:
            record["rows"] = compare_rows(ref_rows, read_rows(result, key, columns))
        except Exception as e:  # a damaged result file is a finding, not a crash of the campaign
            record["rows"] = {"error": f"{type(e).__name__}: {e}"}
    else:
        record["rows"] = {"error": "no finished result"}
    left_over = sorted(str(p.relative_to(work)) for p in work.rglob("*")
                       if p.is_file() and (".tmp" in p.name or p.name.startswith(".")))
    record["left_over_files"] = left_over[:20]
    return record


def kill_once(cli: str, argv: list[str], cwd: Path, sig: int, delay: float) -> dict:
    """Start ``argv``, send ``sig`` to its process group after ``delay`` s, and report how it ended."""
    t0 = time.monotonic()
    p = subprocess.Popen([cli, *argv], cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         stdin=subprocess.DEVNULL, start_new_session=True)
    try:
        p.wait(timeout=delay)
        landed = False  # it ended by itself before the signal
    except subprocess.TimeoutExpired:
        kill_group(p, sig)
        landed = True
    try:
        out, err = p.communicate(timeout=60)
        hung = False
    except subprocess.TimeoutExpired:
        kill_group(p, signal.SIGKILL)
        out, err = p.communicate()
        hung = True
    err = err.decode(errors="replace")
    lines = err.splitlines()
    rec = {"signal": signal.Signals(sig).name, "delay_s": round(delay, 2), "landed": landed,
           "rc": p.returncode, "hung_after_signal": hung, "wall_s": round(time.monotonic() - t0, 2),
           "stderr_lines": len(lines), "stderr_tail": err[-400:]}
    if landed and sig == signal.SIGINT:
        text = [ln for ln in lines if ln.strip()]
        fine = p.returncode == 130 and "Traceback" not in err and not hung
        rec["sigint_ok"] = fine and len(lines) == 1 and bool(lines[0].strip())  # strictly one line
        rec["sigint_one_message"] = fine and len(text) == 1  # one non-empty line, blank lines aside
    return rec


def summarize_kills(groups: list[dict], refs: dict) -> dict:
    """Totals over all work directories."""
    attempts = [a for g in groups for a in g["attempts"]]
    totals = {k: 0 for k in ("lost", "duplicated", "changed", "extra")}
    errors = 0
    for g in groups:
        if "error" in g["rows"]:
            errors += 1
        else:
            for k in totals:
                totals[k] += g["rows"][k]
    sigint = [a for a in attempts if a["signal"] == "SIGINT" and a["landed"]]
    return {
        "reference_wall_s": {k: round(v["wall_s"], 2) for k, v in refs.items()},
        "attempts": len(attempts),
        "kills": sum(a["landed"] for a in attempts),
        "attempts_that_finished_first": sum(not a["landed"] for a in attempts),
        "by_signal": {s: sum(1 for a in attempts if a["signal"] == s and a["landed"]) for s in ("SIGKILL", "SIGINT")},
        "work_dirs": len(groups),
        "work_dirs_with_2_or_more_kills": sum(sum(a["landed"] for a in g["attempts"]) >= 2 for g in groups),
        "final_resume_failed": sum(1 for g in groups if g["final_rc"] != 0),
        "work_dirs_without_comparable_result": errors,
        "rows": totals,
        "sigint_landed": len(sigint),
        "sigint_ok": sum(a.get("sigint_ok", False) for a in sigint),
        "sigint_one_message": sum(a.get("sigint_one_message", False) for a in sigint),
        "sigint_stderr_examples": sorted({a["stderr_tail"] for a in sigint})[:5],
        "sigint_exit_codes": sorted({a["rc"] for a in sigint}, key=str),
        "unexpected_exits": [a for a in attempts if not a["landed"] and a["rc"] != 0],
        "hung_after_signal": sum(a["hung_after_signal"] for a in attempts),
        "groups": groups,
    }


# ----------------------------------------------------------------------------- races

RACE_ARGS = ["sweep", "angle", "--n-alpha", "2", "--n-stiffness", "2"]
RACE_SETTINGS = ("50", "100")


def parquet_max_episodes(path: Path):
    """interpretation.max_episodes from a parquet file's ``b"slipadapt"`` schema metadata (None if absent)."""
    if not path.exists():
        return None
    try:
        md = pq.read_schema(path).metadata or {}
        return json.loads(md[b"slipadapt"])["interpretation"]["max_episodes"]
    except Exception as e:
        return f"unreadable: {type(e).__name__}"


def json_get(path: Path, *keys):
    """A nested key of a JSON file (None if the file or key is absent)."""
    try:
        value = json.loads(path.read_text())
        for k in keys:
            value = value[k]
        return value
    except FileNotFoundError:
        return None
    except (KeyError, TypeError):
        return None
    except Exception as e:
        return f"unreadable: {type(e).__name__}"


def hashes(root: Path) -> dict[str, str]:
    """sha256 of every file under ``root``."""
    return {str(p.relative_to(root)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(root.rglob("*")) if p.is_file()}


def stored_state(d: Path) -> dict:
    """Every place the stored max_episodes and settings hash show up in a sweep directory."""
    chunk_settings = set()
    for c in sorted((d / "chunks").glob("chunk-*.parquet")):
        try:
            chunk_settings.add(json.loads((pq.read_schema(c).metadata or {})[b"slipadapt"])["settings_sha256"])
        except Exception as e:
            chunk_settings.add(f"unreadable: {type(e).__name__}")
    return {"manifest": json_get(d / "chunks" / "manifest.json", "interpretation", "max_episodes"),
            "sweep_json": json_get(d / "sweep.json", "interpretation", "max_episodes"),
            "rule_sets": parquet_max_episodes(d / "rule_sets.parquet"),
            "starts": parquet_max_episodes(d / "starts.parquet"),
            "settings_sha256": json_get(d / "sweep.json", "metadata", "settings_sha256"),
            "chunk_settings": sorted(chunk_settings)}


def races(cli: str, out: Path, n_races: int, seed: int) -> dict:
    """Part 3: two runs with different --max-episodes started together on one --out, ``n_races`` times."""
    rng = random.Random(seed + 2)
    root = out / "races"
    shutil.rmtree(root, ignore_errors=True)
    root.mkdir(parents=True)
    refs = {}
    for m in RACE_SETTINGS:
        res = run(cli, [*RACE_ARGS, "--max-episodes", m, "--out", str(root / f"ref-{m}")], root, 600)
        if res.rc != 0:
            return {"error": f"reference --max-episodes {m} failed: {res.stderr[-1000:]}"}
        refs[m] = read_rows(root / f"ref-{m}" / "starts.parquet", ("rule_index", "start_index"), SWEEP_COLUMNS)
    tries = []
    for i in range(n_races):
        d = root / f"try-{i:03d}"
        order = list(RACE_SETTINGS)
        rng.shuffle(order)
        stagger = rng.choice((0.0, 0.0, 0.05, 0.2, 0.5))
        argvs = {m: [cli, *RACE_ARGS, "--max-episodes", m, "--out", str(d)] for m in order}
        procs = {}
        for m in order:
            procs[m] = subprocess.Popen(argvs[m], cwd=root, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                        stdin=subprocess.DEVNULL, start_new_session=True)
            if stagger:
                time.sleep(stagger)
        ended = {}
        for m, p in procs.items():
            try:
                _, err = p.communicate(timeout=300)
            except subprocess.TimeoutExpired:
                kill_group(p, signal.SIGKILL)
                _, err = p.communicate()
            ended[m] = {"rc": p.returncode, "stderr_tail": err.decode(errors="replace")[-400:]}
        state = stored_state(d)
        places = [state[k] for k in ("manifest", "sweep_json", "rule_sets", "starts")]
        agree = (all(v is not None for v in places) and len({json.dumps(v) for v in places}) == 1
                 and state["chunk_settings"] == [state["settings_sha256"]])
        stored = str(state["sweep_json"]) if state["sweep_json"] is not None else None
        rec = {"try": i, "first": order[0], "stagger_s": stagger,
               "rc": {m: ended[m]["rc"] for m in RACE_SETTINGS}, "stderr": {m: ended[m]["stderr_tail"] for m in order},
               "both_zero": all(ended[m]["rc"] == 0 for m in RACE_SETTINGS), "stored": state, "agree": agree}
        if stored in refs:
            try:
                rec["rows_vs_reference"] = compare_rows(refs[stored], read_rows(
                    d / "starts.parquet", ("rule_index", "start_index"), SWEEP_COLUMNS))
            except Exception as e:
                rec["rows_vs_reference"] = {"error": f"{type(e).__name__}: {e}"}
            rec["winner_rc"] = ended[stored]["rc"]
            before = hashes(d)
            again = run(cli, argvs[stored][1:], root, 300)
            after = hashes(d)
            rec["rerun_rc"] = again.rc
            rec["rerun_changed"] = sorted(set(before.items()) ^ set(after.items()))[:20]
            rec["rerun_stderr_tail"] = again.stderr[-400:]
        tries.append(rec)
        print(f"  races: try {i + 1}/{n_races} exits {rec['rc']} stored {stored} agree {agree}", flush=True)
    return summarize_races(tries)


def summarize_races(tries: list[dict]) -> dict:
    """Totals over all race tries."""
    def rows_ok(t):
        r = t.get("rows_vs_reference") or {}
        return "error" not in r and r and not any(r[k] for k in ("lost", "duplicated", "changed", "extra"))
    return {
        "tries": len(tries),
        "both_exit_0": sum(t["both_zero"] for t in tries),
        "exit_code_pairs": _count(f"{t['rc'][RACE_SETTINGS[0]]},{t['rc'][RACE_SETTINGS[1]]}" for t in tries),
        "stored_agree": sum(t["agree"] for t in tries),
        "no_stored_result": sum(t["stored"]["sweep_json"] is None for t in tries),
        "rows_match_reference_of_stored_setting": sum(bool(rows_ok(t)) for t in tries),
        "stored_setting_from_failed_run": sum(1 for t in tries if t.get("winner_rc") not in (None, 0)),
        "rerun_exit_0": sum(t.get("rerun_rc") == 0 for t in tries),
        "rerun_changed_files": sum(bool(t.get("rerun_changed")) for t in tries),
        "tries_detail": tries,
    }


def _count(items) -> dict[str, int]:
    out: dict[str, int] = {}
    for x in items:
        out[x] = out.get(x, 0) + 1
    return dict(sorted(out.items()))


# ----------------------------------------------------------------------------- report

def machine() -> dict:
    """Processor, cores, OS, Python, the date and the repository state (read only)."""
    model = platform.processor()
    try:
        for line in subprocess.run(["lscpu"], capture_output=True, text=True, timeout=10).stdout.splitlines():
            if line.startswith("Model name:"):
                model = line.split(":", 1)[1].strip()
    except (OSError, subprocess.SubprocessError):
        pass
    info = {"cpu": model, "processor": platform.processor(), "cores": os.cpu_count(), "platform": platform.platform(),
            "python": sys.version.split()[0], "date_utc": datetime.datetime.now(datetime.timezone.utc).isoformat(
                timespec="seconds")}
    try:
        info["git_head"] = subprocess.run(["git", "-C", str(REPO), "rev-parse", "HEAD"], capture_output=True,
                                          text=True, timeout=10).stdout.strip()
        status = subprocess.run(["git", "-C", str(REPO), "status", "--porcelain"], capture_output=True, text=True,
                                timeout=30).stdout.splitlines()
        info["git_uncommitted_paths"] = len(status)
    except (OSError, subprocess.SubprocessError):
        pass
    return info


def print_summary(report: dict) -> None:
    """The summary table."""
    print("\n== robustness campaign ==", report["machine"]["cpu"], f"{report['machine']['cores']} cores",
          report["machine"]["date_utc"])
    bad = report.get("bad_inputs")
    if bad:
        for part in ("bad", "borderline"):
            s = bad[part]
            print(f"\n{part} inputs: {s['tried']} tried (max error line {s['max_error_line_length']} chars)")
            for cat, n in s["counts"].items():
                print(f"  {cat:<12} {n:>5}")
            if s["clean_but_suspect"]:
                print(f"  (of the clean ones, {len(s['clean_but_suspect'])} have a doubtful message, e.g. "
                      f"{s['clean_but_suspect'][0]['argv'][:120]} -> "
                      f"{s['clean_but_suspect'][0]['stderr_tail'].strip()[:100]})")
            for f in s["failures"][:5]:
                print(f"    e.g. [{f['category']}] {f['argv'][:150]}")
                tail = f["stderr_tail"].strip().splitlines()
                if tail:
                    print(f"         -> {tail[-1][:150]}")
        print(f"  ({bad['wall_s']} s, {bad['cpu_s_per_case']} s per case)")
    k = report.get("kills")
    if k:
        if "error" in k:
            print("\nkills:", k["error"])
        else:
            print(f"\nkills: {k['kills']} landed {k['by_signal']} ({k['attempts']} attempts; "
                  f"{k['attempts_that_finished_first']} finished before the signal) in {k['work_dirs']} work dirs "
                  f"({k['work_dirs_with_2_or_more_kills']} with 2 or more); "
                  f"final resume failed {k['final_resume_failed']}; rows {k['rows']}; "
                  f"no comparable result {k['work_dirs_without_comparable_result']}; SIGINT exit 130 + exactly one "
                  f"stderr line {k['sigint_ok']}/{k['sigint_landed']}, one non-blank line "
                  f"{k['sigint_one_message']}/{k['sigint_landed']} (exit codes {k['sigint_exit_codes']}, stderr "
                  f"{k['sigint_stderr_examples'][:2]}); hung after signal "
                  f"{k['hung_after_signal']}; unexpected exits {len(k['unexpected_exits'])}")
    r = report.get("races")
    if r:
        if "error" in r:
            print("\nraces:", r["error"])
        else:
            print(f"\nraces: {r['tries']} tries; both exit 0: {r['both_exit_0']}; exit pairs (50,100) "
                  f"{r['exit_code_pairs']}; stored settings agree {r['stored_agree']}/{r['tries']}; rows match "
                  f"the stored setting's reference {r['rows_match_reference_of_stored_setting']}; "
                  f"rerun exit 0 {r['rerun_exit_0']}, rerun changed files {r['rerun_changed_files']}")
    print(f"\ntotal {report['wall_s']} s; details in {report['out']}/campaign.json")


def find_cli(given: str | None) -> str:
    """The venv's ``slipadapt`` console script."""
    for c in ([given] if given else []) + [str(REPO / ".venv" / "bin" / "slipadapt"),
                                           str(Path(sys.executable).parent / "slipadapt"), shutil.which("slipadapt")]:
        if c and Path(c).exists():
            return c
    raise SystemExit("cannot find the slipadapt console script; pass --slipadapt PATH")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", type=Path, required=True, help="directory for campaign.json and the work dirs")
    ap.add_argument("--bad", type=int, default=900, help="bad command lines to try (default 900)")
    ap.add_argument("--borderline", type=int, default=None, help="borderline ones (default bad / 10)")
    ap.add_argument("--kills", type=int, default=20, help="kills of running sweeps/searches (default 20)")
    ap.add_argument("--races", type=int, default=30, help="race tries (default 30)")
    ap.add_argument("--jobs", type=int, default=2, help="bad inputs run at a time (default 2)")
    ap.add_argument("--seed", type=int, default=0, help="seed of the generator, delays and orders (default 0)")
    ap.add_argument("--timeout", type=float, default=60.0, help="seconds before a bad input counts as a hang")
    ap.add_argument("--slipadapt", help="the console script (default: the repository's .venv)")
    ap.add_argument("--keep", action="store_true", help="keep the kill and race work dirs")
    args = ap.parse_args(argv)
    borderline = args.bad // 10 if args.borderline is None else args.borderline
    cli = find_cli(args.slipadapt)
    out = args.out.resolve()
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.monotonic()
    report = {"out": str(out), "cli": cli, "machine": machine(),
              "settings": {"bad": args.bad, "borderline": borderline, "kills": args.kills, "races": args.races,
                           "jobs": args.jobs, "seed": args.seed, "timeout_s": args.timeout},
              "definition_of_clean": ("exit 2, exactly one non-empty stderr line starting 'slipadapt: error:' of at "
                                      f"most {MAX_LINE} chars, no 'Traceback', nothing created/changed/removed "
                                      "in the case's working directory")}
    phases = {}
    if args.bad or borderline:
        print(f"bad inputs: {args.bad} + {borderline} borderline, {args.jobs} at a time", flush=True)
        t = time.monotonic()
        report["bad_inputs"] = bad_inputs(cli, out, args.bad, borderline, args.seed, args.jobs, args.timeout)
        phases["bad_inputs"] = round(time.monotonic() - t, 1)
    if args.kills:
        print(f"kills: {args.kills}", flush=True)
        t = time.monotonic()
        report["kills"] = kills(cli, out, args.kills, args.seed)
        phases["kills"] = round(time.monotonic() - t, 1)
    if args.races:
        print(f"races: {args.races}", flush=True)
        t = time.monotonic()
        report["races"] = races(cli, out, args.races, args.seed)
        phases["races"] = round(time.monotonic() - t, 1)
    report["phase_wall_s"] = phases
    report["wall_s"] = round(time.monotonic() - t0, 1)
    if not args.keep:
        for d in ("kills", "races"):
            shutil.rmtree(out / d, ignore_errors=True)
    (out / "campaign.json").write_text(json.dumps(report, indent=1, ensure_ascii=False, default=str) + "\n")
    print_summary(report)
    return 0


if __name__ == "__main__":
    sys.exit(main())
