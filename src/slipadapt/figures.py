"""Figures in the style of the paper. Every function only reads results; none simulates.

Each ``plot_*`` takes a result object and an optional Matplotlib ``ax`` and
returns the ``ax`` it drew on.
"""

from __future__ import annotations

import numpy as np

PINK = "#ff4fa3"
"""Colour of the paper's "no stable solution from this start" dots."""


def _axes(ax):
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(7.0, 5.5), layout="constrained")
    return ax


def plot_success_map(alpha_deg: np.ndarray, stiffness: np.ndarray, success: np.ndarray,
                     background: np.ndarray, ax=None, title: str | None = None,
                     background_label: str = "distance D (m)"):
    """Map of starts in the style of Figs. 3, 4B, 6B and 7.

    Pink dots mark starts (α, k) from which no stable solution was found;
    the background is coloured by ``background`` (rows α, columns k), lighter
    meaning further travelled. α in degrees on x, k in N/m on y.
    """
    ax = _axes(ax)
    mesh = ax.pcolormesh(alpha_deg, stiffness, np.asarray(background, float).T,
                         cmap="viridis", shading="nearest")
    ax.figure.colorbar(mesh, ax=ax, label=background_label)
    a, k = np.meshgrid(alpha_deg, stiffness, indexing="ij")
    fail = ~np.asarray(success, bool)
    ax.scatter(a[fail], k[fail], s=9, color=PINK, linewidths=0, label="no stable solution")
    ax.set_xlabel("attack angle α (deg)")
    ax.set_ylabel("stiffness k (N/m)")
    ax.set_xlim(alpha_deg[0] - 1, alpha_deg[-1] + 1)
    ax.set_ylim(stiffness[0] - 800, stiffness[-1] + 800)
    if title:
        ax.set_title(title)
    ax.legend(loc="upper left", fontsize="small", framealpha=0.8)
    return ax


def plot_baseline(bmap, ax=None):
    """Fig. 3: the non-learning SLIP's stable starts over the grid, background = distance."""
    return plot_success_map(
        bmap.grid.alpha_deg, bmap.grid.stiffness, bmap.stable, bmap.distance, ax=ax,
        title=(f"Baseline, no learning ({bmap.integrator}): {bmap.stable_count}/"
               f"{bmap.grid.size} stable = {bmap.success_rate:.2f}%"),
    )


def save_figure(ax, path) -> None:
    """Write the figure of ``ax`` to ``path`` atomically and close it."""
    import matplotlib.pyplot as plt

    from .store import atomic_write

    fig = ax.figure
    fmt = str(path).rsplit(".", 1)[-1]
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=130, format=fmt))
    plt.close(fig)
