"""``slipadapt explore`` (issue 16): the interactive explorer of a reproduce directory, ``explorer.html``.

The page shows what the directory stores: every rule set's map from the
sweeps, Table 3's pairs, the search where it ran, and the studies of
issues 7–10 where their results exist. Two things are not stored and are
computed here, with the stored settings (constants, integrator, reading):

* every episode of the lifetimes of the *featured* learners (the best
  ``lifetimes`` rule sets of each sweep, the paper's Tables 1–2, Table 3's
  pairs and the search's best pairs), so that a click on a start shows its
  lifetime. Each is checked against the stored outcome of every start;
* the maps of the search's best ``search_maps`` pairs, checked against
  their stored success counts.

A disagreement means the stored results were made by other code or other
settings, and is refused rather than shown.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import InputError, SlipadaptError, quote_path
from ..model import paper
from ..model.status import LifetimeEnd
from ..results.provenance import package_version, provenance
from ..results.study_dir import (
    BASELINE_DIR,
    COMBINE_DIR,
    DYNAMICS_DIR,
    ENVIRONMENT_DIR,
    EXPLORER,
    FIG5_ANIMATIONS,
    FIG5_DIR,
    LEARNERS_DIR,
    ROBUSTNESS_DIR,
    SEARCH_DIR,
    SWEEP_DIRS,
    missing_parts,
)
from . import explorer_data as data

LIFETIMES = 10
"""Default number of best rule sets per sweep whose lifetimes the page holds episode by episode."""
SEARCH_MAPS = 100
"""Default number of the search's best pairs whose maps the page holds."""
SEARCH_LIFETIMES = 10
"""Of those, how many hold every episode of every lifetime."""
LOG_BYTES = 64e6
"""Memory for the episode logs of one kernel call (10 learners × 1600 starts × 100 episodes ≈ 64 MB)."""


class Disagreement(SlipadaptError):
    """The lifetimes run again do not reproduce a stored result."""


def _logs(pairs, first, interp) -> list:
    """Run ``pairs`` (a list of (angle rule or None, stiffness rule or None)) with every episode kept; returns
    (end, episodes, log) of each, in order. Learners of one kind (angle, stiffness or both) share kernel calls."""
    from ..simulation.engine import RulePairs, run_lifetimes

    results = [None] * len(pairs)
    kinds: dict[tuple[bool, bool], list[int]] = {}
    for n, (a, s) in enumerate(pairs):
        kinds.setdefault((a is not None, s is not None), []).append(n)
    zero = np.zeros(5)
    per_learner = first.alpha0.size * interp.max_episodes * 5 * 8
    batch = max(1, int(LOG_BYTES // per_learner))
    for (angle, stiffness), members in kinds.items():
        for i in range(0, len(members), batch):
            chunk = members[i:i + batch]
            learner = RulePairs(np.array([pairs[n][0].as_array() if angle else zero for n in chunk]),
                                np.array([pairs[n][1].as_array() if stiffness else zero for n in chunk]),
                                angle, stiffness)
            out = run_lifetimes(learner, first, interp, logs=True)
            for j, n in enumerate(chunk):
                results[n] = (out.end[j], out.episodes[j], out.log[j])
    return results


def _check(name: str, end, episodes, stored_end, stored_episodes=None) -> None:
    bad = np.flatnonzero(end != stored_end)
    if stored_episodes is not None:
        bad = np.union1d(bad, np.flatnonzero(episodes != stored_episodes))
    if bad.size:
        raise Disagreement(f"the lifetimes of {name} run again differ from the stored ones at {bad.size} starts "
                           f"(first: start {int(bad[0])}); the results were made by other code or settings "
                           f"(this is slipadapt {package_version()}): run `slipadapt reproduce` again")


def featured_rules(sweep, n: int, table) -> list[int]:
    """Rule indices whose lifetimes the page holds: the ``n`` best of ``sweep`` and the paper's ``table``."""
    index = {r: i for i, r in enumerate(sweep.rules)}
    chosen = [int(i) for i in sweep.ranking()[:n]]
    chosen += [index[r] for r, _ in table if r in index and index[r] not in chosen]
    return chosen


def _sections(out: Path) -> dict:
    from ..results.gaits import load_gaits
    from ..results.robustness import SUMMARY as ROBUSTNESS_SUMMARY
    from ..results.store import read_json

    sections = {"robustness": None, "environment": None, "learners": None, "gaits": None}
    if (out / ROBUSTNESS_DIR / ROBUSTNESS_SUMMARY).is_file():
        sections["robustness"] = data.robustness_block(read_json(out / ROBUSTNESS_DIR / ROBUSTNESS_SUMMARY))
    if (out / ENVIRONMENT_DIR / "environment.json").is_file():
        sections["environment"] = data.environment_block(read_json(out / ENVIRONMENT_DIR / "environment.json"))
    if (out / LEARNERS_DIR / "learners.json").is_file():
        sections["learners"] = data.learners_block(read_json(out / LEARNERS_DIR / "learners.json"))
    if (out / DYNAMICS_DIR / "gaits.parquet").is_file():
        summary = read_json(out / DYNAMICS_DIR / "gaits.json") if (out / DYNAMICS_DIR / "gaits.json").is_file() \
            else None
        sections["gaits"] = data.gaits_block(load_gaits(out / DYNAMICS_DIR), summary)
    return sections


def check_explorable(out: Path) -> None:
    """Refuse a directory that does not hold a finished reproduce run (one line, before anything runs)."""
    out = Path(out)
    if not out.is_dir():
        raise InputError(f"{quote_path(out)} is not a directory written by `slipadapt reproduce`")
    missing = missing_parts(out)
    if missing:
        what = "holds no stored results of a" if not (out / BASELINE_DIR).is_dir() else "is not a finished"
        raise InputError(f"{quote_path(out)} {what} `slipadapt reproduce` run (missing: {', '.join(missing)})")


def search_maps(result, first, interp, n: int) -> dict[int, np.ndarray]:
    """The maps (LifetimeEnd codes per start) of the ``n`` best pairs of the stored search ``result``, best
    first, run again and checked against the stored success counts and the maps the search keeps."""
    from ..results.search import pair_rules
    from ..simulation.engine import RulePairs, run_lifetimes

    order = [int(i) for i in result.ranking()[:n]]
    pairs = [int(result.pair[i]) for i in order]
    maps = {}
    for start in range(0, len(pairs), 100):
        chunk = pairs[start:start + 100]
        rules = [pair_rules(p) for p in chunk]
        learner = RulePairs(np.array([a.as_array() for a, _ in rules]), np.array([s.as_array() for _, s in rules]),
                            True, True)
        outcome = run_lifetimes(learner, first, interp)
        maps.update({p: outcome.end[j] for j, p in enumerate(chunk)})
    for n_, (i, p) in enumerate(zip(order, pairs)):
        count = int((maps[p] == int(LifetimeEnd.SUCCESS)).sum())
        kept = result.top_end[n_] if n_ < result.top_end.shape[0] else None
        if count != int(result.successes[i]) or (kept is not None and not np.array_equal(kept, maps[p])):
            a, s = pair_rules(p)
            raise Disagreement(f"the pair [{a}] + [{s}] run again succeeds from {count} starts, the stored "
                               f"search from {int(result.successes[i])}; the results were made by other code or "
                               f"settings: run the search again")
    return maps


def build_payload(out: Path, lifetimes: int = LIFETIMES, search_maps_n: int = SEARCH_MAPS) -> dict:
    """Everything ``explorer.html`` shows, from the results stored in ``out`` (see the module's docstring)."""
    from ..model.rules import all_rule_sets
    from ..results.baseline import load_baseline
    from ..results.combine import load_combinations
    from ..results.search import load_search, pair_rules, search_state
    from ..results.sweep import load_sweep
    from ..simulation.engine import FirstEpisodes

    out = Path(out)
    check_explorable(out)
    base = load_baseline(out / BASELINE_DIR)
    sweeps = {p: load_sweep(out / d) for p, d in SWEEP_DIRS.items()}
    comb = load_combinations(out / COMBINE_DIR)
    every = [str(r) for r in all_rule_sets()]
    for p, sweep in sweeps.items():
        if [str(r) for r in sweep.rules] != every:
            raise InputError(f"the {p} sweep in {quote_path(out / SWEEP_DIRS[p])} does not hold the 800 rule sets "
                             "in the order of `slipadapt sweep`; run `slipadapt reproduce` again")
    first_sweep = sweeps["angle"]
    interp, params, grid = first_sweep.interpretation, first_sweep.params, first_sweep.grid
    first = FirstEpisodes.run(grid, params, first_sweep.integrator)

    tables = {"angle": paper.TABLE1, "stiffness": paper.TABLE2}
    jobs = []  # (key, angle rule, stiffness rule, stored end, stored episodes)
    for p, sweep in sweeps.items():
        for i in featured_rules(sweep, lifetimes, tables[p]):
            rule = sweep.rules[i]
            jobs.append((f"{p}/{i}", rule if p == "angle" else None, rule if p == "stiffness" else None,
                         sweep.end[i], sweep.episodes[i]))
    index = {str(r): i for i, r in enumerate(sweeps["angle"].rules)}
    for i, c in enumerate(comb.combinations):
        key = f"pair/{index[str(c.angle_rule)]}/{index[str(c.stiffness_rule)]}"
        if key not in {j[0] for j in jobs}:
            jobs.append((key, c.angle_rule, c.stiffness_rule, comb.end[i], None))

    pool = data.Pool()
    search = None
    if search_state(out / SEARCH_DIR)[0] == "finished":
        result = load_search(out / SEARCH_DIR)
        maps = search_maps(result, first, interp, search_maps_n)
        for n, p in enumerate(maps):
            if n >= SEARCH_LIFETIMES:
                break
            a, s = pair_rules(p)
            key = f"pair/{index[str(a)]}/{index[str(s)]}"
            if key not in {j[0] for j in jobs}:
                jobs.append((key, a, s, maps[p], None))
        search = data.search_block(result, maps, pool)

    logs = {}
    for (key, a, s, stored_end, stored_episodes), (end, episodes, log) in zip(
            jobs, _logs([(j[1], j[2]) for j in jobs], first, interp)):
        _check(key, end, episodes, stored_end, stored_episodes)
        logs[key] = data.lifetime_block(episodes, log, pool)

    links = {"report": "report.html" if (out / "report.html").is_file() else None,
             "animations": [{"label": f"Fig. 5{tag.upper()}", "href": f"{FIG5_DIR}/{name}"}
                            for tag, name in FIG5_ANIMATIONS.items() if (out / FIG5_DIR / name).is_file()]}
    return {
        "format": data.PAYLOAD_FORMAT,
        "meta": provenance(params=params, interpretation=interp, integrator=first_sweep.integrator,
                           source=out.name),
        "grid": data.grid_block(grid), "paper": data.paper_block(), "baseline": data.baseline_block(base),
        "sweeps": {p: data.sweep_block(s, tables[p], pool) for p, s in sweeps.items()},
        "combine": data.combine_block(comb), "search": search, "lifetimes": logs,
        "pool": pool.blocks,
        "sections": _sections(out), "links": links,
        "commands": {"lifetime": data.lifetime_options(interp, params, first_sweep.integrator),
                     "environment": not params.environment.is_default},
    }


def explore(out: Path, lifetimes: int = LIFETIMES, search_maps: int = SEARCH_MAPS) -> Path:
    """Write ``out/explorer.html`` from the results stored in the reproduce directory ``out``; returns its path.

    Everything is computed and checked before the file is written, which is atomic: a refused run leaves
    the directory as it was.
    """
    from ..results.lock import locked
    from ..results.store import StorageError, temp_path

    out = Path(out)
    check_explorable(out)
    probe = temp_path(out / EXPLORER)
    try:
        probe.touch(exist_ok=False)
        probe.unlink()
    except OSError as e:
        raise StorageError(f"cannot write into {quote_path(out)}: {e.strerror or e}") from None
    with locked(out):
        return write_explorer(out, lifetimes, search_maps)


def write_explorer(out: Path, lifetimes: int = LIFETIMES, search_maps: int = SEARCH_MAPS) -> Path:
    """Build and write ``out/explorer.html`` (for a caller that holds ``out`` locked: ``reproduce``)."""
    from ..results.store import write_bytes
    from .explorer import render

    page = render(build_payload(Path(out), lifetimes, search_maps_n=search_maps))
    return write_bytes(Path(out) / EXPLORER, page.encode("utf-8"))
