"""The package's layers (docs/architecture.md): imports run downward only, results never need a kernel."""

import ast
import re
import subprocess
import sys
from pathlib import Path

import pytest

import slipadapt

PACKAGE = Path(slipadapt.__file__).resolve().parent
ROOT = PACKAGE.parents[1]

BELOW = {
    "_version": set(),
    "errors": set(),
    "model": {"errors"},
    "kernels": {"model", "errors"},
    "results": {"model", "errors"},
    "simulation": {"kernels", "results", "model", "errors"},
    "experiments": {"simulation", "results", "model", "errors"},
    "study": {"experiments", "simulation", "results", "model", "errors"},
    "cli": {"study", "experiments", "simulation", "results", "model", "errors"},
}
READERS = {"study/report.py", "study/figures.py", "study/document.py", "study/report_dynamics.py",
           "study/figures_dynamics.py", "study/explorer.py", "study/explorer_data.py"}
"""Modules that read stored results only: they may not reach a kernel, however indirectly."""


def layer(path: Path) -> str:
    rel = path.relative_to(PACKAGE)
    return rel.parts[0] if len(rel.parts) > 1 else rel.stem


def imported_layers(path: Path):
    """(line, layer) of every slipadapt module that ``path`` imports, at any depth of its code."""
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = path.parent
                for _ in range(node.level - 1):
                    base = base.parent
                parts = (base.relative_to(PACKAGE).parts + tuple((node.module or "").split(".")))
                parts = tuple(p for p in parts if p)
            elif node.module and node.module.split(".")[0] == "slipadapt":
                parts = tuple(node.module.split(".")[1:])
            else:
                continue
            if not parts:  # from . import x, inside the package root
                parts = (node.names[0].name,)
            yield node.lineno, parts[0]
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == "slipadapt" and "." in alias.name:
                    yield node.lineno, alias.name.split(".")[1]


MODULES = sorted(p for p in PACKAGE.rglob("*.py") if p.name not in ("__main__.py",) and p != PACKAGE / "__init__.py")


@pytest.mark.parametrize("path", MODULES, ids=lambda p: p.relative_to(PACKAGE).as_posix())
def test_imports_run_downward_only(path):
    own = layer(path)
    allowed = BELOW[own] | {own, "_version"}  # the version is a constant every layer may read
    if path.relative_to(PACKAGE).as_posix() in READERS:
        allowed = {"results", "model", "errors", "study", "_version"}
    for line, target in imported_layers(path):
        assert target in allowed, f"{path.relative_to(PACKAGE)}:{line} imports from {target}"


def test_readers_import_only_other_readers_within_the_study():
    for rel in READERS:
        for node in ast.walk(ast.parse((PACKAGE / rel).read_text())):
            if isinstance(node, ast.ImportFrom) and node.level == 1:
                assert f"study/{node.module}.py" in READERS, (rel, node.module)


def test_every_module_says_what_it_holds():
    for path in PACKAGE.rglob("*.py"):
        if path.name == "__main__.py":
            continue
        doc = ast.get_docstring(ast.parse(path.read_text()))
        assert doc and len(doc.split()) >= 6, path.relative_to(PACKAGE)


def test_reading_results_and_writing_the_report_never_import_a_kernel(tmp_path):
    code = """
import sys
import slipadapt
from slipadapt import load_sweep, load_baseline, load_search, load_combinations, load_fig5, SweepResult
import slipadapt.study.report, slipadapt.study.figures, slipadapt.study.explorer, slipadapt.study.explorer_data
bad = sorted(m for m in sys.modules if m == "numba" or m.startswith(("numba.", "slipadapt.kernels",
                                                                      "slipadapt.simulation")))
print(bad)
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert r.stdout.strip() == "[]"


def test_the_public_api_is_flat_and_covers_the_readme_and_docs():
    for name in slipadapt.__all__:
        assert getattr(slipadapt, name) is not None
    used = set()
    for page in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        for block in re.findall(r"```python\n(.*?)```", page.read_text(), re.S):
            for names in re.findall(r"from slipadapt import \(?([^)\n]*(?:\n[^)\n]*)*?)\)?\n", block):
                used |= {n.strip() for n in names.replace("\n", ",").split(",") if n.strip()}
            assert "from slipadapt." not in block, f"{page.name}: examples import from slipadapt itself"
    assert used and used <= set(slipadapt.__all__), used - set(slipadapt.__all__)
    with pytest.raises(AttributeError):
        slipadapt.no_such_name  # noqa: B018
