"""Every code example in the documentation runs (issue 17), so that none goes stale.

The pages are the README and every Markdown file of the documentation site
(``docs/``). Their fenced blocks are run in order, one namespace per page, in a
scratch directory holding a copy of ``examples/``:

* ``python`` blocks, and the ``.. plot::`` directives (in ``{eval-rst}`` blocks)
  that draw the getting-started figures: as doctests where they hold ``>>>`` (the printed output is
  compared), as scripts otherwise;
* ``console`` blocks: each ``$ slipadapt …`` line runs the real command line, and
  the lines after it must match what it prints (``...`` matches anything, and
  an elapsed time "in 0.29 s" matches any time); a command shown refusing its
  input ("slipadapt: error: …") must exit with status 2;
* ``slipadapt`` commands inside ``bash`` blocks, and every command of a block
  marked ``<!-- docs-test: parse-only … -->`` (the whole study, a campaign: minutes
  to hours), are checked against the command line's own parser: the command
  and every option must exist and every value must convert. The marker says why.

Shell lines that are not slipadapt (``pip``, ``pytest``, ``dask``) set up an
environment; ``.ci/run`` runs the README's two and ``tests/test_project.py``
checks that it does.
"""

from __future__ import annotations

import doctest
import re
import shlex
import shutil
import textwrap
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
PAGES = [ROOT / "README.md", ROOT / "CHANGELOG.md", *sorted(p for p in DOCS.rglob("*.md") if "_build" not in p.parts
                                     and "generated" not in p.parts)]
PARSE_ONLY = "<!-- docs-test: parse-only: "
KINDS = {"python", "console", "bash", "sh", "text", "", "bibtex", "json", "toml", "{toctree}", "{include}",
         "{eval-rst}"}
"""The kinds of fenced block the pages may hold; any other kind fails, rather than go unread."""
RST = (".. plot::\n", ".. autosummary::", ".. py:data::")
"""What an ``{eval-rst}`` block may hold: a figure drawn by its code, or the API reference's tables."""
FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE
ELAPSED = re.compile(r"\bin \d+(\.\d+)? s\b")


@dataclass(frozen=True)
class Block:
    """One fenced block of a page: its info string, first line (1-based), text and marker."""

    info: str
    line: int
    text: str
    parse_only: bool


def blocks(page: Path) -> list[Block]:
    """The fenced blocks of ``page`` in order, indented ones (in a list) dedented.

    A fence is three or more backticks or tildes; it closes on the same fence at the same indent.
    """
    lines = page.read_text(encoding="utf-8").split("\n")
    out, i = [], 0
    while i < len(lines):
        m = re.match(r"^( *)(`{3,}|~{3,})\s*(\S*)", lines[i])
        if m:
            indent, fence, info = m.groups()
            end = next(j for j in range(i + 1, len(lines)) if lines[j].rstrip() == indent + fence)
            before = next((lines[j] for j in range(i - 1, -1, -1) if lines[j].strip()), "").strip()
            marked = before.startswith(PARSE_ONLY) and len(before) > len(PARSE_ONLY) + len(" -->")
            text = textwrap.dedent("\n".join(lines[i + 1:end]))
            out.append(Block(info, i + 1, text, marked))
            i = end
        i += 1
    return out


def python_code(block: Block) -> str:
    """The code of a ``python`` block, or of a ``.. plot::`` directive in an ``{eval-rst}`` block.

    A plot directive must hold its code: one that names a script file would run nothing here.
    """
    if block.info != "{eval-rst}":
        return block.text
    lines = block.text.split("\n")[1:]
    while lines and (lines[0].strip().startswith(":") or not lines[0].strip()):
        lines.pop(0)
    return textwrap.dedent("\n".join(lines))


def is_python(block: Block) -> bool:
    return block.info == "python" or (block.info == "{eval-rst}" and block.text.startswith(".. plot::"))


def shell_commands(block: Block) -> list[tuple[list[str], str | None]]:
    """(argv, expected output or None) of each slipadapt command of a shell block."""
    text = block.text.replace("\\\n", " ")
    if block.info == "console":
        out, current = [], None
        for line in text.split("\n"):
            if line.startswith("$ "):
                current = [line[2:], []]
                out.append(current)
            elif current is not None:
                current[1].append(line)
        commands = [(cmd, "\n".join(want).strip()) for cmd, want in out]
    else:
        commands = [(line, None) for line in text.split("\n")]
    found = []
    for line, want in commands:
        for part in re.split(r"&&|\|\||;|\|", line):
            words = shlex.split(part, comments=True)
            if words and words[0] == "slipadapt":
                found.append((words[1:], want))
            elif words and block.info == "console":
                raise AssertionError(f"a console example runs {words[0]!r}: only slipadapt commands are run here")
    return found


def check_parses(argv: list[str]) -> None:
    """Parse ``argv`` with the command line's own parser, as ``slipadapt`` would, without running it."""
    import click

    from slipadapt.cli import cli

    assert argv, "a bare `slipadapt` example"
    if argv[0] in ("--version", "--help", "-h"):
        return
    ctx = click.Context(cli, info_name="slipadapt")
    command = cli.get_command(ctx, argv[0])
    assert command is not None, f"no command {argv[0]!r}"
    with command.make_context(argv[0], argv[1:], parent=ctx):
        pass


def run_command(argv: list[str], capsys, status: int = 0) -> str:
    """Run ``slipadapt argv`` in this process as the console script does; its stdout and stderr.

    The command must exit with ``status``: 2 where the page shows it refusing bad input.
    """
    from slipadapt.cli import main

    code = 0
    try:
        main(list(argv))
    except SystemExit as e:
        code = e.code or 0
    captured = capsys.readouterr()
    assert code == status, f"slipadapt {shlex.join(argv)} exited {code}, not {status}: {captured.err}"
    return captured.out + captured.err


def check_output(argv, want: str, got: str) -> None:
    want, got = ELAPSED.sub("in <t> s", want), ELAPSED.sub("in <t> s", got.strip())
    assert doctest.OutputChecker().check_output(want + "\n", got + "\n", FLAGS), (
        f"slipadapt {shlex.join(argv)} printed\n{got}\ninstead of\n{want}")


def run_python(code: str, name: str, line: int, globs: dict) -> None:
    if ">>>" in code:
        test = doctest.DocTestParser().get_doctest(code, globs, name, name, line - 1)
        runner = doctest.DocTestRunner(optionflags=FLAGS)
        report = []
        runner.run(test, out=report.append, clear_globs=False)
        assert not runner.failures, "".join(report)
        globs.update(test.globs)  # a DocTest runs in a copy; later blocks of the page see its names
    else:
        exec(compile("\n" * line + code, name, "exec"), globs)


def run_page(page: Path, name: str, capsys) -> None:
    """Run every block of ``page`` in the current directory, in one namespace."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    globs = {"__name__": "__docs__"}
    try:
        for block in blocks(page):
            where = f"{name}:{block.line}"
            assert block.info in KINDS, f"{where}: a block of kind {block.info!r} would not be run"
            assert block.info != "{eval-rst}" or block.text.startswith(RST), f"{where}: an {{eval-rst}} not run"
            if is_python(block):
                if block.parse_only:
                    compile(python_code(block), name, "exec")
                else:
                    run_python(python_code(block), name, block.line, globs)
            elif block.info in ("console", "bash", "sh"):
                for argv, want in shell_commands(block):
                    check_parses(argv)
                    if block.info == "console" and not block.parse_only:
                        refused = bool(want) and want.startswith("slipadapt: error:")
                        got = run_command(argv, capsys, 2 if refused else 0)
                        if want:
                            check_output(argv, want, got)
    finally:
        plt.close("all")


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_example_of_the_page_runs(page, tmp_path, monkeypatch, capsys):
    shutil.copytree(ROOT / "examples", tmp_path / "examples")
    monkeypatch.chdir(tmp_path)
    run_page(page, page.relative_to(ROOT).as_posix(), capsys)


@pytest.mark.parametrize("text", [
    "```pycon\n>>> 1 + 1\n3\n```\n",
    "```{eval-rst}\n.. plot:: figure.py\n```\n",
    "```{eval-rst}\n.. code-block:: python\n\n   1 / 0\n```\n",
    "```console\n$ python examples/first_study.py\n```\n",
    "- a list\n\n  ~~~python\n  1 / 0\n  ~~~\n",
    PARSE_ONLY.rstrip(": ") + " -->\n```python\n1 / 0\n```\n",
], ids=["unknown-kind", "plot-of-a-file", "other-rst", "not-slipadapt", "indented-tilde-fence", "no-reason"])
def test_an_example_that_would_go_unrun_fails(text, tmp_path, monkeypatch, capsys):
    page = tmp_path / "page.md"
    page.write_text("# A page\n\n" + text)
    monkeypatch.chdir(tmp_path)
    with pytest.raises((AssertionError, ZeroDivisionError)):
        run_page(page, "page.md", capsys)


def test_docstring_examples_run():
    """Examples in the package's docstrings (the API reference shows them) run as doctests."""
    import importlib
    import pkgutil

    import slipadapt

    finder, runner = doctest.DocTestFinder(exclude_empty=True), doctest.DocTestRunner(optionflags=FLAGS)
    names = [m.name for m in pkgutil.walk_packages(slipadapt.__path__, "slipadapt.") if not m.name.endswith("__main__")]
    assert len(names) > 80
    for name in names:
        for test in finder.find(importlib.import_module(name)):
            runner.run(test)
    assert runner.failures == 0


def test_the_runner_reads_every_kind_of_block(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("text\n\n```python\n>>> 1 + 1\n2\n```\n\n" + PARSE_ONLY + ": an hour -->\n"
                    "```console\n$ slipadapt reproduce --out R   # the study\n```\n\n"
                    "```{eval-rst}\n.. plot::\n   :include-source: true\n\n   x = 1\n```\n\n"
                    "```bash\npip install . && slipadapt episode \\\n  --alpha 68 --stiffness 2e4\n```\n")
    got = blocks(page)
    assert [(b.info, b.line, b.parse_only) for b in got] == [
        ("python", 3, False), ("console", 9, True), ("{eval-rst}", 13, False), ("bash", 20, False)]
    assert shell_commands(got[1]) == [(["reproduce", "--out", "R"], "")]
    assert is_python(got[2]) and python_code(got[2]) == "x = 1"
    assert shell_commands(got[3]) == [(["episode", "--alpha", "68", "--stiffness", "2e4"], None)]


@pytest.mark.parametrize("argv", [["episode", "--alpha", "68", "--stifness", "2e4"], ["episodes"],
                                  ["episode", "--alpha", "steep", "--stiffness", "2e4"]])
def test_a_stale_command_fails_the_parse_check(argv):
    import click

    with pytest.raises((click.UsageError, AssertionError)):
        check_parses(argv)


def test_a_wrong_output_or_doctest_fails():
    with pytest.raises(AssertionError):
        check_output(["episode"], "stable after 10.000 s, distance D = 51.7253 m",
                     "stable after 10.000 s, distance D = 51.7254 m")
    check_output(["baseline"], "60 of 1600 stable in 0.290 s", "60 of 1600 stable in 1.5 s")
    with pytest.raises(AssertionError):
        run_python(">>> 1 + 1\n3\n", "page.md", 1, {})
