"""The learning commands through the real console script (issue 3)."""

import json
import signal
import subprocess
import time
from pathlib import Path

import pytest
from test_cli import SCRIPT, run

SMALL = ("--n-alpha", "6", "--n-stiffness", "5")
TOP = "Increase, Unfixed, Fixed, 0.67, 0.23"


def test_lifetime_reports_every_episode():
    r = run("lifetime", "--alpha", "30", "--stiffness", "20000", "--angle-rule", TOP, "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["outcome"] in ("success", "exhausted", "unsuitable")
    assert len(d["episode_log"]) == d["episodes"] >= 1
    first = d["episode_log"][0]
    assert set(first) == {"episode", "alpha_deg", "stiffness", "distance", "delta_distance", "stable"}
    text = run("lifetime", "--alpha", "30", "--stiffness", "20000", "--angle-rule", TOP).stdout
    assert "outcome:" in text and "ΔD" in text


def test_success_json_keys():
    r = run("success", "--angle-rule", TOP, "--json", *SMALL)
    d = json.loads(r.stdout)
    assert d["total"] == 30 and 0 <= d["successes"] <= 30
    assert d["success_rate"] == pytest.approx(100 * d["successes"] / 30)
    assert d["interpretation"]["angle_unit"] == "radians"
    lit = json.loads(run("success", "--angle-rule", TOP, "--json", "--literal", *SMALL).stdout)
    assert lit["interpretation"]["angle_unit"] == "degrees"
    mixed = json.loads(run("success", "--angle-rule", TOP, "--json", "--literal", "--angle-unit", "radians",
                           *SMALL).stdout)
    assert mixed["interpretation"]["angle_unit"] == "radians" and mixed["interpretation"]["distance"] == "body_x"


def test_sweep_writes_tables_and_figures(tmp_path):
    r = run("sweep", "stiffness", "--out", str(tmp_path / "s"), "--json", *SMALL)
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["parameter"] == "stiffness" and d["rule_sets"] == 800 and d["starts"] == 30
    assert len(d["top"]) >= 5 and isinstance(d["all_beat_baseline"], bool)
    rates = [t["success_rate"] for t in d["top"]]
    assert rates == sorted(rates, reverse=True)
    for name in ("rule_sets.parquet", "starts.parquet", "sweep.json", "fig6a_stiffness_sweep.png",
                 "fig6b_stiffness_map.png"):
        assert (tmp_path / "s" / name).exists()


def test_combine_and_reproduce_small_grid(tmp_path):
    r = run("combine", "--out", str(tmp_path / "c"), "--json", *SMALL)
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert len(d["table3"]["ours"]) == 25 and len(d["table3"]["paper"]) == 25
    r = run("reproduce", "--out", str(tmp_path / "r"), "--skip-calibrate", *SMALL)
    assert r.returncode == 0, r.stderr
    report = (tmp_path / "r" / "report.md").read_text()
    for needle in ("Table 1", "Table 2", "Table 3", "Fig. 3", "Fig. 5", "Fig. 7", "78.93%", "Interpretation used"):
        assert needle in report
    assert (tmp_path / "r" / "report.html").read_text().startswith("<!DOCTYPE html>")
    assert (tmp_path / "r" / "figures" / "fig4a_angle_sweep.png").exists()
    assert "Not run." in report.split("Beyond the paper")[1]
    # a combined search stored in the study directory joins the report
    r = run("search", "combined", "--out", str(tmp_path / "r" / "search-combined"), "--sample", "300",
            "--seed", "3", *SMALL)
    assert r.returncode == 0, r.stderr
    summary = tmp_path / "r" / "search-combined" / "search.json"
    summary.rename(tmp_path / "search.json")  # as if the search had been stopped before its end
    assert run("report", "--out", str(tmp_path / "r")).returncode == 0
    assert "holds an unfinished search (2 of 2 chunks)" in (tmp_path / "r" / "report.md").read_text()
    (tmp_path / "search.json").rename(summary)
    r = run("report", "--out", str(tmp_path / "r"), "--json")
    assert r.returncode == 0, r.stderr
    section = (tmp_path / "r" / "report.md").read_text().split("Beyond the paper")[1]
    assert "uniform random sample of 300 of the 640,000 pairs" in section
    assert "Table 3 over the sample" in section and "paper's Table 3 pairs within the sample" in section
    assert "best sampled pair reaches" in section
    assert (tmp_path / "r" / "figures" / "search_table.png").exists()
    # a search made with another reading is not mixed into the report
    r = run("search", "combined", "--out", str(tmp_path / "r2"), "--sample", "20", "--literal", *SMALL)
    assert r.returncode == 0, r.stderr
    (tmp_path / "r" / "search-combined").rename(tmp_path / "old")
    (tmp_path / "r2").rename(tmp_path / "r" / "search-combined")
    assert run("report", "--out", str(tmp_path / "r")).returncode == 0
    assert "another interpretation" in (tmp_path / "r" / "report.md").read_text()


def test_report_refuses_a_directory_without_a_study(tmp_path):
    r = run("report", "--out", str(tmp_path))
    assert r.returncode == 2
    assert "not a finished `slipadapt reproduce` directory" in r.stderr and "Traceback" not in r.stderr


@pytest.mark.parametrize("args", [
    ("lifetime", "--alpha", "30", "--stiffness", "20000", "--angle-rule", "Increase, Unfixed"),
    ("lifetime", "--alpha", "30", "--stiffness", "20000", "--angle-rule", "Sideways, Fixed, Fixed, 0.1, 0.1"),
    ("lifetime", "--alpha", "10", "--stiffness", "20000"),
    ("success",),
    ("success", "--stiffness-rule", "Increase, Fixed, Fixed, 0.89, x"),
    ("success", "--angle-rule", TOP, "--angle-unit", "grads"),
    ("success", "--angle-rule", TOP, "--max-episodes", "0"),
    ("sweep", "speed", "--out", "x"),
    ("sweep", "angle"),
])
def test_bad_learning_input_exit_2(tmp_path, args):
    r = run(*args, cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr
    assert list(tmp_path.iterdir()) == []


def test_sweep_into_a_store_with_other_settings_is_refused(tmp_path):
    assert run("sweep", "angle", "--out", str(tmp_path), *SMALL).returncode == 0
    r = run("sweep", "angle", "--out", str(tmp_path), "--literal", *SMALL)
    assert r.returncode == 2 and "different settings" in r.stderr


def test_ctrl_c_then_resume_gives_the_same_result(tmp_path):
    # a stiffness sweep on 168 starts takes several seconds, so the interrupt lands mid-run
    grid = ("--n-alpha", "14", "--n-stiffness", "12")
    out = tmp_path / "run"
    proc = subprocess.Popen([SCRIPT, "sweep", "stiffness", "--out", str(out), *grid],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    while not list((out / "chunks").glob("chunk-*.parquet")) and time.time() < deadline:
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130 and "resume" in err
    kept = sorted(p.name for p in (out / "chunks").glob("chunk-*.parquet"))
    assert 1 <= len(kept) < 20
    resumed = json.loads(run("sweep", "stiffness", "--out", str(out), "--json", *grid).stdout)
    clean = json.loads(run("sweep", "stiffness", "--out", str(tmp_path / "clean"), "--json", *grid).stdout)
    assert resumed["top"] == clean["top"] and resumed["all_beat_baseline"] == clean["all_beat_baseline"]


EXAMPLE = str(Path(__file__).resolve().parents[1] / "examples" / "direction_rule.py")


def test_learning_commands_take_the_integrator_and_record_it(tmp_path):
    life = json.loads(run("lifetime", "--alpha", "30", "--stiffness", "20000", "--angle-rule", TOP,
                          "--integrator", "exact", "--json").stdout)
    assert life["integrator"] == "exact" and life["episodes"] >= 1
    euler = json.loads(run("lifetime", "--alpha", "30", "--stiffness", "20000", "--angle-rule", TOP,
                           "--json").stdout)
    assert euler["integrator"] == "euler"
    assert euler["episode_log"][0]["distance"] != life["episode_log"][0]["distance"]  # the fall time differs
    smap = json.loads(run("success", "--angle-rule", TOP, "--integrator", "exact", "--json", *SMALL).stdout)
    assert smap["integrator"] == "exact" and smap["total"] == 30
    r = run("sweep", "angle", "--out", str(tmp_path / "s"), "--integrator", "exact", "--dt", "0.002", *SMALL)
    assert r.returncode == 0, r.stderr
    manifest = json.loads((tmp_path / "s" / "chunks" / "manifest.json").read_text())
    assert manifest["integrator"] == "exact" and manifest["params"]["dt"] == 0.002
    meta = json.loads((tmp_path / "s" / "sweep.json").read_text())["metadata"]
    assert meta["integrator"] == "exact"
    r = run("sweep", "angle", "--out", str(tmp_path / "s"), *SMALL)
    assert r.returncode == 2 and "different settings" in r.stderr and "integrator" in r.stderr
    r = run("search", "combined", "--out", str(tmp_path / "x"), "--sample", "5", "--integrator", "exact",
            "--json", *SMALL)
    assert r.returncode == 0, r.stderr
    assert json.loads((tmp_path / "x" / "chunks" / "manifest.json").read_text())["integrator"] == "exact"


def test_a_rule_file_on_the_command_line(tmp_path):
    r = run("success", "--rule-file", f"{EXAMPLE}:update", "--json", "--out", str(tmp_path / "m"), *SMALL)
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["rule"] == "direction_rule.py:update" and d["angle_rule"] is None and d["total"] == 30
    assert (tmp_path / "m" / "success_map.png").exists()
    text = run("success", "--rule-file", EXAMPLE, *SMALL).stdout
    assert text.startswith("direction_rule.py:update (euler):")
    life = json.loads(run("lifetime", "--alpha", "80", "--stiffness", "20000", "--rule-file", EXAMPLE,
                          "--integrator", "exact", "--json").stdout)
    assert life["rule"] == "direction_rule.py:update" and life["integrator"] == "exact"


@pytest.mark.parametrize("body, message", [
    (None, "does not exist"),
    ("def update(a, k):\n    return a, k\n", "must take the 7 arguments"),
    ("def update(a, k, d, dd, s, e, m):\n    return a\n", "must return two numbers"),
    ("import os\n\ndef update(a, k, d, dd, s, e, m):\n    return a + len(os.getcwd()), k\n", "cannot compile"),
    ("def update(a, k, d, dd, s, e, m):\n    m[e + 7] = 1.0\n    return a + 1.0, k\n", "during the run"),
])
def test_bad_rule_files_exit_2_with_one_line_and_write_nothing(tmp_path, body, message):
    rule = tmp_path / "rule.py"
    if body is not None:
        rule.write_text(body)
    out = tmp_path / "out"
    r = run("success", "--rule-file", str(rule), "--out", str(out), *SMALL)
    assert r.returncode == 2, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and message in r.stderr and "Traceback" not in r.stderr
    assert not out.exists()
    r = run("lifetime", "--alpha", "30", "--stiffness", "2e4", "--rule-file", str(rule), "--angle-rule", TOP)
    assert r.returncode == 2 and ("not both" in r.stderr or message in r.stderr)
