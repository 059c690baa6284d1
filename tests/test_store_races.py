"""One run at a time per directory; SIGKILL at any moment loses, duplicates and changes nothing."""

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from slipadapt.results.chunkstore import settings_digest
from slipadapt.results.lock import LOCK_FILE, DirectoryBusy, locked
from slipadapt.results.sweep import load_sweep

SCRIPT = shutil.which("slipadapt", path=str(Path(sys.executable).parent))
SMALL = ["--n-alpha", "2", "--n-stiffness", "3"]


def start(*args):
    return subprocess.Popen([SCRIPT, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def hold_lock(directory: Path):
    """A process that holds ``directory``'s lock until killed; returns once it holds it."""
    ready = directory.parent / f"{directory.name}.ready"
    code = ("import sys, time; from pathlib import Path; from slipadapt.results.lock import locked\n"
            "with locked(Path(sys.argv[1])):\n    Path(sys.argv[2]).touch(); time.sleep(600)")
    p = subprocess.Popen([sys.executable, "-c", code, str(directory), str(ready)])
    for _ in range(600):
        if ready.exists():
            return p
        time.sleep(0.05)
    p.kill()
    raise AssertionError("the lock holder did not start")


def test_second_run_on_a_locked_directory_is_refused_at_once(tmp_path):
    out = tmp_path / "sweep"
    holder = hold_lock(out)
    try:
        t0 = time.perf_counter()
        r = subprocess.run([SCRIPT, "sweep", "angle", *SMALL, "--out", str(out)], capture_output=True, text=True)
        assert r.returncode == 2 and time.perf_counter() - t0 < 30
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and "another slipadapt run" in lines[0] and "Traceback" not in r.stderr
        assert [p.name for p in out.iterdir()] == [LOCK_FILE]  # nothing written
        with pytest.raises(DirectoryBusy):
            with locked(out):
                pass
    finally:
        holder.kill()
        holder.wait()
    with locked(out):  # the kernel released the killed holder's lock
        pass


def test_locks_are_reentrant_within_a_process(tmp_path):
    with locked(tmp_path / "a"):
        with locked(tmp_path / "a"):
            assert (tmp_path / "a" / LOCK_FILE).exists()
    assert not (tmp_path / "a").exists()  # created, left empty: removed


@pytest.mark.parametrize("attempt", range(3))
def test_two_runs_with_different_settings_never_mix(tmp_path, attempt):
    out = tmp_path / "sweep"
    runs = [start("sweep", "angle", *SMALL, "--max-episodes", m, "--out", str(out)) for m in ("50", "100")]
    results = [(p.wait(timeout=600), p.stderr.read()) for p in runs]
    codes = sorted(code for code, _ in results)
    assert codes == [0, 2], results
    loser = next(err for code, err in results if code == 2)
    assert len(loser.strip().splitlines()) == 1 and "Traceback" not in loser
    manifest = json.loads((out / "chunks" / "manifest.json").read_text())
    sweep = load_sweep(out)
    assert sweep.metadata["settings_sha256"] == settings_digest(manifest)
    assert sweep.interpretation.max_episodes == manifest["interpretation"]["max_episodes"]


def test_sigkill_at_any_moment_loses_duplicates_and_changes_nothing(tmp_path):
    args = ["sweep", "stiffness", "--n-alpha", "6", "--n-stiffness", "6", "--max-episodes", "100"]
    clean = tmp_path / "clean"
    assert subprocess.run([SCRIPT, *args, "--out", str(clean)], capture_output=True).returncode == 0
    out = tmp_path / "run"
    killed = 0
    for delay in (1.0, 1.5, 2.0, 2.5, 3.0):
        p = start(*args, "--out", str(out))
        time.sleep(delay)
        if p.poll() is None:
            os.kill(p.pid, signal.SIGKILL)
            killed += 1
        p.wait()
    r = subprocess.run([SCRIPT, *args, "--out", str(out)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert killed >= 1
    a, b = load_sweep(clean), load_sweep(out)
    for x, y in ((a.end, b.end), (a.episodes, b.episodes), (a.alpha, b.alpha), (a.stiffness, b.stiffness)):
        np.testing.assert_array_equal(x, y)
    assert not list(out.rglob("*.damaged"))


def test_ctrl_c_is_one_line_and_exit_130_and_the_run_resumes(tmp_path):
    args = ["sweep", "stiffness", "--n-alpha", "10", "--n-stiffness", "10", "--out", str(tmp_path / "s")]
    p = start(*args)
    chunks = tmp_path / "s" / "chunks"
    for _ in range(600):  # interrupt once the first chunk is on disk
        if p.poll() is not None or list(chunks.glob("chunk-*.parquet")):
            break
        time.sleep(0.05)
    if p.poll() is not None:
        pytest.skip("the sweep finished before it could be interrupted")
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 130, err
    assert err.splitlines() == ["slipadapt: interrupted; finished chunks are kept, run the same command to resume"]
    r = subprocess.run([SCRIPT, *args], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert len(load_sweep(tmp_path / "s").rules) == 800


def test_console_script_ignores_a_late_ctrl_c_once_its_work_is_done(monkeypatch):
    """Without this, a Ctrl-C during interpreter shutdown kills the finished run with status -2 and no line."""
    from slipadapt.cli import main

    monkeypatch.setattr(sys, "argv", ["slipadapt", "--version"])
    before = signal.getsignal(signal.SIGINT)
    try:
        with pytest.raises(SystemExit):
            main()
        assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGINT, before)
