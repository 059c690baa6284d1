"""A learning rule you write, beside the paper's best angle rule set.

Loads ``examples/direction_rule.py:update`` (a plain Python function that
keeps the direction of its last change of the attack angle and turns round
after a worsening), compiles it with ``load_rule_file`` and runs it from every
start of the grid, then the paper's best angle rule set from the same starts,
and says where each succeeds and the other does not. The contract a rule must
keep: docs/rules.md.

    python examples/custom_rule.py
    python examples/custom_rule.py --n-alpha 10 --n-stiffness 10 --out my-out
"""

import argparse
from pathlib import Path

import matplotlib.pyplot as plt

from slipadapt import Grid, baseline_map, load_rule_file, plot_learning_map, save_figure, success_map

BEST_ANGLE = "Increase, Unfixed, Fixed, 0.67, 0.23"
RULE_FILE = Path(__file__).with_name("direction_rule.py")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n-alpha", type=int, default=Grid().n_alpha, help="attack angles in the grid")
    parser.add_argument("--n-stiffness", type=int, default=Grid().n_stiffness, help="stiffnesses in the grid")
    parser.add_argument("--out", type=Path, default=Path("examples-out"), help="folder for the figures")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    grid = Grid(n_alpha=args.n_alpha, n_stiffness=args.n_stiffness)

    rule = load_rule_file(f"{RULE_FILE}:update")  # refused with an InputError if it breaks the contract
    mine = success_map(rule=rule, grid=grid)
    paper = success_map(BEST_ANGLE, grid=grid)
    print(f"direction rule ({RULE_FILE.name}): {mine.success_rate:.2f}% of {grid.size} starts")
    print(f"best angle rule set [{BEST_ANGLE}]: {paper.success_rate:.2f}% of {grid.size} starts")
    only_mine = int((mine.success & ~paper.success).sum())
    only_paper = int((paper.success & ~mine.success).sum())
    print(f"starts only the direction rule learns from: {only_mine}; only the rule set: {only_paper}")

    background = baseline_map(grid).distance
    _, (left, right) = plt.subplots(1, 2, figsize=(13, 5), layout="constrained")
    plot_learning_map(mine, background, ax=left)
    plot_learning_map(paper, background, ax=right)
    path = args.out / "custom-rule.png"
    save_figure(left, path)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
