"""Optimise a rule family on the grid, then judge it on starts it never saw.

Tunes the ``direction`` family (keep the last direction of change, reverse
it after a worsening; its steps for α and k are free) with CMA-ES on the
grid's starts for ``--budget`` candidates, then scores the best candidate,
the shipped preset ``best-direction`` and the paper's best angle rule set
(preset ``paper-table1``) on held-out starts: the midpoints of the grid's
cells and the 4000 random starts of ``HELD_OUT``. Families, optimisers and
the held-out starts: docs/learners.md. The trials are stored in
``--out``; running again resumes them, and a larger budget extends them.

    python examples/optimize_rule.py --budget 100
    python examples/optimize_rule.py --n-alpha 10 --n-stiffness 10 --budget 20 --out my-out
"""

import argparse
import dataclasses
from pathlib import Path

import matplotlib.pyplot as plt

from slipadapt import HELD_OUT, Grid, Settings, StartSet, optimize, preset, save_figure, score


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n-alpha", type=int, default=Grid().n_alpha, help="attack angles in the grid")
    parser.add_argument("--n-stiffness", type=int, default=Grid().n_stiffness, help="stiffnesses in the grid")
    parser.add_argument("--out", type=Path, default=Path("examples-out"), help="folder for trials and figures")
    parser.add_argument("--budget", type=int, default=50, help="candidates to evaluate")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    grid = Grid(n_alpha=args.n_alpha, n_stiffness=args.n_stiffness)

    settings = Settings("direction", "cmaes", seed=0, starts=StartSet("grid", grid=grid))
    # a store refuses other settings, so each grid gets its own folder
    run = optimize(settings, budget=args.budget, out=args.out / f"trials-{grid.n_alpha}x{grid.n_stiffness}")
    print(f"best of {len(run.values)} candidates: {run.values.max():.2f}% of {grid.size} training starts")
    print(f"  {run.best}")

    # HELD_OUT's midpoints are those of the 40 × 40 grid: take this grid's; its random starts fit any grid
    held_out = [dataclasses.replace(HELD_OUT[0], grid=grid), HELD_OUT[1]]
    learners = {"optimised here": ("direction", run.best), "preset best-direction": preset("best-direction"),
                "preset paper-table1": preset("paper-table1")}
    for name, (family, values) in learners.items():
        rates = [score(family, [values], starts).rates[0] for starts in held_out]
        print(f"{name}: held out " + ", ".join(f"{s.label} {r:.2f}%" for s, r in zip(held_out, rates)))

    _, ax = plt.subplots(figsize=(6, 4), layout="constrained")
    ax.plot(range(1, len(run.curve) + 1), run.curve, drawstyle="steps-post")
    ax.set(xlabel="candidates evaluated", ylabel="best training success rate (%)",
           title=f"direction family, CMA-ES, {grid.n_alpha} × {grid.n_stiffness} grid")
    save_figure(ax, args.out / "optimize-convergence.png")
    print(f"wrote {args.out / 'optimize-convergence.png'}")


if __name__ == "__main__":
    main()
