"""The apex return map at α = 68°, k = 20,000 N/m, its periodic gaits, and a gait map over the grid.

The return map P sends one apex height to the next at the start's energy; a
fixed point y* = P(y*) is a periodic gait, self-stable where |P′(y*)| < 1.
The script prints the fixed points, follows the orbit from the paper's start
(y0 = 1 m) stride by stride and draws it as a cobweb, then maps over the grid
where a stable gait exists and where the start reaches it (the J of Fig. 3).
Theory, conventions and the measured maps: docs/dynamics.md.

    python examples/return_map.py
    python examples/return_map.py --n-alpha 100 --n-stiffness 100 --out my-out
"""

import argparse
from pathlib import Path

import numpy as np

from slipadapt import Grid, SLIPParams, gait_map, plot_gait_maps, plot_return_map, return_map, save_figure, strides

ALPHA, STIFFNESS = 68.0, 20000.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n-alpha", type=int, default=Grid().n_alpha, help="attack angles in the gait map")
    parser.add_argument("--n-stiffness", type=int, default=Grid().n_stiffness, help="stiffnesses in the gait map")
    parser.add_argument("--out", type=Path, default=Path("examples-out"), help="folder for the figures")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)

    rmap = return_map(ALPHA, STIFFNESS)  # the exact model, at the start's energy
    print(f"return map at α = {ALPHA:g}°, k = {STIFFNESS:g} N/m, E = {rmap.energy:.1f} J")
    for f in rmap.fixed_points:
        print(f"  {'stable' if f.stable else 'unstable'} gait y* = {f.apex_height:.4f} m, P′(y*) = {f.slope:.3f}")

    orbit = [SLIPParams().y0]
    for _ in range(12):
        y = float(strides(ALPHA, STIFFNESS, orbit[-1], rmap.energy).next_height)
        if np.isnan(y):  # the stride failed
            break
        orbit.append(y)
    print("  orbit from y0: " + " → ".join(f"{y:.4f}" for y in orbit[:6]) + f" … {orbit[-1]:.4f} m")
    save_figure(plot_return_map(rmap, np.array(orbit)), args.out / "return-map.png")
    print(f"wrote {args.out / 'return-map.png'}")

    grid = Grid(n_alpha=args.n_alpha, n_stiffness=args.n_stiffness)
    gaits = gait_map(grid)
    print(f"gait map: a stable gait at {gaits.has_stable.sum()} of {grid.size} (α, k) "
          f"({100 * gaits.has_stable.mean():.2f}%), reached from the start at {gaits.start_in_basin.sum()}")
    save_figure(plot_gait_maps(gaits), args.out / "gait-maps.png")
    print(f"wrote {args.out / 'gait-maps.png'}")


if __name__ == "__main__":
    main()
