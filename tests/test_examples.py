"""The runnable examples in ``examples/``: each runs on a 3 × 3 grid, writes its figures and prints sane numbers.

Every ``examples/*.py`` with an ``if __name__ == "__main__":`` block is an
example and is picked up here by itself; a module without one (a rule file
such as ``examples/direction_rule.py``) is only checked to be documented.
The examples run as a user runs them: ``python examples/NAME.py --n-alpha 3
--n-stiffness 3 --out DIR`` (and ``--budget 3`` where the script takes one),
in a subprocess, from another working directory.
"""

from __future__ import annotations

import ast
import os
import re
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
MAIN_BLOCK = re.compile(r"""^if __name__ == ["']__main__["']:""", re.M)
SCRIPTS = sorted(p for p in EXAMPLES.glob("*.py") if MAIN_BLOCK.search(p.read_text(encoding="utf-8")))
SMALL = ["--n-alpha", "3", "--n-stiffness", "3"]
BUDGET = ["--budget", "3"]
TIMEOUT = 300
"""Seconds per example; a few seconds each with numba's cache warm, minutes if it compiles from cold."""
WROTE = re.compile(r"^wrote (.+\.png)$", re.M)
PERCENT = re.compile(r"(-?\d+(?:\.\d+)?)\s?%")
NUMBER = re.compile(r"-?\d+(?:\.\d+)?")
PNG = b"\x89PNG\r\n\x1a\n"


def _run(script: Path, base: Path) -> tuple[Path, subprocess.CompletedProcess]:
    out = base / script.stem
    argv = [sys.executable, str(script), *SMALL, "--out", str(out)]
    if '"--budget"' in script.read_text(encoding="utf-8"):
        argv += BUDGET
    env = dict(os.environ, MPLBACKEND="Agg")
    proc = subprocess.run(argv, capture_output=True, text=True, cwd=base, env=env, timeout=TIMEOUT)
    return out, proc


@pytest.fixture(scope="module")
def ran(tmp_path_factory) -> dict[str, tuple[Path, subprocess.CompletedProcess]]:
    """Every example, run once, as many at a time as there are cores: name → (its --out, its process)."""
    base = tmp_path_factory.mktemp("examples")
    with ThreadPoolExecutor(max_workers=max(1, min(len(SCRIPTS), os.cpu_count() or 1))) as pool:
        runs = list(pool.map(lambda s: _run(s, base), SCRIPTS))
    return {s.stem: r for s, r in zip(SCRIPTS, runs)}


def _output(ran, name: str) -> str:
    if name not in ran:
        pytest.skip(f"examples/{name}.py is gone")
    _, proc = ran[name]
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


def test_examples_are_found():
    names = {p.stem for p in SCRIPTS}
    assert {"first_study", "custom_rule", "rough_ground", "optimize_rule", "return_map"} <= names
    assert "direction_rule" not in names  # a rule file, not a script


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.name)
def test_example_runs_and_writes_its_figures(script, ran):
    out, proc = ran[script.stem]
    assert proc.returncode == 0, f"{script.name} failed:\n{proc.stderr}"
    figures = WROTE.findall(proc.stdout)
    assert figures, f"{script.name} wrote no figure (no line 'wrote ….png'):\n{proc.stdout}"
    for name in figures:
        path = Path(name)
        assert path.resolve().is_relative_to(out.resolve()), f"{path} is not under --out {out}"
        assert path.is_file() and path.stat().st_size > len(PNG), f"{path} is missing or empty"
        assert path.read_bytes().startswith(PNG), f"{path} is not a PNG"
    assert NUMBER.search(WROTE.sub("", proc.stdout)), f"{script.name} printed no number:\n{proc.stdout}"
    for rate in PERCENT.findall(proc.stdout):
        assert 0.0 <= float(rate) <= 100.0, f"{script.name} printed {rate}%:\n{proc.stdout}"


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.name)
def test_example_says_what_it_shows_and_how_to_run_it(script):
    doc = ast.get_docstring(ast.parse(script.read_text(encoding="utf-8")))
    assert doc, f"{script.name} has no module docstring"
    assert f"python examples/{script.name}" in doc, f"{script.name}'s docstring does not say how to run it"
    pages = re.findall(r"(?:docs/[\w./-]+\.md|README\.md)", doc)
    assert pages, f"{script.name}'s docstring names no doc page"
    for page in pages:
        assert (ROOT / page).is_file(), f"{script.name} names {page}, which does not exist"


def test_every_example_is_documented():
    pages = [ROOT / "README.md", *(p for p in (ROOT / "docs").rglob("*.md") if "_build" not in p.parts)]
    text = "\n".join(p.read_text(encoding="utf-8") for p in pages)
    orphans = [p.name for p in sorted(EXAMPLES.glob("*.py")) if f"examples/{p.name}" not in text]
    assert not orphans, f"not mentioned in README.md or docs/: {orphans}"


def test_first_study_learning_never_loses_a_stable_start(ran):
    text = _output(ran, "first_study")
    baseline = float(re.search(r"^baseline.*= (\d+\.\d+)%", text, re.M).group(1))
    learned = float(re.search(r"^best angle rule set.*= (\d+\.\d+)%", text, re.M).group(1))
    # a lifetime succeeds at its first stable episode, and its first episode is the baseline's
    assert 0.0 <= baseline <= learned <= 100.0


def test_custom_rule_compares_both_learners(ran):
    text = _output(ran, "custom_rule")
    rates = [float(r) for r in re.findall(r"^(?:direction rule|best angle rule set).*: (\d+\.\d+)% of 9 starts",
                                          text, re.M)]
    only = [int(n) for n in re.search(r"only the direction rule learns from: (\d+); only the rule set: (\d+)",
                                      text).groups()]
    assert len(rates) == 2
    # the difference of the two rates is the difference of the starts only one of them learns from
    assert rates[0] - rates[1] == pytest.approx(100.0 * (only[0] - only[1]) / 9, abs=0.011)  # printed to 0.01


def test_rough_ground_reports_every_learner_and_world(ran):
    rates = re.findall(r"^(.+?), (flat ground|rough, .+?): (\d+\.\d+)%", _output(ran, "rough_ground"), re.M)
    assert len(rates) == 6 and len({(learner, world) for learner, world, _ in rates}) == 6


def test_optimize_rule_spends_its_budget(ran):
    text = _output(ran, "optimize_rule")
    assert re.search(rf"^best of {BUDGET[1]} candidates: \d+\.\d+% of 9 training starts", text, re.M), text
    assert len(re.findall(r"held out midpoints \d+\.\d+%, random:4000:2014 \d+\.\d+%", text)) == 3, text


def test_return_map_finds_both_gaits_at_68_degrees(ran):
    text = _output(ran, "return_map")
    # docs/dynamics.md: y* = 0.9403 m stable, 1.3377 m unstable, whatever the grid of the gait map
    assert re.search(r"^  stable gait y\* = 0\.9403 m, P′\(y\*\) = -0\.161$", text, re.M), text
    assert re.search(r"^  unstable gait y\* = 1\.3377 m, P′\(y\*\) = 1\.687$", text, re.M), text
    assert re.search(r"stable gait at \d+ of 9 \(α, k\)", text), text
