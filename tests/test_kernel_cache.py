"""The compiled-kernel cache is keyed by the kernels' sources, so no edit can leave stale code in use."""

import numba

import slipadapt.kernels as kernels


def test_the_cache_directory_follows_every_compiled_source(tmp_path, monkeypatch):
    assert numba.config.CACHE_DIR == kernels._cache_dir()
    names = {p.name for p in kernels._COMPILED}
    assert {"lanes.py", "learning.py", "flight.py", "memo.py", "descent.py", "euler.py", "layout.py",
            "status.py", "interpretation.py", "params.py"} <= names
    source = tmp_path / "kernel.py"
    source.write_text("x = 1\n")
    monkeypatch.setattr(kernels, "_COMPILED", [source])
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "cache"))
    before = kernels._cache_dir()
    assert before.startswith(str(tmp_path / "cache"))
    source.write_text("x = 2\n")
    assert kernels._cache_dir() != before
    source.write_text("x = 1\n")
    assert kernels._cache_dir() == before
    monkeypatch.delenv("NUMBA_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert kernels._cache_dir().startswith(str(tmp_path / "xdg" / "slipadapt" / "numba"))
