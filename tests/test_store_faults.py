"""Full disks, read-only directories, killed writers and failed runs lose nothing and say so in one line.

Where this machine lets the tests mount a small tmpfs (as root), the full
disk and the read-only directory are real; everywhere, the same failures are
also injected into the writer (``os.fsync`` raising ENOSPC, ``os.open``
raising EROFS), so the class is tested in CI either way.
"""

import contextlib
import errno
import os
import shutil
import subprocess
import sys
import uuid
from pathlib import Path

import pytest

import slipadapt.experiments.sweep as sweep_module
import slipadapt.results.store as store_module
from slipadapt.cli import main
from slipadapt.errors import InputError
from slipadapt.experiments.sweep import run_sweep
from slipadapt.model.grid import Grid
from slipadapt.model.rules import all_rule_sets
from slipadapt.results.lock import LOCK_FILE
from slipadapt.results.store import StorageError, atomic_write, is_temp, write_json

SCRIPT = shutil.which("slipadapt", path=str(Path(sys.executable).parent))
SMALL = ["--n-alpha", "2", "--n-stiffness", "2"]
GRID = Grid(n_alpha=3, n_stiffness=3)
RULES = all_rule_sets()[::100]


def cli(*args):
    return subprocess.run([SCRIPT, *args], capture_output=True, text=True)


def snapshot(root: Path) -> dict:
    """Every file under ``root`` with its bytes, mode and inode (to show nothing changed)."""
    out = {}
    for p in sorted(root.rglob("*")):
        if p.is_file():
            st = p.stat()
            out[str(p.relative_to(root))] = (p.read_bytes(), st.st_ino, st.st_mtime_ns)
    return out


def temps(root: Path) -> list:
    return [p for p in root.rglob("*") if is_temp(p)]


def one_error_line(stderr: str, *needles: str) -> str:
    lines = [ln for ln in stderr.strip().splitlines() if not ln.startswith("slipadapt: warning:")]
    assert len(lines) == 1 and lines[0].startswith("slipadapt: error:"), stderr
    assert "Traceback" not in stderr
    for n in needles:
        assert n in lines[0], (n, lines[0])
    return lines[0]


@contextlib.contextmanager
def tmpfs(size: str):
    """Mount a tmpfs of ``size``; skip the test where mounting is not allowed."""
    where = Path("/tmp") / f"slipadapt-tmpfs-{uuid.uuid4().hex[:8]}"
    where.mkdir()
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(where)], capture_output=True)
    if r.returncode != 0:
        where.rmdir()
        pytest.skip("cannot mount a tmpfs here (the injected-fault tests cover this class)")
    try:
        yield where
    finally:
        subprocess.run(["umount", "-l", str(where)], capture_output=True)
        with contextlib.suppress(OSError):
            where.rmdir()


def fill(where: Path, leave: int) -> None:
    """Fill the file system at ``where`` up to ``leave`` bytes free."""
    free = shutil.disk_usage(where).free
    with open(where / "filler", "wb") as f:
        f.write(b"\0" * max(0, free - leave))


# --- full disk -----------------------------------------------------------------------------------------


@pytest.mark.parametrize("command", [
    ["baseline", *SMALL, "--out", "{out}"],
    ["sweep", "angle", *SMALL, "--max-episodes", "5", "--out", "{out}"],
    ["search", "combined", *SMALL, "--sample", "50", "--chunk-pairs", "5", "--out", "{out}"],
    ["episode", "--alpha", "68", "--stiffness", "20000", "--trajectory", "{out}/t.parquet"],
])
def test_full_disk_gives_one_line_and_leaves_no_temporary_file(command):
    with tmpfs("1m") as fs:
        (fs / "old").mkdir()
        (fs / "old" / "keep.json").write_text('{"kept": true}\n')
        before = snapshot(fs / "old")
        fill(fs, 12 * 1024)
        r = cli(*[a.replace("{out}", str(fs / "res")) for a in command])
        assert r.returncode == 2, r.stderr
        one_error_line(r.stderr, "No space left on device")
        assert not temps(fs)
        assert snapshot(fs / "old") == before
        assert not (fs / "res").exists() or not any(p.name == "manifest.json" and p.stat().st_size == 0
                                                    for p in (fs / "res").rglob("*"))


def test_injected_full_disk_keeps_the_old_file_and_removes_the_temporary(tmp_path, monkeypatch):
    target = tmp_path / "result.json"
    write_json(target, {"old": 1})
    before = target.read_bytes()

    def no_space(fd):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(store_module.os, "fsync", no_space)
    with pytest.raises(StorageError, match="result.json.*No space left on device"):
        write_json(target, {"new": 2})
    assert target.read_bytes() == before and not temps(tmp_path)


def test_injected_full_disk_in_a_sweep_is_one_line_and_resumable(tmp_path, monkeypatch, capsys):
    out = tmp_path / "sweep"
    real = store_module.os.fsync
    calls = {"n": 0}

    def third_write_fails(fd):
        calls["n"] += 1
        if calls["n"] == 3:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(fd)

    monkeypatch.setattr(store_module.os, "fsync", third_write_fails)
    args = ["sweep", "stiffness", *SMALL, "--max-episodes", "5", "--out", str(out)]
    with pytest.raises(SystemExit) as e:
        main(args)
    assert e.value.code == 2
    one_error_line(capsys.readouterr().err, "No space left on device", "chunk-")
    assert not temps(out)
    kept = snapshot(out / "chunks")
    monkeypatch.setattr(store_module.os, "fsync", real)
    main(args)  # returns (exit 0) once the disk has room again
    for name, (data, ino, _) in kept.items():  # chunks written before the failure are reused
        assert (out / "chunks" / name).read_bytes() == data and (out / "chunks" / name).stat().st_ino == ino


# --- read-only directories ----------------------------------------------------------------------------


def test_rerun_of_a_finished_sweep_writes_nothing(tmp_path, monkeypatch):
    out = tmp_path / "sweep"
    first = run_sweep("angle", out, grid=GRID, rules=RULES)
    before = snapshot(out)

    def refuse(*a, **k):
        raise AssertionError("a finished sweep was rewritten")

    monkeypatch.setattr(store_module, "atomic_write", refuse)
    again = run_sweep("angle", out, grid=GRID, rules=RULES)
    assert snapshot(out) == before
    assert (again.end == first.end).all()


def test_read_only_directory_real(tmp_path):
    with tmpfs("4m") as fs:
        out = fs / "res"
        args = ["sweep", "angle", *SMALL, "--max-episodes", "5", "--out", str(out)]
        assert cli(*args).returncode == 0
        before = snapshot(out)
        subprocess.run(["mount", "-o", "remount,ro", str(fs)], check=True)
        r = cli(*args)  # a finished sweep: nothing to write, so it succeeds
        assert r.returncode == 0, r.stderr
        r = cli("sweep", "stiffness", *SMALL, "--max-episodes", "5", "--out", str(fs / "new"))
        assert r.returncode == 2
        one_error_line(r.stderr, "Read-only file system")
        r = cli("baseline", *SMALL, "--out", str(out))
        assert r.returncode in (0, 2)  # unchanged baseline files are not rewritten; new ones cannot be
        if r.returncode == 2:
            one_error_line(r.stderr, "Read-only file system")
        assert snapshot(out) == before


def test_injected_read_only_directory(tmp_path, monkeypatch, capsys):
    real_open = store_module.os.open

    def read_only(path, flags, *a):
        if flags & os.O_CREAT:
            raise OSError(errno.EROFS, os.strerror(errno.EROFS), str(path))
        return real_open(path, flags, *a)

    monkeypatch.setattr(store_module.os, "open", read_only)
    with pytest.raises(SystemExit) as e:
        main(["baseline", *SMALL, "--out", str(tmp_path / "b")])
    assert e.value.code == 2
    one_error_line(capsys.readouterr().err, "baseline", "Read-only file system")
    assert not temps(tmp_path)


# --- temporary files, failed runs, modes ----------------------------------------------------------------


def test_failed_write_removes_its_temporary_file(tmp_path):
    def boom(tmp):
        tmp.write_text("half")
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        atomic_write(tmp_path / "x.json", boom)
    assert list(tmp_path.iterdir()) == []


def test_temporary_files_of_killed_writers_are_removed_by_the_next_run(tmp_path):
    out = tmp_path / "sweep"
    run_sweep("angle", out, grid=GRID, rules=RULES)
    stale = [out / ".fig4a_angle_sweep.png.1a2b3c4d.tmp", out / "chunks" / ".chunk-000000.parquet.0badf00d.tmp"]
    for p in stale:
        p.write_bytes(b"")
    (out / "notes.tmp").write_text("not ours")  # a user's file of the same suffix is left alone
    run_sweep("angle", out, grid=GRID, rules=RULES)
    assert not any(p.exists() for p in stale) and (out / "notes.tmp").exists()


def test_killed_figure_write_leaves_nothing_after_the_next_command(tmp_path):
    out = tmp_path / "b"
    code = ("import os, sys; from pathlib import Path; from slipadapt.results.store import atomic_write\n"
            "atomic_write(Path(sys.argv[1]) / 'baseline.png',\n"
            "             lambda tmp: (tmp.write_bytes(b''), os.kill(os.getpid(), 9)))")
    r = subprocess.run([sys.executable, "-c", code, str(out)])
    assert r.returncode == -9 and len(temps(out)) == 1
    assert cli("baseline", *SMALL, "--out", str(out)).returncode == 0
    assert not temps(out) and (out / "baseline.png").stat().st_size > 0


def test_run_that_fails_before_its_first_chunk_leaves_nothing(tmp_path, monkeypatch):
    def refuse(*a, **k):
        raise InputError("refused")

    monkeypatch.setattr(sweep_module, "run_lifetimes", refuse)
    out = tmp_path / "new" / "sweep"
    with pytest.raises(InputError):
        run_sweep("angle", out, grid=GRID, rules=RULES)
    assert not (tmp_path / "new").exists()


def test_files_honour_the_umask(tmp_path):
    old = os.umask(0o027)
    try:
        run_sweep("angle", tmp_path / "s", grid=GRID, rules=RULES)
    finally:
        os.umask(old)
    modes = {p.name: p.stat().st_mode & 0o777 for p in (tmp_path / "s").rglob("*") if p.is_file()}
    assert modes and set(modes.values()) == {0o640}, modes
    assert LOCK_FILE not in modes  # the lock file goes when the run ends
