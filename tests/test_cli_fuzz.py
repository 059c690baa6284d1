"""Hostile command lines for every command: exit 0 or 2, and on 2 one line on stderr and nothing written.

Hypothesis drives :func:`slipadapt.cli.main` (the ``slipadapt`` console script) in
process, with a random subset of each command's options set to mostly hostile
values (huge, tiny, negative, zero, nan, inf, non-numeric text, other scripts'
digits, very long strings, bad rule sets, bad paths), on a 2 × 2 grid with short
lifetimes so that the valid cases finish quickly. A few true subprocess runs of
the installed script check representative cases end to end.
"""

from __future__ import annotations

import contextlib
import io
import os
import subprocess
import tempfile
import time
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_cli import SCRIPT

from slipadapt.cli import main

TOP = "Increase, Unfixed, Fixed, 0.67, 0.23"
LONG = "9" * 5000

ALWAYS_BAD = ["nan", "-nan", "inf", "-inf", "1e308", "-1e308", "1e400", "abc", "", " ", "١٢", "１２", "1_000",
              "0x10", LONG, "1" + "0" * 400, "5\n5"]
"""Invalid for every numeric option."""
HOSTILE = ALWAYS_BAD + ["0", "-0", "-1", "-9.81", "1e-308", "1e-9", "100000000", "1e9", "2e5", "4294967296",
                        "-4294967296", "0.5", "1e-6"]
"""Mostly invalid values; a few lie inside some options' ranges."""


def numbers(*benign: str):
    """Values for a numeric option: a hostile one, or (less often) one of ``benign``, which keep a valid
    run quick."""
    hostile = st.sampled_from(HOSTILE)
    return st.one_of(hostile, hostile, st.sampled_from(benign)) if benign else hostile


RULES = st.sampled_from([TOP, "Increase, Fixed, Fixed, 0.89, 1.00", "Increase, Unfixed, Fixed, 1e308, 0.23",
                         "Increase, Unfixed, Fixed, ٠٫٦٧, 0.23", "Increase, Unfixed, Fixed, 0.67, nan",
                         "Increase, Unfixed, Fixed, -0.1, 0.23", "Increase, Unfixed", "Sideways, Fixed, Fixed, 1, 1",
                         "x" * 100_000, "Increase, Unfixed, Fixed, 0.67, " + LONG, "Increase, Fixed, Fixed, 1_0, 1",
                         "", "\n", "Increase,\nUnfixed, Fixed, 0.1, 0.1", "Increase, Fixed, Fixed, 100, 100.5"])
TEXT = st.one_of(st.sampled_from(["", "x" * 100_000, "\x00", "\n\n", "é", "١٢", "--json", "-h"]),
                 st.text(max_size=30))


def choices(*valid: str):
    return st.one_of(st.sampled_from(list(valid)), TEXT)


MODEL = {"--mass": numbers("80", "1e-3", "1e5"), "--rest-length": numbers("1", "0.9"),
         "--gravity": numbers("9.81", "1.62", "1000"), "--dt": numbers("0.001", "0.002", "0.05"),
         "--duration": numbers("1", "2", "0.01"), "--speed": numbers("5", "0.001", "100"),
         "--height": numbers("1", "0.8", "100")}
GRID = {"--alpha-min": numbers("20", "30", "90"), "--alpha-max": numbers("60", "90", "179"),
        "--n-alpha": numbers("1", "2", "3"), "--stiffness-min": numbers("2000", "1e7"),
        "--stiffness-max": numbers("60000", "1e7"), "--n-stiffness": numbers("1", "2", "3")}
INTERPRETATION = {"--max-episodes": numbers("1", "3"), "--stiffness-factor": numbers("1e4", "1", "1e6"),
                  "--learn-alpha-min": numbers("10", "20"), "--learn-alpha-max": numbers("90", "120"),
                  "--angle-unit": choices("degrees", "radians"), "--distance": choices("body_x", "nominal"),
                  "--zero-delta": choices("hold", "better"), "--success": choices("first_stable", "final_stable")}
INTEGRATOR = {"--integrator": choices("euler", "exact")}
LEARNER = {"--angle-rule": RULES, "--stiffness-rule": RULES,
           "--rule-file": st.sampled_from(["nope.py", "nope.txt", "x" * 100_000 + ".py", "a\x00b.py", ""])}
SMALL = ["--n-alpha", "2", "--n-stiffness", "2", "--max-episodes", "3"]
"""A 2 × 2 grid and 3 episodes per lifetime, before the fuzzed options (a later option wins)."""


def paths(name: str):
    """A path option's values: inside the temporary directory, including names no file system takes."""
    return st.sampled_from([name, "x" * 300, "a\x00b", "sub/" + name, "é" + name, "\udcff" + name, ""])


COMMANDS = {
    "episode": (["episode", "--alpha", "68", "--stiffness", "20000", "--duration", "1"],
                {"--alpha": numbers("68", "1", "179"), "--stiffness": numbers("20000", "1e7", "1"),
                 "--trajectory": paths("t.csv") | st.just("t.parquet") | st.just("t.txt"), **MODEL, **INTEGRATOR}),
    "baseline": (["baseline", "--n-alpha", "2", "--n-stiffness", "2", "--out", "out"],
                 {**GRID, **MODEL, **INTEGRATOR, "--out": paths("out")}),
    "lifetime": (["lifetime", "--alpha", "30", "--stiffness", "20000", "--max-episodes", "5"],
                 {"--alpha": numbers("30", "68"), "--stiffness": numbers("20000"), **LEARNER, **INTERPRETATION,
                  **MODEL, **INTEGRATOR}),
    "success": (["success", "--angle-rule", TOP, *SMALL, "--out", "out"],
                {**LEARNER, **GRID, **INTERPRETATION, **MODEL, **INTEGRATOR, "--out": paths("out")}),
    "sweep angle": (["sweep", "angle", "--out", "out", *SMALL],
                    {**GRID, **INTERPRETATION, **MODEL, **INTEGRATOR, "--out": paths("out")}),
    "sweep stiffness": (["sweep", "stiffness", "--out", "out", *SMALL],
                        {**GRID, **INTERPRETATION, **MODEL, **INTEGRATOR, "--out": paths("out")}),
    "combine": (["combine", "--out", "out", *SMALL],
                {**GRID, **INTERPRETATION, **MODEL, **INTEGRATOR, "--out": paths("out")}),
    "calibrate": (["calibrate", "--out", "out"],
                  {"--full": numbers("0", "1"), **MODEL, **INTEGRATOR, "--out": paths("out")}),
    "reproduce": (["reproduce", "--out", "out", "--skip-calibrate", *SMALL],
                  {**GRID, **INTERPRETATION, **MODEL, **INTEGRATOR, "--out": paths("out")}),
    "report": (["report", "--out", "out"], {"--out": paths("out")}),
    "explore": (["explore", "--out", "out"], {"--lifetimes": numbers("10", "0", "100"),
                                              "--search-maps": numbers("100", "0", "1000"), "--out": paths("out")}),
    "search combined": (["search", "combined", "--out", "out", "--sample", "20", *SMALL],
                        {"--sample": numbers("1", "20"), "--seed": numbers("0", "3", "4294967295"),
                         "--chunk-pairs": numbers("1", "7", "640000"),
                         "--workers": st.sampled_from(ALWAYS_BAD + ["0", "-1", "100000000", "1.5"]),
                         "--scheduler": st.sampled_from(["nonsense", "tcp://", "tcp://h:0", "tcp://h:99999",
                                                         "http://h:1", "x" * 100_000, "tcp://١:1", ""]),
                         **GRID, **INTERPRETATION, **MODEL, **INTEGRATOR, "--out": paths("out")}),
    "robustness": (["robustness", "--out", "out", "--conditions", "paper", "--readings", "default",
                    "--n-alpha", "2", "--n-stiffness", "2"],
                   {"--conditions": st.sampled_from(["paper", "paper,exact", "euler-0.5ms", "nope", "", ",",
                                                     "paper,paper", "height-1cm", "sense-1m,paper", "x" * 100_000,
                                                     "paper,١"]) | TEXT,
                    "--readings": st.sampled_from(["default", "literal", "default,literal", "both", "",
                                                   "literal,literal"]) | TEXT,
                    **GRID, "--out": paths("out")}),
    "returnmap": (["returnmap", "--alpha", "68", "--stiffness", "20000", "--samples", "50"],
                  {"--alpha": numbers("68", "30", "89"), "--stiffness": numbers("20000", "1e7", "1"),
                   "--samples": numbers("50", "2"), "--energy": numbers("1784.8", "500", "1e9"),
                   "--integrator": choices("exact", "euler"), **MODEL,
                   "--out": paths("m.png") | st.just("m.txt") | st.just("m.svg")}),
    "gaits": (["gaits", "--out", "out", "--n-alpha", "2", "--n-stiffness", "2", "--samples", "10", "--no-overlay"],
              {**GRID, "--samples": numbers("10", "2"), "--energy": numbers("1784.8", "500", "1e9"), **MODEL,
               "--out": paths("out")}),
    "viability": (["viability", "--stiffness", "20000", "--out", "out", "--states", "10", "--actions", "10"],
                  {"--stiffness": numbers("20000", "1e7"), "--states": numbers("10", "2"),
                   "--actions": numbers("10", "2"), "--alpha-min": numbers("20", "1"),
                   "--alpha-max": numbers("90", "179"), "--energy": numbers("1784.8", "500"), **MODEL,
                   "--out": paths("out")}),
    "animate": (["animate", "--alpha", "68", "--stiffness", "20000", "--duration", "0.5", "--max-episodes", "3",
                 "--out", "v.gif", "--fps", "5"],
                {"--alpha": numbers("68", "30"), "--stiffness": numbers("20000"), "--fps": numbers("5", "1", "120"),
                 "--playback-speed": numbers("1", "1000"), **LEARNER, **MODEL, **INTEGRATOR,
                 "--out": paths("v.gif") | st.just("v.mp4") | st.just("v.avi")}),
}
HEAVY = {"calibrate"}
"""Commands whose valid runs take a minute (calibrate has no grid options): the default run always
gives them one invalid value; the slow run does not."""
AT_LENGTH = {"reproduce": 50}
"""Examples of the slow run for commands that get fewer than 150: each valid `reproduce` is a whole small
study, and its options are those of `sweep` and `search combined`, which get 150 each."""


@st.composite
def command_lines(draw, command: str, force_bad: bool = False):
    """(argv, whether a value from ALWAYS_BAD was given) for ``command``."""
    base, options = COMMANDS[command]
    chosen = draw(st.lists(st.sampled_from(sorted(options)), min_size=1, max_size=3, unique=True))
    argv = list(base)
    for flag in chosen:
        argv += [flag, draw(options[flag])]
    if force_bad:
        numeric = sorted(f for f in options if f in MODEL or f == "--full")
        argv += [draw(st.sampled_from(numeric)), draw(st.sampled_from(ALWAYS_BAD))]
    if draw(st.booleans()):
        argv.append("--json")
    return argv


def run_main(argv: list[str], root: Path) -> tuple[int, str, str]:
    """Run ``main(argv)`` in ``root`` with paths under it; (exit code, stdout, stderr)."""
    argv = [str(root / a) if i and argv[i - 1] in ("--out", "--trajectory") and a else a
            for i, a in enumerate(argv)]
    out, err = io.StringIO(), io.StringIO()
    code = 0
    with contextlib.chdir(root), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            main(argv)
        except SystemExit as e:
            code = 0 if e.code is None else e.code
    return code, out.getvalue(), err.getvalue()


def written(root: Path) -> list[str]:
    """Every file and directory under ``root``."""
    return sorted(str(Path(d, n).relative_to(root)) for d, dirs, files in os.walk(root) for n in dirs + files)


def check(argv: list[str]) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        code, out, err = run_main(argv, Path(tmp))
        shown = [a[:60] for a in argv]
        assert code in (0, 2), (shown, code, err[-2000:])
        if code == 2:
            lines = err.splitlines()
            assert len(lines) == 1 and lines[0].strip(), (shown, err[:2000])
            assert lines[0].startswith("slipadapt: error: ") and "Traceback" not in err, (shown, err[:2000])
            assert len(lines[0]) < 600, (shown, lines[0][:300])
            assert written(Path(tmp)) == [], (shown, written(Path(tmp))[:10], lines[0])


FAST = settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow],
                database=None)
SLOW = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_hostile_command_lines(command):
    @FAST
    @given(argv=command_lines(command, force_bad=command in HEAVY))
    def fuzz(argv):
        check(argv)

    fuzz()


@pytest.mark.slow
@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_hostile_command_lines_at_length(command):
    @settings(SLOW, max_examples=4 if command in HEAVY else AT_LENGTH.get(command, SLOW.max_examples))
    @given(argv=command_lines(command))
    def fuzz(argv):
        check(argv)

    fuzz()


@pytest.mark.parametrize("args", [
    ["episode", "--alpha", "68", "--stiffness", "1e308"],
    # one argument may have 128 kB on Linux
    ["lifetime", "--alpha", "30", "--stiffness", "20000", "--angle-rule",
     "Increase, Fixed, Fixed, 0.1, " + "x" * 99_999],
    ["sweep", "angle", "--out", "out", "--dt", "1e-9"],
    ["baseline", "--n-alpha", "100000000", "--out", "out"],
    ["search", "combined", "--out", "out", "--sample", "5", "--n-alpha", "2", "--n-stiffness", "2",
     "--scheduler", "tcp://127.0.0.1:9"],
], ids=["huge-stiffness", "long-rule", "tiny-dt", "huge-grid", "unreachable-scheduler"])
def test_console_script_refuses_in_one_line(tmp_path, args):
    assert SCRIPT, "the slipadapt console script is not installed"
    t0 = time.monotonic()
    r = subprocess.run([SCRIPT, *args], capture_output=True, text=True, cwd=tmp_path, timeout=60,
                       env=dict(os.environ, PYTHONWARNINGS="default"))
    assert r.returncode == 2, r.stderr[-2000:]
    lines = r.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("slipadapt: error: ") and "Traceback" not in r.stderr
    assert len(lines[0]) < 400 and r.stdout == ""
    assert list(tmp_path.iterdir()) == []
    assert time.monotonic() - t0 < 20  # the scheduler is given up after 5 s

