import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

import pytest  # noqa: E402

EXPLORER_GRID = {"n_alpha": 6, "n_stiffness": 6}
"""The small study the explorer's tests read (36 starts; every part of a reproduce run and a search sample)."""


@pytest.fixture(scope="session")
def explorer_study(tmp_path_factory):
    """A finished ``reproduce`` directory on a 6 × 6 grid with a 400-pair search, and its explorer.html."""
    from slipadapt.experiments.search import run_search
    from slipadapt.model.grid import Grid
    from slipadapt.results.study_dir import SEARCH_DIR
    from slipadapt.study.explore import explore
    from slipadapt.study.reproduce import reproduce

    out = tmp_path_factory.mktemp("explorer") / "study"
    grid = Grid(**EXPLORER_GRID)
    reproduce(out, grid=grid, calibrate=False)
    run_search(out / SEARCH_DIR, grid=grid, sample=400, seed=3)
    explore(out)
    return out
