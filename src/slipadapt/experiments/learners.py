"""The learner campaign: every family × every method × seeds, judged on starts they never saw (issue 14).

Each (family, method, seed) is one optimisation run on the training grid
(:func:`~slipadapt.experiments.optimize.optimize`, resumable), in
``OUT/runs/FAMILY-METHOD-seedS``. For each (family, method) the run with the
best training rate gives the learner reported (ties: the lowest seed); for
each family, the best of those by training rate. The choice never looks at
a held-out start. Each reported learner, and the paper's own (Tables 1 and
2, Fig. 7, the best pair of the 640,000-pair search), is then scored on the
training grid and on the held-out starts (the 39 × 39 cell midpoints and
4000 uniform random starts, :data:`~slipadapt.model.startset.HELD_OUT`)
under Euler at 1 ms and under ``exact``. ``learners.json`` holds it all.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from ..model import paper
from ..model.families import FAMILIES
from ..model.integrators import EULER, EXACT
from ..model.presets import PRESETS, paper_values, preset
from ..model.startset import HELD_OUT, StartSet
from ..results.provenance import provenance
from ..results.store import make_dir, read_json, write_json
from .evaluate import score
from .optimize import METHODS, Settings, optimize

RESULT = "learners.json"
GOAL = 97.0
"""Issue 14's goal: a held-out success rate of at least 97% under both integrators."""
PAPER_PRESETS = ("paper-table1", "paper-table2", "paper-fig7", "search-best")
"""The paper's learners shipped as presets."""


def paper_learners() -> list[tuple[str, str, dict]]:
    """(name, source, ``paper``-family values) of every learner of the paper judged beside the optimised ones:
    the presets, then the other rule sets of Tables 1 and 2."""
    rows = [(name, PRESETS[name]["source"], preset(name)[1]) for name in PAPER_PRESETS]
    for table, published, angle in (("Table 1", paper.TABLE1, True), ("Table 2", paper.TABLE2, False)):
        for n, (rule, rate) in enumerate(published[1:], start=2):
            rows.append((f"{table.lower().replace(' ', '')}-{n}", f"{table} #{n}: {rule} ({rate}% in the paper)",
                         paper_values(str(rule), None) if angle else paper_values(None, str(rule))))
    return rows
INTEGRATORS = (EULER, EXACT)


def run_name(fam: str, method: str, seed: int) -> str:
    """Directory of one run under ``OUT/runs``."""
    return f"{fam}-{method}-seed{seed}"


def judge(fam: str, values: dict) -> dict:
    """A learner's rates (%) on the training grid, each held-out set and all held-out starts together,
    under each integrator: ``{integrator: {"training": …, "midpoints": …, "random": …, "held_out": …}}``."""
    out = {}
    for integrator in INTEGRATORS:
        rates = {"training": float(score(fam, [values], StartSet(), integrator=integrator).rates[0])}
        held = 0
        n = 0
        for starts in HELD_OUT:
            s = score(fam, [values], starts, integrator=integrator)
            rates[starts.kind] = float(s.rates[0])
            held += int(s.successes[0])
            n += starts.size
        rates["held_out"] = 100.0 * held / n
        out[integrator] = rates
    return out


JUDGED = "judged.json"
"""Every judgement made in a campaign directory, keyed by the learner, so that a resumed campaign never
scores a learner twice."""


class _Judged:
    """The judgements of ``out/judged.json``, each written to disk as soon as it is made."""

    def __init__(self, out: Path):
        self.path = out / JUDGED
        self.rates = read_json(self.path).get("judged", {}) if self.path.is_file() else {}

    def __call__(self, fam: str, values: dict) -> dict:
        key = json.dumps([fam, values], sort_keys=True)
        if key not in self.rates:
            self.rates[key] = judge(fam, values)
            write_json(self.path, {"judged": self.rates})
        return self.rates[key]


def run_learners(out: Path, families=tuple(FAMILIES), methods=METHODS, seeds: int = 5, budget: int = 200,
                 workers: int | None = None, executor=None, progress=None) -> dict:
    """The campaign into ``out`` (resumed where it stopped); returns and writes ``learners.json``.

    ``progress(label)`` is called before each run and each judgement.
    """
    out = make_dir(Path(out))
    t0 = time.perf_counter()
    judged = _Judged(out)
    runs = {}
    for fam in families:
        for method in methods:
            for seed in range(seeds):
                name = run_name(fam, method, seed)
                if progress:
                    progress(name)
                res = optimize(Settings(fam, method, seed), budget, out / "runs" / name, workers, executor)
                runs[name] = res
    rows = []
    for fam in families:
        for method in methods:
            group = [runs[run_name(fam, method, s)] for s in range(seeds)]
            best_seed = int(np.argmax([r.values.max() for r in group]))
            best = group[best_seed]
            if progress:
                progress(f"judging {fam}/{method}")
            rows.append({"family": fam, "method": method, "seed": best_seed, "candidate": best.best,
                         "training_rate": float(best.values.max()),
                         "seed_training_rates": [float(r.values.max()) for r in group],
                         "curves": [[float(v) for v in r.curve] for r in group],
                         "rates": judged(fam, best.best)})
    best_of_family = {}
    for fam in families:
        mine = [r for r in rows if r["family"] == fam]
        pick = max(mine, key=lambda r: (r["training_rate"], -methods.index(r["method"])))
        best_of_family[fam] = {"method": pick["method"], "seed": pick["seed"], "candidate": pick["candidate"],
                               "training_rate": pick["training_rate"], "rates": pick["rates"]}
    paper_rows = []
    for name, source, values in paper_learners():
        if progress:
            progress(f"judging {name}")
        paper_rows.append({"preset": name, "family": "paper", "source": source, "candidate": values,
                           "rates": judged("paper", values)})
    held = {fam: min(b["rates"][i]["held_out"] for i in INTEGRATORS) for fam, b in best_of_family.items()}
    summary = {"families": list(families), "methods": list(methods), "seeds": seeds, "budget": budget,
               "held_out": [s.to_dict() for s in HELD_OUT], "rows": rows, "best": best_of_family,
               "paper": paper_rows, "goal": GOAL,
               "goal_met_by": sorted(f for f, v in held.items() if v >= GOAL),
               "best_held_out_both": max(held.values()) if held else None,
               "seconds": time.perf_counter() - t0, "metadata": provenance()}
    write_json(out / RESULT, summary)
    return summary

