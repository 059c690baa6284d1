"""What a researcher needs to use and cite slipadapt agrees with itself (issue 17).

One version, written in ``src/slipadapt/_version.py``, is the one that the package,
``slipadapt --version``, stored results, ``CITATION.cff`` and ``CHANGELOG.md`` give;
the licence is BSD-3-Clause everywhere it is named; the README cites the paper and
links the documentation site. ``.ci/publish`` builds and installs the wheel.
"""

import re
import subprocess
import sys
import tomllib
from pathlib import Path

import slipadapt
from slipadapt.results.provenance import provenance

ROOT = Path(__file__).resolve().parents[1]
TITLE = "Adapting stiffness and attack angle through trial and error to increase self-stability in locomotion"


def cff() -> dict[str, str]:
    """The top-level ``key: value`` lines of CITATION.cff (its scalar fields)."""
    fields = {}
    for line in (ROOT / "CITATION.cff").read_text(encoding="utf-8").splitlines():
        m = re.match(r'^([a-z-]+): *"?([^"\n]*)"?$', line)
        if m and m.group(2):
            fields[m.group(1)] = m.group(2)
    return fields


def changelog_releases() -> list[tuple[str, str]]:
    """(version, date) of each release in CHANGELOG.md, newest first."""
    text = (ROOT / "CHANGELOG.md").read_text(encoding="utf-8")
    return re.findall(r"^## (\d+\.\d+\.\d+\S*) - (\d{4}-\d\d-\d\d)$", text, re.M)


def test_one_version_everywhere():
    version = slipadapt.__version__
    assert re.fullmatch(r"\d+\.\d+\.\d+", version)
    assert provenance()["slipadapt_version"] == version
    out = subprocess.run([sys.executable, "-m", "slipadapt", "--version"], capture_output=True, text=True)
    assert out.returncode == 0 and out.stdout.strip() == f"slipadapt, version {version}"
    assert cff()["version"] == version
    newest, date = changelog_releases()[0]
    assert newest == version and cff()["date-released"] == date


def test_the_version_is_written_once():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert "version" not in project["project"] and "version" in project["project"]["dynamic"]
    assert project["tool"]["setuptools"]["dynamic"]["version"] == {"attr": "slipadapt._version.__version__"}
    hits = [p for p in (ROOT / "src").rglob("*.py") if f'"{slipadapt.__version__}"' in p.read_text()]
    assert hits == [ROOT / "src" / "slipadapt" / "_version.py"]


def test_the_licence_is_bsd_3_clause_everywhere():
    assert (ROOT / "LICENSE").read_text().startswith("BSD 3-Clause License")
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert project["license"] == "BSD-3-Clause" and project["license-files"] == ["LICENSE"]
    assert cff()["license"] == "BSD-3-Clause"
    assert "BSD-3-Clause" in (ROOT / "README.md").read_text()


def test_the_metadata_is_complete():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    for key in ("description", "readme", "requires-python", "authors", "keywords", "classifiers"):
        assert project[key], key
    tested = f"Programming Language :: Python :: {sys.version_info.major}.{sys.version_info.minor}"
    assert tested in project["classifiers"]
    assert {"test", "docs", "dev"} <= set(project["optional-dependencies"])


def test_citation_file_has_what_cff_requires():
    text = (ROOT / "CITATION.cff").read_text(encoding="utf-8")
    fields = cff()
    assert fields["cff-version"] == "1.2.0" and fields["type"] == "software"
    assert fields["title"].startswith("slipadapt") and "message" in text and "\nauthors:\n  - name: " in text


def test_readme_cites_the_paper_and_links_the_site():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    cite = " ".join(readme[readme.index("## How to cite"):].split())
    assert TITLE in cite and "CITATION.cff" in cite
    assert f"version {slipadapt.__version__}" in cite and f"version = {{{slipadapt.__version__}}}" in cite
    paper = (ROOT.parent / "shared" / "paper")
    if paper.is_dir():  # the copy the study was built from: its title is the one cited
        assert any(TITLE in p.read_text(encoding="utf-8", errors="replace") for p in paper.iterdir())
    assert "docs/_build/html/index.html" in readme and "sphinx-build -W" in readme


def test_ci_builds_the_wheel_and_the_site():
    ci = (ROOT / ".ci" / "run").read_text()
    publish = (ROOT / ".ci" / "publish").read_text()
    assert ".ci/publish" in ci
    for step in ("python -m build", "slipadapt\" --version", "episode --alpha 68 --stiffness 20000",
                 "reproduce --out R", "sphinx-build -W --keep-going"):
        assert step in publish, step
