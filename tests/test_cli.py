"""The CLI, exercised through the real console script."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

SCRIPT = shutil.which("slipadapt", path=str(Path(sys.executable).parent)) or shutil.which("slipadapt")


def run(*args, cwd=None):
    assert SCRIPT, "the slipadapt console script is not installed"
    return subprocess.run([SCRIPT, *args], capture_output=True, text=True, cwd=cwd,
                          env=dict(os.environ, PYTHONWARNINGS="ignore"))


def test_episode_json_keys_and_values():
    r = run("episode", "--alpha", "68", "--stiffness", "20000", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    for key in ("distance", "stable", "duration", "stance_phases", "end", "energy_change", "integrator"):
        assert key in d
    assert d["stable"] is True and d["end"] == "time" and d["duration"] == pytest.approx(10.0)
    assert d["integrator"] == "euler" and d["stance_phases"] > 10


def test_episode_human_output_says_what_happened():
    r = run("episode", "--alpha", "40", "--stiffness", "10000")
    assert r.returncode == 0
    assert "fell" in r.stdout and "distance" in r.stdout


@pytest.mark.parametrize("suffix", [".csv", ".parquet"])
def test_episode_trajectory_file(tmp_path, suffix):
    from slipadapt.results.store import read_table

    path = tmp_path / f"traj{suffix}"
    r = run("episode", "--alpha", "68", "--stiffness", "20000", "--duration", "1", "--trajectory", str(path))
    assert r.returncode == 0, r.stderr
    cols, _ = read_table(path)
    assert list(cols) == ["t", "x", "y", "vx", "vy", "phase"]
    assert len(cols["t"]) == 1001 and cols["t"][-1] == pytest.approx(1.0)
    assert set(cols["phase"].tolist()) == {0.0, 1.0}


def test_baseline_json_is_the_paper_number():
    r = run("baseline", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert (d["stable_count"], d["total"], d["success_rate"]) == (60, 1600, 3.75)
    assert len(d["alpha_deg"]) == 40 and len(d["stiffness"]) == 40
    assert len(d["stable"]) == 40 and all(len(row) == 40 for row in d["stable"])
    assert sum(map(sum, d["stable"])) == 60
    assert len(d["distance"]) == 40 and d["integrator"] == "euler"


def test_baseline_exact_integrator_is_recorded():
    r = run("baseline", "--integrator", "exact", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["integrator"] == "exact" and d["total"] == 1600
    assert 50 <= d["stable_count"] <= 70  # same J region as Euler's 60, edges differ


def test_episode_exact_conserves_energy():
    r = run("episode", "--alpha", "68", "--stiffness", "20000", "--integrator", "exact", "--json")
    d = json.loads(r.stdout)
    assert d["integrator"] == "exact" and d["stable"] is True
    assert abs(d["energy_change"]) < 1e-8


def test_baseline_out_writes_table_and_figure(tmp_path):
    out = tmp_path / "res"
    r = run("baseline", "--out", str(out), "--n-alpha", "8", "--n-stiffness", "6")
    assert r.returncode == 0, r.stderr
    assert (out / "baseline.parquet").stat().st_size > 0
    assert (out / "baseline.png").read_bytes()[:4] == b"\x89PNG"
    assert not [p for p in out.iterdir() if p.name.startswith(".")]  # no temporary files left


BAD = [
    ("episode", "--alpha", "abc", "--stiffness", "20000"),
    ("episode", "--alpha", "nan", "--stiffness", "20000"),
    ("episode", "--alpha", "inf", "--stiffness", "20000"),
    ("episode", "--alpha", "68", "--stiffness", "0"),
    ("episode", "--alpha", "68", "--stiffness", "-5"),
    ("episode", "--alpha", "0", "--stiffness", "20000"),
    ("episode", "--alpha", "180", "--stiffness", "20000"),
    ("episode", "--alpha", "68", "--stiffness", "20000", "--mass", "0"),
    ("episode", "--alpha", "68", "--stiffness", "20000", "--rest-length", "-1"),
    ("episode", "--alpha", "68", "--stiffness", "20000", "--dt", "0"),
    ("episode", "--alpha", "68", "--stiffness", "20000", "--duration", "-1"),
    ("episode", "--alpha", "68", "--stiffness", "20000", "--integrator", "rk4"),
    ("episode", "--alpha", "68", "--stiffness", "20000", "--trajectory", "t.txt"),
    ("episode", "--stiffness", "20000"),
    ("baseline", "--integrator", "nope"),
    ("baseline", "--n-alpha", "0"),
    ("baseline", "--stiffness-min", "-3"),
    ("baseline", "--alpha-max", "nan"),
    ("nosuchcommand",),
]


@pytest.mark.parametrize("args", BAD, ids=[" ".join(a) for a in BAD])
def test_bad_input_one_line_exit_2_nothing_written(tmp_path, args):
    out = tmp_path / "out"
    extra = ("--out", str(out)) if args[0] == "baseline" else ()
    r = run(*args, *extra, cwd=tmp_path)
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("slipadapt: error:")
    assert r.stdout == ""
    assert list(tmp_path.iterdir()) == []


def test_python_dash_m_works():
    r = subprocess.run([sys.executable, "-m", "slipadapt", "--help"], capture_output=True, text=True)
    assert r.returncode == 0 and "episode" in r.stdout and "baseline" in r.stdout
