"""A first study: the baseline map (Fig. 3) and the paper's best angle rule set (Fig. 4B).

Runs the non-learning SLIP from every start of the grid, then lets the
paper's best angle rule set of Table 1 ("Increase, Unfixed, Fixed, 0.67,
0.23") learn from the same starts, and prints both success rates with the
paper's. The model and the rule sets: README.md ("The model", "Learning",
"Library"); the readings of the paper's open choices: docs/interpretation.md.

    python examples/first_study.py                      # the paper's 40 × 40 grid
    python examples/first_study.py --n-alpha 10 --n-stiffness 10 --out my-out
"""

import argparse
from pathlib import Path

from slipadapt import Grid, baseline_map, plot_baseline, plot_learning_map, save_figure, success_map

BEST_ANGLE = "Increase, Unfixed, Fixed, 0.67, 0.23"
"""Table 1's best angle rule set (78.93% in the paper)."""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n-alpha", type=int, default=Grid().n_alpha, help="attack angles in the grid")
    parser.add_argument("--n-stiffness", type=int, default=Grid().n_stiffness, help="stiffnesses in the grid")
    parser.add_argument("--out", type=Path, default=Path("examples-out"), help="folder for the figures")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    grid = Grid(n_alpha=args.n_alpha, n_stiffness=args.n_stiffness)

    bmap = baseline_map(grid)
    print(f"baseline (Fig. 3): {bmap.stable_count} of {grid.size} starts stable = {bmap.success_rate:.2f}% "
          "(paper, 40 × 40: 3.75%)")
    smap = success_map(BEST_ANGLE, grid=grid)
    print(f"best angle rule set [{BEST_ANGLE}]: {smap.successes} of {grid.size} starts succeed = "
          f"{smap.success_rate:.2f}% (paper, 40 × 40: 78.93%)")

    # the success map is drawn over the baseline's distances, as in the paper's figures
    for name, ax in (("fig3-baseline.png", plot_baseline(bmap)),
                     ("fig4b-best-angle.png", plot_learning_map(smap, bmap.distance))):
        save_figure(ax, args.out / name)
        print(f"wrote {args.out / name}")


if __name__ == "__main__":
    main()
