"""Figures in the style of the paper. Every function only reads results; none simulates.

Each ``plot_*`` takes a result object and an optional Matplotlib ``ax`` and
returns the ``ax`` it drew on.
"""

from __future__ import annotations

import numpy as np

from ..model.rules import all_rule_sets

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
    """Write the figure of ``ax`` to ``path`` atomically (not if the file already holds it) and close it."""
    import io

    import matplotlib.pyplot as plt

    from ..results.store import write_bytes

    fig = ax.figure
    fmt = str(path).rsplit(".", 1)[-1]
    buf = io.BytesIO()
    try:
        fig.savefig(buf, dpi=130, format=fmt)
    finally:
        plt.close(fig)
    write_bytes(path, buf.getvalue())


COLUMN_LABELS = ("I,F,F", "I,F,U", "I,U,F", "I,U,U", "D,F,F", "D,F,U", "D,U,F", "D,U,U")
"""Short labels of the 8 columns of Figs. 4A/6A (R1 Increase/Decrease, R2, R3 Fixed/Unfixed)."""


def plot_rule_sweep(sweep, baseline_rate: float, ax=None, n_top: int = 5, paper_top=None):
    """Figs. 4A / 6A: success rate of all rule sets, grouped in 8 columns of 100 by R1–R3.

    Within a column the rule sets run by R4, then R5. The red line is the
    non-learning baseline; the best ``n_top`` are circled in red. If
    ``paper_top`` (rule sets) is given, those are marked with black crosses.
    """
    ax = _axes(ax)
    rates = sweep.success_rates
    order = sorted(range(len(sweep.rules)), key=lambda i: (sweep.rules[i].column, i))
    pos = np.empty(len(order))
    pos[order] = np.arange(len(order))
    cols = np.array([r.column for r in sweep.rules])
    ax.scatter(pos, rates, c=cols, cmap="tab10", vmin=0, vmax=9, s=6)
    for c in range(1, 8):
        ax.axvline(c * len(order) / 8 - 0.5, color="0.8", lw=0.8)
    ax.axhline(baseline_rate, color="red", lw=1.5, label=f"baseline {baseline_rate:.2f}%")
    top = sweep.ranking()[:n_top]
    ax.scatter(pos[top], rates[top], s=120, facecolors="none", edgecolors="red", lw=1.5,
               label=f"top {n_top}")
    if paper_top:
        index = {r: i for i, r in enumerate(sweep.rules)}
        mine = [index[r] for r in paper_top if r in index]
        ax.scatter(pos[mine], rates[mine], marker="x", color="black", s=40, label="paper's top 5")
    ax.set_xticks([(c + 0.5) * len(order) / 8 for c in range(8)], COLUMN_LABELS)
    ax.set_xlabel("rule sets, by first three rules (R1, R2, R3); within a column by R4 then R5")
    ax.set_ylabel("success rate (%)")
    ax.set_ylim(0, 100)
    ax.set_title(f"{sweep.parameter} rule sets: {len(sweep.rules)} × {sweep.grid.size} starts")
    ax.legend(loc="upper right", fontsize="small")
    return ax


def plot_learning_map(smap, background: np.ndarray, ax=None, title: str | None = None):
    """Figs. 4B / 6B / 7: starts from which a rule set, a pair or a user's rule found no stable solution, in pink."""
    if title is None:
        names = smap.rule or "[" + " + ".join(str(r) for r in (smap.angle_rule, smap.stiffness_rule) if r) + "]"
        title = f"{names}: success rate {smap.success_rate:.2f}%"
    return plot_success_map(smap.grid.alpha_deg, smap.grid.stiffness, smap.success, background,
                            ax=ax, title=title, background_label="baseline distance D (m)")


def plot_lifetime_on_landscape(alpha_grid: np.ndarray, distance: np.ndarray, stable: np.ndarray,
                               lifetime, axes=None):
    """Fig. 5: a lifetime's attack angles drawn on the distance landscape D(α) at fixed k.

    Top: D(α) of single episodes with the visited angles in order (green
    diamond: start, red star: end). Bottom: α against episode, with the
    stable angles of the landscape as green lines.
    """
    if axes is None:
        import matplotlib.pyplot as plt

        _, axes = plt.subplots(2, 1, figsize=(6.5, 6.5), layout="constrained")
    top, bottom = axes
    top.plot(alpha_grid, distance, color="0.4", lw=1)
    a, d = lifetime.column("alpha_deg"), lifetime.column("distance")
    top.plot(a, d, "-o", color="tab:blue", ms=3, lw=0.8)
    top.plot(a[:1], d[:1], "D", color="green", ms=9, label="start")
    top.plot(a[-1:], d[-1:], "*", color="red", ms=13, label="end")
    top.set_xlabel("attack angle α (deg)")
    top.set_ylabel("distance D (m)")
    top.legend(fontsize="small")
    top.set_title(f"start α = {lifetime.alpha0:.1f}°, k = {lifetime.stiffness0:.0f} N/m: "
                  f"{lifetime.end.label} after {lifetime.episodes} episodes")
    for s in alpha_grid[stable]:
        bottom.axhline(s, color="green", lw=0.5, alpha=0.5)
    bottom.plot(np.arange(1, len(a) + 1), a, "-o", ms=3)
    bottom.set_xlabel("episode")
    bottom.set_ylabel("α (deg)")
    return axes


def plot_combination(comb, combination, background: np.ndarray, ax=None):
    """Fig. 7: starts from which an (angle, stiffness) rule-set pair found no stable solution."""
    return plot_success_map(
        comb.grid.alpha_deg, comb.grid.stiffness, comb.success_map(combination), background, ax=ax,
        title=f"[{combination.angle_rule}] + [{combination.stiffness_rule}]: {combination.success_rate:.2f}%",
        background_label="baseline distance D (m)")


def _column_ticks(axis, n: int = 800) -> None:
    rules = all_rule_sets()
    cols = np.array([r.column for r in rules[:n]])
    starts = [int(np.argmax(cols == c)) for c in range(8)]
    centres = [(a + b) / 2 for a, b in zip(starts, starts[1:] + [n])]
    axis.set_ticks(centres, COLUMN_LABELS)


def plot_search_table(search, ax=None):
    """The combined search as an image: success rate of every (angle, stiffness) rule-set pair.

    Rows are angle rule sets, columns stiffness rule sets, both in the order
    of :func:`~slipadapt.rules.all_rule_sets` (8 blocks of 100 by R1–R3);
    pairs not searched are blank.
    """
    ax = _axes(ax)
    image = ax.imshow(search.as_table(), cmap="viridis", vmin=0, vmax=100, origin="lower",
                      interpolation="nearest", aspect="equal")
    ax.figure.colorbar(image, ax=ax, label="success rate (%)")
    _column_ticks(ax.xaxis)
    _column_ticks(ax.yaxis)
    ax.set_xlabel("stiffness rule set (R1, R2, R3; then R4, R5)")
    ax.set_ylabel("angle rule set (R1, R2, R3; then R4, R5)")
    ax.set_title(f"combined search: {search.pair.size:,} pairs × {search.grid.size} starts")
    return ax


def plot_search_histogram(search, marks: dict[str, float], ax=None):
    """Distribution of the pairs' success rates, with reference rates (label → %) as vertical lines."""
    ax = _axes(ax)
    ax.hist(search.success_rates, bins=np.arange(0, 101, 1.0), color="tab:blue")
    ax.set_yscale("log")
    for (label, rate), colour in zip(marks.items(), ("red", "black", "tab:orange", "tab:green", "tab:purple")):
        ax.axvline(rate, color=colour, lw=1.2, label=f"{label}: {rate:.2f}%")
    ax.set_xlabel("success rate (%)")
    ax.set_ylabel("rule-set pairs")
    ax.legend(fontsize="small", loc="upper left")
    return ax


def plot_condition_maps(rows: list[tuple[str, object, object, object, np.ndarray]]):
    """Figs. 4B, 6B and 7 side by side for several conditions (issue 12): one row per condition.

    Each row is ``(label, angle sweep, stiffness sweep, combinations, baseline distance)``; its
    panels are the best angle rule set's map, the best stiffness rule set's map and the paper's
    Fig. 7 pair's map. Returns the first axes (its figure holds them all).
    """
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(rows), 3, figsize=(19.0, 5.0 * len(rows)), layout="constrained", squeeze=False)
    for (label, angle, stiffness, comb, background), line in zip(rows, axes):
        for ax, (name, sweep) in zip(line[:2], (("angle", angle), ("stiffness", stiffness))):
            best = int(sweep.ranking()[0])
            smap = sweep.success_map(best)
            plot_learning_map(smap, background, ax=ax,
                              title=f"{label}: best {name} rule set, {smap.success_rate:.2f}%\n[{sweep.rules[best]}]")
        pair = comb.best_pair("paper")
        plot_success_map(comb.grid.alpha_deg, comb.grid.stiffness, comb.success_map(pair), background, ax=line[2],
                         title=f"{label}: Fig. 7 pair, {pair.success_rate:.2f}%\n"
                               f"[{pair.angle_rule}] + [{pair.stiffness_rule}]",
                         background_label="baseline distance D (m)")
    return axes[0, 0]


def plot_condition_summary(summaries: list[dict], ax=None, reading: str | None = None):
    """The robustness study's headline rates by condition (issue 12): the best angle and stiffness rule sets,
    the Fig. 7 pair and the baseline, each with its 95% interval over the seeds for a noisy condition.

    ``summaries`` are ``condition.json`` summaries of one reading; the paper's numbers are drawn as
    dashed lines.
    """
    from ..model import paper

    ax = _axes(ax)
    if ax.figure.get_figwidth() < 9.0:
        ax.figure.set_size_inches(max(9.0, 0.9 * len(summaries) + 3.0), 5.5)
    series = (("best angle rule set", "best_angle_rate", lambda s: s["top_angle"][0]["success_rate"], "C0",
               paper.TABLE1[0][1]),
              ("best stiffness rule set", "best_stiffness_rate", lambda s: s["top_stiffness"][0]["success_rate"],
               "C1", paper.TABLE2[0][1]),
              ("Fig. 7 pair", "fig7_success_rate", lambda s: s["fig7_success_rate"], "C2", paper.FIG7_RATE),
              ("baseline", "baseline_stable", lambda s: 100.0 * s["baseline_stable"] / s["starts"], "0.4",
               100.0 * paper.BASELINE_STABLE / 1600))
    x = np.arange(len(summaries))
    for n, (label, key, value, colour, published) in enumerate(series):
        offset = (n - 1.5) * 0.12
        y = np.array([value(s) for s in summaries])
        err = np.zeros((2, len(summaries)))
        for i, s in enumerate(summaries):
            best = {"best_angle_rate": "top_angle", "best_stiffness_rate": "top_stiffness"}.get(key)
            ci = s[best][0].get("ci95") if best else ((s.get("spread") or {}).get(key) or {}).get("ci95")
            if ci is not None:
                scale = 100.0 / s["starts"] if key == "baseline_stable" else 1.0
                err[:, i] = [y[i] - ci[0] * scale, ci[1] * scale - y[i]]
        ax.errorbar(x + offset, y, yerr=np.maximum(err, 0.0), fmt="o", color=colour, capsize=3, label=label)
        ax.axhline(published, color=colour, linestyle="--", linewidth=0.8)
    ax.set_xticks(x, [s["name"] for s in summaries], rotation=30, ha="right")
    ax.set_ylabel("success rate (%)")
    ax.set_ylim(0, 100)
    ax.set_title("Headline rates by condition" + (f" ({reading} reading)" if reading else "")
                 + "; bars: 95% interval over seeds; dashed: the paper")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")
    return ax


def plot_environment(summary: dict, family: str, ax=None):
    """Success rate against one family of conditions of the environment study (issue 13): roughness σ
    (cm), step height (cm) or wear W (% per episode), one line per learner and the baseline, with 95%
    intervals over the ground seeds where there are several."""
    ax = _axes(ax)
    rows = [c for c in summary["conditions"] if c["family"] == family]
    scale = {"roughness": 100.0, "step": 100.0, "wear": 100.0}[family]
    x = np.array([c["value"] * scale for c in rows])
    order = np.argsort(x)
    for n, name in enumerate(r["learner"] for r in rows[0]["results"]):
        y = np.array([next(r for r in c["results"] if r["learner"] == name)["success_rate"] for c in rows])
        ci = [next(r for r in c["results"] if r["learner"] == name)["ci95"] for c in rows]
        err = np.array([[y[i] - c[0], c[1] - y[i]] if c else [0.0, 0.0] for i, c in enumerate(ci)]).T
        style = dict(color="0.4", linestyle="--") if name == "baseline" else dict(color=f"C{n}")
        ax.errorbar(x[order], y[order], yerr=np.maximum(err[:, order], 0.0), marker="o", capsize=3, label=name,
                    **style)
    ax.set_xlabel({"roughness": "roughness σ (cm), segments of 0.5 m", "step": "step height at x = 10 m (cm)",
                   "wear": "wear W (% of the stiffness per episode)"}[family])
    if family == "wear":
        ax.set_xscale("symlog", linthresh=0.1)
    ax.set_ylabel("success rate (%)")
    ax.set_ylim(0, 100)
    ax.set_title({"roughness": "Rough ground", "step": "One step", "wear": "Ageing legs"}[family]
                 + ": share of starts that learn a stable gait")
    ax.legend(fontsize="small")
    return ax


def plot_recovery(summary: dict, ax=None):
    """The share of lifetimes stable before a mid-life change that are stable again after it, per learner
    and change (issue 13), with the median number of episodes that took written on each bar."""
    ax = _axes(ax)
    changes = sorted({r["change"] for r in summary["recovery"]})
    names = list(dict.fromkeys(r["learner"] for r in summary["recovery"]))
    width = 0.8 / max(len(changes), 1)
    for i, change in enumerate(changes):
        rows = {r["learner"]: r for r in summary["recovery"] if r["change"] == change}
        y = [100.0 * (rows[n]["recovered_share"] or 0.0) for n in names]
        bars = ax.bar(np.arange(len(names)) + (i - (len(changes) - 1) / 2) * width, y, width, label=change)
        for bar, n in zip(bars, names):
            med = rows[n]["median_episodes"]
            ax.annotate("—" if med is None else f"{med:g}", (bar.get_x() + bar.get_width() / 2, bar.get_height()),
                        ha="center", va="bottom", fontsize="x-small")
    ax.set_xticks(np.arange(len(names)), names, rotation=20, ha="right")
    ax.set_ylabel("stable again after the change (% of those stable before)")
    ax.set_ylim(0, 105)
    ax.set_title("Changes in mid-life; numbers: median episodes to recover")
    ax.legend(fontsize="small")
    return ax


def plot_convergence(summary: dict, family: str, ax=None):
    """Best training rate so far against candidates evaluated, for each method of one family of the learner
    campaign (issue 14): the median over the seeds, with the range of the seeds shaded."""
    ax = _axes(ax)
    for n, row in enumerate(r for r in summary["rows"] if r["family"] == family):
        curves = np.array(row["curves"], dtype=float)
        x = np.arange(1, curves.shape[1] + 1)
        ax.plot(x, np.median(curves, axis=0), color=f"C{n}", label=f"{row['method']} ({curves.shape[0]} seeds)")
        ax.fill_between(x, curves.min(axis=0), curves.max(axis=0), color=f"C{n}", alpha=0.2, linewidth=0)
    for p in summary.get("paper", []):
        if p["preset"] == "search-best":
            ax.axhline(p["rates"]["euler"]["training"], color="0.3", linestyle="--", linewidth=1,
                       label="best pair of the 640,000-pair search")
    ax.set_xscale("log")
    ax.set_xlabel("candidates evaluated")
    ax.set_ylabel("best training success rate so far (%)")
    ax.set_title(f"Family {family}: optimisation on the 1600 training starts")
    ax.legend(fontsize="small", loc="lower right")
    return ax


def plot_held_out(summary: dict, ax=None):
    """Training against held-out success rate of each learner the campaign reports and of the paper's, under
    Euler and ``exact`` (issue 14); points below the diagonal lose on starts they never saw."""
    ax = _axes(ax)
    rows = [(f"{r['family']}/{r['method']}", r["rates"]) for r in summary["rows"]]
    rows += [(p["preset"], p["rates"]) for p in summary.get("paper", [])]
    for marker, integrator in (("o", "euler"), ("^", "exact")):
        x = [r[integrator]["training"] for _, r in rows]
        y = [r[integrator]["held_out"] for _, r in rows]
        ax.scatter(x, y, marker=marker, label=integrator, alpha=0.7)
    best = {f"{fam}/{b['method']}" for fam, b in summary.get("best", {}).items()}
    for name, r in rows:
        if name in best or ("/" not in name and not name.startswith("table")):
            ax.annotate(name, (r["euler"]["training"], r["euler"]["held_out"]), fontsize="x-small",
                        xytext=(4, -4), textcoords="offset points")
    lo = min(min(r[i]["training"], r[i]["held_out"]) for _, r in rows for i in ("euler", "exact")) - 2
    ax.plot([lo, 100], [lo, 100], color="0.6", linewidth=1)
    ax.axhline(summary.get("goal", 97.0), color="C3", linestyle=":", linewidth=1, label="goal: 97% held out")
    ax.set_xlabel("training success rate, 1600 grid starts (%)")
    ax.set_ylabel("held-out success rate, 5521 starts (%)")
    ax.set_title("Learners judged on starts they never saw")
    ax.legend(fontsize="small")
    return ax


def plot_fall_sides(alpha_deg: np.ndarray, stiffness: np.ndarray, stable: np.ndarray, vx_end: np.ndarray, ax=None):
    """Which way each start of a grid falls in its first episode: forwards (vx ≥ 0 at the fall), backwards, or
    not at all (the J); the sense the ``fall`` family reads (issue 14, §3.2's 'left' and 'right')."""
    from matplotlib.colors import ListedColormap

    ax = _axes(ax)
    side = np.where(stable, 1, np.where(vx_end >= 0.0, 2, 0)).astype(float)
    cmap = ListedColormap(["#4477aa", "#228833", "#ee6677"])
    ax.pcolormesh(stiffness, alpha_deg, side, cmap=cmap, vmin=-0.5, vmax=2.5, shading="nearest")
    from matplotlib.patches import Patch

    ax.legend(handles=[Patch(color="#ee6677", label="falls forwards"), Patch(color="#228833", label="stable"),
                       Patch(color="#4477aa", label="falls backwards")], loc="lower right", fontsize="small")
    ax.set_xlabel("stiffness k (N/m)")
    ax.set_ylabel("attack angle α (deg)")
    ax.set_title("First episode from each start: which way the body falls")
    return ax
