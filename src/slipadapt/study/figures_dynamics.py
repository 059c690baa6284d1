"""Figures of the SLIP's dynamics (issue 15): return maps, gait maps, the overlay on Fig. 3, learners'
paths over the gait map, and viability. Every function only reads results; none simulates.

Each ``plot_*`` returns an Axes (the first, where it draws several), which
:func:`~slipadapt.study.figures.save_figure` writes out with its figure.
"""

from __future__ import annotations

import numpy as np

from ..model.status import StrideEnd

FAILURE_COLOURS = {StrideEnd.FALL: "tab:red", StrideEnd.NO_TOUCHDOWN: "0.55", StrideEnd.LIFTOFF_DOWN: "tab:orange",
                   StrideEnd.BACKWARDS: "tab:purple", StrideEnd.NO_LIFTOFF: "black"}
"""Colour of each way a stride fails."""


def _figure(nrows=1, ncols=1, size=(7.0, 5.5)):
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(nrows, ncols, figsize=size, layout="constrained", squeeze=False)
    return fig, axes


def plot_return_map(rmap, orbit: np.ndarray | None = None, ax=None):
    """P(y) against y with the diagonal; fixed points (filled: stable, open: unstable); where the stride
    fails, a band at the bottom coloured by the reason; ``orbit`` (apex heights) as a cobweb."""
    if ax is None:
        ax = _figure()[1][0, 0]
    y, p = rmap.heights, rmap.next_heights
    lo, hi = rmap.touchdown_height, rmap.highest_apex
    ax.plot([lo, hi], [lo, hi], color="0.6", lw=0.8, ls="--", label="P(y) = y")
    ax.plot(y, p, color="tab:blue", lw=1.4, label="P(y)")
    for end, colour in FAILURE_COLOURS.items():
        bad = rmap.ends == int(end)
        if bad.any():
            ax.scatter(y[bad], np.full(bad.sum(), lo), marker="|", s=60, color=colour,
                       label=f"fails: {end.label.replace('_', ' ')}")
    if orbit is not None and len(orbit) > 1:
        xs = np.repeat(orbit[:-1], 2)
        ys = np.empty_like(xs)
        ys[0::2], ys[1::2] = orbit[:-1], orbit[1:]
        ax.plot(np.append(xs, orbit[-1]), np.append(ys, orbit[-1]), color="tab:green", lw=0.7, alpha=0.8,
                label="orbit from the start")
    for f in rmap.fixed_points:
        ax.plot(f.apex_height, f.apex_height, "o", ms=8, color="tab:blue",
                mfc="tab:blue" if f.stable else "white",
                label=f"{'stable' if f.stable else 'unstable'} y* = {f.apex_height:.4f} m, P′ = {f.slope:.3f}")
    ax.set_xlim(lo, hi)
    ax.set_ylim(lo - 0.02 * (hi - lo), hi)
    ax.set_xlabel("apex height y_n (m)")
    ax.set_ylabel("next apex height y_{n+1} = P(y_n) (m)")
    ax.set_title(f"Apex return map, α = {rmap.alpha_deg:g}°, k = {rmap.stiffness:g} N/m, "
                 f"E = {rmap.energy:.1f} J ({rmap.integrator})", fontsize="medium")
    ax.legend(fontsize="x-small", loc="upper left")
    return ax


def _mesh(ax, gmap, values, label, cmap="viridis", ticks=None, **kw):
    mesh = ax.pcolormesh(gmap.grid.alpha_deg, gmap.grid.stiffness, np.asarray(values, float).T, cmap=cmap,
                         shading="nearest", **kw)
    ax.figure.colorbar(mesh, ax=ax, label=label, ticks=ticks)
    ax.set_xlabel("attack angle α (deg)")
    ax.set_ylabel("stiffness k (N/m)")
    return mesh


def plot_gait_maps(gmap):
    """Four maps over (α, k): fixed points found, the stable gait's apex height, |P′| there, and the share
    of apex heights in its basin."""
    fig, axes = _figure(2, 2, (11.5, 8.5))
    import matplotlib.pyplot as plt
    from matplotlib.colors import BoundaryNorm

    top = int(max(2, gmap.n_fixed.max()))
    _mesh(axes[0, 0], gmap, gmap.n_fixed, "fixed points", cmap=plt.get_cmap("Greys", top + 1),
          norm=BoundaryNorm(np.arange(top + 2) - 0.5, top + 1), ticks=np.arange(top + 1))
    axes[0, 0].set_title("number of periodic gaits (fixed points of P)")
    _mesh(axes[0, 1], gmap, gmap.stable_height, "y* (m)")
    axes[0, 1].set_title("apex height of the stable gait")
    _mesh(axes[1, 0], gmap, np.abs(gmap.stable_slope), "|P′(y*)|", vmin=0, vmax=1)
    axes[1, 0].set_title("|P′| at the stable gait (0: dead-beat, 1: marginal)")
    _mesh(axes[1, 1], gmap, np.where(gmap.has_stable, gmap.basin_fraction, np.nan), "share of apex heights",
          vmin=0, vmax=1)
    axes[1, 1].set_title(f"basin of attraction ({gmap.samples} apex heights each)")
    fig.suptitle(f"Periodic gaits of the exact SLIP at E = {gmap.energy:.1f} J, "
                 f"{gmap.grid.n_alpha} × {gmap.grid.n_stiffness} (α, k)")
    return axes[0, 0]


def _gait_background(ax, gmap):
    a, k = gmap.grid.alpha_deg, gmap.grid.stiffness
    level = np.where(gmap.start_in_basin, 2.0, np.where(gmap.has_stable, 1.0, 0.0))
    from matplotlib.colors import ListedColormap

    ax.pcolormesh(a, k, level.T, cmap=ListedColormap(["white", "#c7e9c0", "#41ab5d"]), vmin=-0.5, vmax=2.5,
                  shading="nearest")
    ax.set_xlabel("attack angle α (deg)")
    ax.set_ylabel("stiffness k (N/m)")
    ax.set_xlim(a[0] - 0.5, a[-1] + 0.5)
    ax.set_ylim(k[0] - 300, k[-1] + 300)


_REASON_MARKERS = {3: ("s", "tab:orange", "start outside the gait's basin"),
                   4: ("^", "tab:red", "orbit fails after the episode's end"),
                   5: ("<", "tab:pink", "orbit loses its apex; body up at the end"),
                   6: (">", "tab:olive", "settles at a gait between samples"),
                   7: ("v", "tab:purple", "orbit neither fails nor settles"),
                   8: ("D", "tab:blue", "Euler's energy drift"), 9: ("X", "black", "unexplained")}
"""Marker, colour and short legend label of each disagreement of
:data:`~slipadapt.experiments.gaits.REASONS`, by its code."""


def plot_overlay(gmap, overlay: dict):
    """The stable-gait region (light green: a stable gait; dark green: the paper's start in its basin)
    beside each integrator's 10-s map: black dots are the starts stable for 10 s (Fig. 3), marked
    cells are where the two differ, by reason."""
    from ..model.grid import Grid

    names = list(overlay["integrators"])
    fig, axes = _figure(1, len(names), (6.2 * len(names), 5.6))
    grid = Grid(**overlay["grid"])
    a, k = np.meshgrid(grid.alpha_deg, grid.stiffness, indexing="ij")
    for ax, name in zip(axes[0], names):
        part = overlay["integrators"][name]
        code = np.array(part["code"])
        _gait_background(ax, gmap)
        stable = np.array(part["stable"], bool)
        ax.scatter(a[stable], k[stable], s=7, color="black", linewidths=0, label="stable for 10 s")
        for c, (marker, colour, short) in _REASON_MARKERS.items():
            sel = code == c
            if sel.any():
                ax.scatter(a[sel], k[sel], s=28, marker=marker, facecolor="none", edgecolor=colour,
                           label=f"{short} ({sel.sum()})")
        ax.set_title(f"{name}: {part['agree']} of {grid.size} agree, {part['differ']} differ", fontsize="medium")
        ax.legend(fontsize="x-small", loc="upper right", framealpha=0.85)
    fig.suptitle("Stable gaits of the return map (green) over the 10-s simulation map (Fig. 3)")
    return axes[0, 0]


def plot_paths_on_gaits(gmap, paths: list[dict], ax=None):
    """Learners' lifetimes as paths through (α, k) over the gait map; each path dict has ``label``,
    ``alpha``, ``stiffness`` (per episode) and ``success``."""
    if ax is None:
        ax = _figure(size=(7.5, 5.8))[1][0, 0]
    _gait_background(ax, gmap)
    colours = ["tab:blue", "tab:red", "tab:purple", "tab:brown"]
    for path, colour in zip(paths, colours):
        a, k = np.asarray(path["alpha"]), np.asarray(path["stiffness"])
        ax.plot(a, k, "-o", ms=2.5, lw=0.9, color=colour, label=path["label"])
        ax.plot(a[:1], k[:1], "D", color=colour, ms=7)
        ax.plot(a[-1:], k[-1:], "*" if path["success"] else "x", color=colour, ms=12)
    ax.plot([], [], "s", color="#c7e9c0", label="a stable gait exists")
    ax.plot([], [], "s", color="#41ab5d", label="the start (y0) is in its basin")
    ax.legend(fontsize="x-small", loc="upper right", framealpha=0.85)
    ax.set_title("Learners' paths over the gait map (◆ start, ★ success, × failure)", fontsize="medium")
    return ax


def plot_viability(v):
    """Left: the transition map over (α, y), coloured by the next apex height, failures by reason, the
    kernel's edge dashed. Right: each state's measure (share of viable actions)."""
    from matplotlib.colors import ListedColormap

    fig, axes = _figure(1, 2, (12.0, 5.0))
    left, right = axes[0]
    mesh = left.pcolormesh(v.alpha_deg, v.heights, np.where(v.viable_set, v.next_heights, np.nan), cmap="viridis",
                           shading="nearest")
    fig.colorbar(mesh, ax=left, label="next apex height (m), viable pairs")
    for end, colour in FAILURE_COLOURS.items():
        bad = (v.ends == int(end)).astype(float)
        if bad.any():
            left.pcolormesh(v.alpha_deg, v.heights, np.where(bad > 0, 1.0, np.nan),
                            cmap=ListedColormap([colour]), shading="nearest", alpha=0.55)
            left.plot([], [], "s", color=colour, alpha=0.55, label=end.label.replace("_", " "))
    for lo, hi in v.kernel_intervals():
        left.axhline(lo, color="black", ls="--", lw=0.8)
    left.set_xlabel("action: attack angle α (deg)")
    left.set_ylabel("state: apex height y (m)")
    left.legend(fontsize="x-small", loc="lower right")
    left.set_title(f"transition map, k = {v.stiffness:g} N/m, E = {v.energy:.1f} J", fontsize="medium")
    right.plot(v.measure, v.heights, color="tab:green")
    right.fill_betweenx(v.heights, 0, v.measure, color="tab:green", alpha=0.25)
    right.set_xlabel("measure: share of viable attack angles")
    right.set_ylabel("apex height y (m)")
    right.set_xlim(0, 1)
    right.set_title(f"viability kernel: {v.kernel.mean():.0%} of the states", fontsize="medium")
    return left
