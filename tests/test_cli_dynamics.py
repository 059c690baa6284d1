"""The commands of issue 15: ``returnmap``, ``gaits``, ``viability`` and ``reproduce --dynamics``, through the
console script, and the report's Dynamics section."""

import json

import pytest
from test_cli import run

from slipadapt.results.gaits import load_gaits
from slipadapt.results.viability import load_viability
from slipadapt.study.document import Heading, Image, to_markdown
from slipadapt.study.report_dynamics import dynamics_section


def test_returnmap_json_and_figure(tmp_path):
    png = tmp_path / "map.png"
    r = run("returnmap", "--alpha", "68", "--stiffness", "20000", "--samples", "400", "--json", "--out", str(png))
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert {"alpha", "stiffness", "energy", "fixed_points", "samples"} <= set(d)
    assert d["alpha"] == 68 and d["stiffness"] == 20000 and d["energy"] == pytest.approx(1784.8)
    assert len(d["samples"]) == 400 and all(len(s) == 2 for s in d["samples"])
    assert [f["stable"] for f in d["fixed_points"]] == [True, False]
    assert all(set(f) >= {"apex_height", "slope", "stable"} for f in d["fixed_points"])
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    text = run("returnmap", "--alpha", "68", "--stiffness", "20000", "--integrator", "euler")
    assert text.returncode == 0 and "stable gait y* = 0.94" in text.stdout


def test_gaits_and_viability_write_their_results(tmp_path):
    out = tmp_path / "study" / "dynamics"
    r = run("gaits", "--out", str(out), "--n-alpha", "6", "--n-stiffness", "5", "--samples", "30", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["gaits"]["cells"] == 30 and set(d["overlay"]["integrators"]) == {"euler", "exact"}
    assert load_gaits(out).grid.shape == (6, 5)
    for name in d["figures"].values():
        assert (out / name).stat().st_size > 1000
    v = run("viability", "--stiffness", "20000", "--out", str(out / "viability-k20000"), "--states", "40",
            "--actions", "30", "--json")
    assert v.returncode == 0, v.stderr
    s = json.loads(v.stdout)
    assert s["states"] == 40 and s["kernel_states"] == int(load_viability(out / "viability-k20000").kernel.sum())
    blocks = dynamics_section(tmp_path / "study")
    assert isinstance(blocks[0], Heading) and "why the J" in blocks[0].text
    text = to_markdown(blocks)
    assert "agree" in text and "viability kernel" in text.lower()
    assert {b.path for b in blocks if isinstance(b, Image)} >= {"dynamics/overlay.png",
                                                                "dynamics/viability-k20000/viability.png"}


def test_gaits_without_the_overlay(tmp_path):
    r = run("gaits", "--out", str(tmp_path / "g"), "--n-alpha", "3", "--n-stiffness", "2", "--samples", "20",
            "--no-overlay", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert "overlay" not in d and "paths" not in d and set(d["figures"]) == {"gait maps", "return map"}
    assert sorted(p.name for p in (tmp_path / "g").iterdir()) == [
        "gaits.json", "gaits.md", "gaits.parquet", "gaits.png", "returnmap.png"]


def test_the_section_says_when_it_was_not_run(tmp_path):
    blocks = dynamics_section(tmp_path)
    assert "Not run" in to_markdown(blocks)


@pytest.mark.parametrize("args, message", [
    (["returnmap", "--alpha", "68", "--stiffness", "20000", "--energy", "600"], "too low to reach touchdown"),
    (["returnmap", "--alpha", "68", "--stiffness", "20000", "--energy", "nan"], "--energy"),
    (["returnmap", "--alpha", "inf", "--stiffness", "20000"], "--alpha"),
    (["returnmap", "--alpha", "68", "--stiffness", "20000", "--samples", "1"], "--samples"),
    (["returnmap", "--alpha", "68", "--stiffness", "20000", "--out", "OUT.txt"], ".png, .pdf or .svg"),
    (["returnmap", "--alpha", "68", "--stiffness", "20000", "--energy", "1e9", "--mass", "1e-3", "--gravity", "1e-3",
      "--rest-length", "1e-3", "--height", "1e-3"], "over m·g·l0"),
    (["returnmap", "--alpha", "68", "--stiffness", "20000", "--mass", "1e5", "--height", "100", "--gravity", "1e3",
      "--speed", "100"], "the start state's energy"),
    (["gaits", "--out", "OUT", "--n-alpha", "0"], "--n-alpha"),
    (["gaits", "--out", "OUT", "--alpha-min", "80", "--alpha-max", "30"], "maxima must not be below"),
    (["gaits", "--out", "OUT", "--energy", "700", "--alpha-min", "80", "--n-alpha", "2", "--n-stiffness", "2"],
     "anywhere on the grid"),
    (["gaits", "--out", "OUT", "--stiffness-min", "-5"], "--stiffness-min"),
    (["viability", "--stiffness", "20000", "--out", "OUT", "--energy", "100"], "too low to reach touchdown"),
    (["viability", "--stiffness", "0", "--out", "OUT"], "--stiffness"),
    (["viability", "--stiffness", "20000", "--out", "OUT", "--alpha-min", "80", "--alpha-max", "30"],
     "must not be below"),
])
def test_bad_input_gives_one_line_and_writes_nothing(tmp_path, args, message):
    args = [str(tmp_path / a) if a.startswith("OUT") else a for a in args]
    r = run(*args)
    assert r.returncode == 2, r.stdout
    assert message in r.stderr and r.stderr.count("\n") == 1 and "Traceback" not in r.stderr
    assert not any(tmp_path.iterdir())


@pytest.mark.slow
def test_reproduce_with_dynamics(tmp_path):
    out = tmp_path / "r"
    r = run("reproduce", "--out", str(out), "--skip-calibrate", "--dynamics", "--json")
    assert r.returncode == 0, r.stderr
    record = json.loads((out / "dynamics" / "gaits.json").read_text())
    assert record["gaits"]["cells"] == 40000
    assert record["overlay"]["integrators"]["exact"]["counts"]["differ: unexplained"] == 0
    assert "Every difference explained" in (out / "dynamics" / "gaits.md").read_text()
    report = (out / "report.md").read_text()
    assert "why the J has its shape" in report and "dynamics/overlay.png" in report
    assert sorted(p.name for p in (out / "dynamics").glob("viability-k*")) == [
        "viability-k10000", "viability-k20000", "viability-k40000"]
