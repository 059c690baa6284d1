"""``slipadapt report`` on results made by another version of slipadapt: one warning line, a notice at the top
of the report, exit 0; none of that when every result was made by the version that runs."""

import json
import os
import shutil
import subprocess
import sys
import warnings
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from slipadapt.results.provenance import package_version

SCRIPT = shutil.which("slipadapt", path=str(Path(sys.executable).parent)) or shutil.which("slipadapt")
NOTICE = "Warning: results in "


@pytest.fixture
def study(explorer_study, tmp_path):
    """A copy of the session's small study (a reproduce run with a search, robustness and dynamics)."""
    out = tmp_path / "study"
    shutil.copytree(explorer_study, out)
    return out


def set_table_version(path: Path, version: str) -> None:
    """Rewrite the version recorded in a Parquet result's schema metadata (its checksum covers columns only)."""
    table = pq.read_table(path)
    meta = dict(table.schema.metadata)
    record = json.loads(meta[b"slipadapt"])
    record["slipadapt_version"] = version
    meta[b"slipadapt"] = json.dumps(record).encode()
    pq.write_table(table.replace_schema_metadata(meta), path)


def warning_lines(stderr: str) -> list[str]:
    return [line for line in stderr.splitlines() if line.startswith("slipadapt: warning:")]


def run_main(argv, capsys) -> str:
    """``slipadapt`` in this process (so that monkeypatches hold): its stderr; it must succeed."""
    from slipadapt.cli import main

    capsys.readouterr()
    try:
        main(argv)
    except SystemExit as e:
        assert e.code in (0, None), capsys.readouterr().err
    return capsys.readouterr().err


def test_the_checksum_does_not_cover_the_version(study):
    from slipadapt.results.baseline import load_baseline

    set_table_version(study / "baseline" / "baseline.parquet", "0.1.0")
    assert load_baseline(study / "baseline").metadata["slipadapt_version"] == "0.1.0"


def test_old_results_give_one_warning_line_and_a_notice(study):
    set_table_version(study / "baseline" / "baseline.parquet", "0.1.0")
    set_table_version(study / "sweep-angle" / "rule_sets.parquet", "0.1.0")
    gaits = json.loads((study / "dynamics" / "gaits.json").read_text())
    del gaits["provenance"]["slipadapt_version"]
    (study / "dynamics" / "gaits.json").write_text(json.dumps(gaits))

    env = {k: v for k, v in os.environ.items() if k != "PYTHONWARNINGS"}
    r = subprocess.run([SCRIPT, "report", "--out", str(study)], capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr
    running = package_version()
    [line] = warning_lines(r.stderr)
    assert "slipadapt 0.1.0 (baseline, sweep-angle)" in line
    assert "an unknown version (dynamics)" in line
    assert f"not by this slipadapt {running}" in line and "into a new --out" in line
    md = (study / "report.md").read_text().splitlines()
    assert md[0].startswith("# Reproduction report") and md[2].startswith(NOTICE)
    assert md[2] == f"Warning: {line.removeprefix('slipadapt: warning: ')}."
    assert "made by slipadapt 0.1.0 (baseline, sweep-angle)" in (study / "report.html").read_text()


def test_a_report_run_by_another_version_warns_once(study, monkeypatch, capsys):
    made_by = package_version()
    monkeypatch.setattr("slipadapt.study.report.package_version", lambda: "9.9.9")
    err = run_main(["report", "--out", str(study)], capsys)
    [line] = warning_lines(err)
    assert f"made by slipadapt {made_by} (all of them), not by this slipadapt 9.9.9" in line
    md = (study / "report.md").read_text()
    assert md.count(NOTICE) == 1 and f"made by slipadapt {made_by} (all of them)" in md.split("\n## ")[0]


def test_results_of_this_version_give_no_warning_and_no_notice(study, capsys):
    err = run_main(["report", "--out", str(study)], capsys)
    assert warning_lines(err) == []
    assert NOTICE not in (study / "report.md").read_text()
    assert "Warning: " not in (study / "report.html").read_text()

    from slipadapt.errors import SlipadaptWarning
    from slipadapt.study.report import version_notice

    with warnings.catch_warnings():
        warnings.simplefilter("error", SlipadaptWarning)
        assert version_notice(study, [("baseline", {"slipadapt_version": package_version()})]) == []
