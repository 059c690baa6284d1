"""The compiled-kernel cache is keyed by the kernels' sources, so no edit can leave stale code in use."""

import ast
from pathlib import Path

import numba

import slipadapt.kernels as kernels

PACKAGE = Path(kernels.__file__).resolve().parent.parent


def test_the_cache_directory_follows_every_compiled_source(tmp_path, monkeypatch):
    assert numba.config.CACHE_DIR == kernels._cache_dir()
    names = {p.relative_to(PACKAGE).as_posix() for p in kernels._COMPILED}
    assert {"kernels/lanes.py", "kernels/learning.py", "kernels/flight.py", "kernels/memo.py",
            "kernels/descent.py", "kernels/euler.py", "kernels/exact.py", "kernels/layout.py",
            "model/status.py", "model/interpretation.py", "model/params.py", "model/integrators.py",
            "errors.py"} <= names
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


def test_sources_in_sub_folders_are_covered(tmp_path):
    for rel in ("kernels/__init__.py", "kernels/ground/profiles.py", "model/a/b/wear.py", "errors.py",
                "simulation/engine.py"):
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text("")
    found = {p.relative_to(tmp_path).as_posix() for p in kernels.compiled_sources(tmp_path)}
    assert found == {"kernels/__init__.py", "kernels/ground/profiles.py", "model/a/b/wear.py", "errors.py"}


def test_kernels_import_nothing_outside_the_hashed_sources():
    # a kernel that imported from another layer would compile code the cache key does not cover
    hashed = {p.resolve() for p in kernels._COMPILED}
    for path in (PACKAGE / "kernels").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level > 0:
                base = path.parent
                for _ in range(node.level - 1):
                    base = base.parent
                target = base.joinpath(*(node.module or "").split("."))
                candidates = [target.with_suffix(".py"), target / "__init__.py"]
                assert any(c.resolve() in hashed for c in candidates), (path.name, node.module)
