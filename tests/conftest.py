import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

import pytest  # noqa: E402

EXPLORER_GRID = {"n_alpha": 6, "n_stiffness": 6}
"""The small study the explorer's tests read (36 starts; every part of a reproduce run and a search sample)."""
EXPLORER_SECTIONS = (
    ["gaits", "--out", "{out}/dynamics", "--n-alpha", "12", "--n-stiffness", "12", "--samples", "20", "--no-overlay"],
    ["robustness", "--out", "{out}/robustness", "--conditions", "paper,exact", "--n-alpha", "3", "--n-stiffness", "3"],
    ["environment", "--out", "{out}/environment", "--seeds", "1", "--n-alpha", "3", "--n-stiffness", "3"],
    ["learners", "--out", "{out}/learners", "--families", "paper", "--methods", "random", "--seeds", "1",
     "--budget", "2"],
)
"""Small runs of the studies of issues 7–10, so that every tab of the explorer has real results to show."""


def _main(argv):
    from slipadapt.cli import main

    try:
        main(argv)
    except SystemExit as e:
        assert e.code in (0, None), (argv, e.code)


@pytest.fixture(scope="session")
def explorer_study(tmp_path_factory):
    """A finished ``reproduce`` directory on a 6 × 6 grid with a 400-pair search and small runs of every
    optional study, and its explorer.html. Tests that rewrite the page work on a copy."""
    from slipadapt.experiments.search import run_search
    from slipadapt.model.grid import Grid
    from slipadapt.results.study_dir import SEARCH_DIR
    from slipadapt.study.explore import explore
    from slipadapt.study.reproduce import reproduce

    out = tmp_path_factory.mktemp("explorer") / "study"
    grid = Grid(**EXPLORER_GRID)
    reproduce(out, grid=grid, calibrate=False)
    run_search(out / SEARCH_DIR, grid=grid, sample=400, seed=3)
    for argv in EXPLORER_SECTIONS:
        _main([a.format(out=out) for a in argv])
    explore(out)
    return out
