"""``slipadapt report`` on damaged or incomplete study directories: one line and exit 2, never a traceback."""

import shutil
import subprocess
import sys
from pathlib import Path

import pyarrow.parquet as pq
import pytest

SCRIPT = shutil.which("slipadapt", path=str(Path(sys.executable).parent))


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    out = tmp_path_factory.mktemp("study") / "R"
    r = subprocess.run([SCRIPT, "reproduce", "--out", str(out), "--n-alpha", "3", "--n-stiffness", "3",
                        "--skip-calibrate"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return out


def damaged_copy(study, tmp_path, damage):
    out = tmp_path / "R"
    shutil.copytree(study, out)
    damage(out)
    return out


def empty_parts(out):
    for d in ("baseline", "sweep-angle", "sweep-stiffness", "combine", "fig5"):
        shutil.rmtree(out / d)
        (out / d).mkdir()


def truncate_starts(out):
    table = pq.read_table(out / "sweep-angle" / "starts.parquet")
    pq.write_table(table.slice(0, table.num_rows // 2), out / "sweep-angle" / "starts.parquet")


def cut_file(out):
    path = out / "sweep-stiffness" / "starts.parquet"
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])


DAMAGE = {
    "five empty sub-folders": (empty_parts, "baseline"),
    "missing fig5.json": (lambda out: (out / "fig5" / "fig5.json").unlink(), "fig5.json"),
    "truncated starts.parquet": (truncate_starts, "starts.parquet"),
    "half a Parquet file": (cut_file, "starts.parquet"),
    "invalid timings.json": (lambda out: (out / "timings.json").write_text("{not json"), "timings.json"),
    "invalid combine.json": (lambda out: (out / "combine" / "combine.json").write_text("[]"), "combin"),
}


@pytest.mark.parametrize("case", DAMAGE)
def test_report_on_a_damaged_study_is_one_line(study, tmp_path, case):
    damage, needle = DAMAGE[case]
    out = damaged_copy(study, tmp_path, damage)
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    r = subprocess.run([SCRIPT, "report", "--out", str(out)], capture_output=True, text=True)
    assert r.returncode == 2, (r.returncode, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("slipadapt: error:") and "Traceback" not in r.stderr
    assert needle in lines[0], lines[0]
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before  # nothing rewritten


def test_report_on_an_intact_study_rewrites_only_the_report_and_only_if_it_changed(study, tmp_path):
    out = damaged_copy(study, tmp_path, lambda out: None)
    results = {p: p.read_bytes() for p in out.rglob("*") if p.is_file() and not p.name.startswith("report.")}
    assert subprocess.run([SCRIPT, "report", "--out", str(out)], capture_output=True).returncode == 0
    assert {p: p.read_bytes() for p in results} == results
    before = {p: (p.read_bytes(), p.stat().st_mtime_ns) for p in out.rglob("*") if p.is_file()}
    r = subprocess.run([SCRIPT, "report", "--out", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    after = {p: (p.read_bytes(), p.stat().st_mtime_ns) for p in out.rglob("*") if p.is_file()}
    assert after == before
