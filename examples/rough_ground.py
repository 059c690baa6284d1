"""Learners on rough ground with an ageing leg, beside flat ground (the paper's §4).

Runs the paper's best angle rule set (Table 1) and its pair with the best
stiffness rule set (Fig. 7) from every start of the grid on flat ground, on
rough ground (σ = 2 cm on 0.5 m segments, three ground seeds), and on the
same rough ground with a leg that loses 1% of its stiffness per episode. The
conditions, the full study (``slipadapt environment``) and its verdicts:
docs/environment.md; the ground's rules: docs/conventions.md.

    python examples/rough_ground.py
    python examples/rough_ground.py --n-alpha 10 --n-stiffness 10 --out my-out
"""

import argparse
from pathlib import Path

import numpy as np

from slipadapt import Environment, Grid, Ground, SLIPParams, baseline_map, plot_learning_map, save_figure, success_map

LEARNERS = {"best angle rule set": ("Increase, Unfixed, Fixed, 0.67, 0.23", None),
            "Fig. 7 pair": ("Increase, Unfixed, Fixed, 0.67, 0.23", "Increase, Fixed, Fixed, 0.89, 1.00")}
SEEDS = (0, 1, 2)
"""Ground seeds: each draws another rough ground; rates are averaged over them."""


def rough(seed: int, wear: float = 0.0) -> SLIPParams:
    return SLIPParams(environment=Environment(Ground("rough", roughness=0.02, segment=0.5, seed=seed), wear=wear))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n-alpha", type=int, default=Grid().n_alpha, help="attack angles in the grid")
    parser.add_argument("--n-stiffness", type=int, default=Grid().n_stiffness, help="stiffnesses in the grid")
    parser.add_argument("--out", type=Path, default=Path("examples-out"), help="folder for the figures")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    grid = Grid(n_alpha=args.n_alpha, n_stiffness=args.n_stiffness)

    worlds = {"flat ground": [SLIPParams()],
              "rough, σ = 2 cm": [rough(s) for s in SEEDS],
              "rough, σ = 2 cm, wear 1%/episode": [rough(s, wear=0.01) for s in SEEDS]}
    for name, (angle, stiffness) in LEARNERS.items():
        for world, params in worlds.items():
            rates = [success_map(angle, stiffness, grid=grid, params=p).success_rate for p in params]
            seeds = f" (per ground seed: {', '.join(f'{r:.2f}%' for r in rates)})" if len(rates) > 1 else ""
            print(f"{name}, {world}: {np.mean(rates):.2f}%{seeds}")

    hard = rough(SEEDS[0], wear=0.01)
    smap = success_map(*LEARNERS["Fig. 7 pair"], grid=grid, params=hard)
    ax = plot_learning_map(smap, baseline_map(grid, hard).distance,
                           title=f"Fig. 7 pair, rough ground (seed 0), wear 1%: {smap.success_rate:.2f}%")
    save_figure(ax, args.out / "rough-ground.png")
    print(f"wrote {args.out / 'rough-ground.png'}")


if __name__ == "__main__":
    main()
