"""The reproduction report: every table and figure of the paper beside ours.

It reads stored results only (:mod:`slipadapt.results`) and never imports a
kernel or reruns a simulation.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from ..errors import SlipadaptWarning, quote_path
from ..model import paper
from ..model.integrators import EULER
from ..model.interpretation import PAPER_LITERAL
from ..results.baseline import load_baseline
from ..results.calibration import CALIBRATE_FILE, load_calibration
from ..results.combine import load_combinations
from ..results.fig5 import FIG5_FILE, load_fig5
from ..results.provenance import package_version
from ..results.robustness import SUMMARY as ROBUSTNESS_SUMMARY
from ..results.robustness import load_robustness
from ..results.search import N_PAIRS, load_search, search_state
from ..results.store import read_json, write_bytes
from ..results.study_dir import (
    BASELINE_DIR,
    CALIBRATE_DIR,
    COMBINE_DIR,
    EXPLORER,
    FIG5_ANIMATIONS,
    FIG5_DIR,
    FIGURES_DIR,
    LEARNERS_DIR,
    ROBUSTNESS_DIR,
    SEARCH_DIR,
    SWEEP_DIRS,
    TIMINGS,
)
from ..results.sweep import load_sweep
from .document import Heading, Image, Links, Paragraph, Table, to_html, to_markdown
from .report_dynamics import dynamics_section


def _pct(v: float | None) -> str:
    return "—" if v is None else f"{v:.2f}%"


def _gap(ours: float, theirs: float) -> str:
    return f"{ours - theirs:+.2f}"


def _integrator(base) -> str:
    """The integrator in words, as the report's header gives it."""
    if base.integrator == EULER:
        return f"Euler, Δt = {base.params.dt} s"
    return f"{base.integrator} (continuous time; the paper used Euler at Δt = 1 ms)"


def _figures(out: Path, base, sweeps, comb, f5) -> dict[str, str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .figures import (
        plot_baseline,
        plot_combination,
        plot_learning_map,
        plot_lifetime_on_landscape,
        plot_rule_sweep,
        save_figure,
    )

    figdir = out / FIGURES_DIR
    paths = {}

    def save(name, ax):
        save_figure(ax, figdir / f"{name}.png")
        paths[name] = f"{FIGURES_DIR}/{name}.png"

    save("fig3_baseline", plot_baseline(base))
    for p, fig in (("angle", "fig4"), ("stiffness", "fig6")):
        sw = sweeps[p]
        published = paper.TABLE1 if p == "angle" else paper.TABLE2
        save(f"{fig}a_{p}_sweep", plot_rule_sweep(sw, base.success_rate, paper_top=[r for r, _ in published]))
        for tag, index in (("b", int(sw.ranking()[0])), ("b_paper_rule", sw.rules.index(published[0][0]))):
            save(f"{fig}{tag}_{p}_map", plot_learning_map(sw.success_map(index), base.distance))
    for source in ("ours", "paper"):
        save(f"fig7_combined_{source}", plot_combination(comb, comb.best_pair(source), base.distance))
    for tag, life in (("a", f5.successful), ("b", f5.unsuccessful)):
        if life is None:
            continue
        fig, axes = plt.subplots(2, 1, figsize=(6.5, 6.5), layout="constrained")
        plot_lifetime_on_landscape(f5.landscape.alpha_deg, f5.landscape.distance, f5.landscape.stable,
                                   life, axes=axes)
        save(f"fig5{tag}_lifetime", axes[0])
    return paths


def version_notice(out: Path, made: list[tuple[str, dict | None]]) -> list:
    """A warning, as a :class:`SlipadaptWarning` and as a paragraph for the report, if any result in ``made``
    ((name, metadata) pairs of the results the report read) was made by another version of slipadapt than
    this one (a result that records none counts as ``unknown``); ``[]`` if all match."""
    running = package_version()
    by: dict[str, list[str]] = {}
    for name, meta in made:
        by.setdefault(str((meta or {}).get("slipadapt_version") or "unknown"), []).append(name)
    others = sorted((v, names) for v, names in by.items() if v != running)
    if not others:
        return []
    found = " and ".join(
        ("an unknown version" if v == "unknown" else f"slipadapt {v}") + f" ({_names(names, len(made))})"
        for v, names in others)
    text = (f"results in {quote_path(out)} were made by {found}, not by this slipadapt {running}; remake them "
            "with `slipadapt reproduce` into a new --out (into this one it resumes them)")
    warnings.warn(text, SlipadaptWarning, stacklevel=3)
    return [Paragraph(f"Warning: {text}.")]


def _names(names: list[str], total: int) -> str:
    """The results a version made, for one line: at most three named."""
    if len(names) == total:
        return "all of them"
    return ", ".join(names) if len(names) <= 3 else f"{', '.join(names[:3])} and {len(names) - 3} more"


def build_report(out_dir: Path) -> list:
    """The report's blocks, from the results stored under ``out_dir``.

    Warns (:func:`version_notice`) if any of them was made by another version of slipadapt.
    """
    out = Path(out_dir)
    base = load_baseline(out / BASELINE_DIR)
    sweeps = {p: load_sweep(out / d) for p, d in SWEEP_DIRS.items()}
    comb = load_combinations(out / COMBINE_DIR)
    f5 = load_fig5(out / FIG5_DIR)
    timings = read_json(out / TIMINGS) if (out / TIMINGS).exists() else {}
    calibration = load_calibration(out / CALIBRATE_DIR)
    made = [(BASELINE_DIR, base.metadata), *((SWEEP_DIRS[p], sw.metadata) for p, sw in sweeps.items()),
            (COMBINE_DIR, comb.metadata), (FIG5_DIR, read_json(out / FIG5_DIR / FIG5_FILE).get("metadata"))]
    if calibration:
        made.append((CALIBRATE_DIR, read_json(out / CALIBRATE_DIR / CALIBRATE_FILE).get("metadata")))
    figs = _figures(out, base, sweeps, comb, f5)
    interp = sweeps["angle"].interpretation
    meta = base.metadata
    b = [Heading("Reproduction report: adapting stiffness and attack angle through trial and error", 1),
         Paragraph(f"slipadapt {meta.get('slipadapt_version')}, made {meta.get('created_utc')} on "
                   f"{meta.get('machine')} (Python {meta.get('python')}). Integrator: {_integrator(base)}. "
                   "Every number below was computed by this run; the paper's numbers "
                   "are quoted from its text and tables.")]
    interactive = [(text, href) for text, href in (
        ("the explorer: any rule set's map and any start's lifetime", EXPLORER),
        *((f"Fig. 5{tag.upper()} animated", f"{FIG5_DIR}/{name}") for tag, name in FIG5_ANIMATIONS.items()))
        if (out / href).is_file()]
    if interactive:
        b.append(Links("To look rather than read:", tuple(interactive)))

    b += [Heading("Interpretation used"),
          Paragraph("The paper leaves these choices open (docs/interpretation.md quotes the text for each). "
                    "The straightforward reading is shown beside the one used."),
          Table(("choice", "used", "straightforward reading"),
                tuple((k, str(v), str(PAPER_LITERAL.to_dict()[k])) for k, v in interp.to_dict().items()))]

    # -- headline table -----------------------------------------------------
    rows = [("baseline (§3.1, Fig. 3)", _pct(paper.BASELINE_RATE), _pct(base.success_rate),
             _gap(base.success_rate, paper.BASELINE_RATE))]
    for p, table, name in (("angle", paper.TABLE1, "Table 1"), ("stiffness", paper.TABLE2, "Table 2")):
        sw = sweeps[p]
        rates = sw.success_rates
        rank = sw.positions()
        for i, (rule, v) in enumerate(table):
            j = sw.rules.index(rule)
            rows.append((f"{name} #{i + 1}: {rule}", _pct(v), f"{_pct(rates[j])} (our rank {rank[j]})",
                         _gap(rates[j], v)))
    fig7 = comb.best_pair("paper")
    rows.append(("Fig. 7: Table 1 #1 + Table 2 #1", _pct(paper.FIG7_RATE), _pct(fig7.success_rate),
                 _gap(fig7.success_rate, paper.FIG7_RATE)))
    by_rank = {(c.angle_rank, c.stiffness_rank): c for c in comb.table("paper")}
    for a, s, v in paper.TABLE3:
        c = by_rank[(a, s)]
        rows.append((f"Table 3: angle #{a} + stiffness #{s}", _pct(v), _pct(c.success_rate),
                     _gap(c.success_rate, v)))
    gaps = [abs(float(r[3])) for r in rows[1:]]
    b += [Heading("Every published number beside ours"),
          Paragraph(f"Mean absolute gap over the {len(gaps)} published learning rates (Fig. 7's pair is also "
                    f"Table 3's last row): {np.mean(gaps):.2f} percentage points (largest {max(gaps):.2f}). "
                    f"The baseline is "
                    f"{'reproduced exactly' if base.stable_count == paper.BASELINE_STABLE else 'not reproduced'}."),
          Table(("quantity", "paper", "ours", "gap (points)"), tuple(rows))]

    claims = []
    for p in ("angle", "stiffness"):
        sw = sweeps[p]
        beat = int((sw.success_rates > base.success_rate).sum())
        published = paper.TABLE1 if p == "angle" else paper.TABLE2
        top_cols = {r.column for r, _ in sw.top(5)}
        claims.append((f"every {p} rule set beats the baseline", "yes (all 800)",
                       f"{'yes' if beat == len(sw.rules) else 'no'}: {beat} of {len(sw.rules)}"))
        claims.append((f"top 5 {p} rule sets share the first three rules of {published[0][0]}", "yes",
                       "yes" if top_cols == {published[0][0].column} else
                       "no: " + "; ".join(str(r) for r, _ in sw.top(5))))
    b += [Heading("The paper's claims"), Table(("claim", "paper", "ours"), tuple(claims))]

    b += [Heading("Notes on the published numbers"),
          Paragraph("78.93% and 73.91% (Table 1) cannot be success rates over 1600 starts: no count k gives "
                    "100·k/1600 that rounds to them (the nearest are 78.94% = 1263/1600 and 73.94% = 1183/1600). "
                    "All other published rates are attainable."),
          Paragraph("§3.4 writes the best angle rule as [Increase, Unfixed, Unfixed, 0.67, 0.23] once; Table 1 and "
                    "Fig. 7's caption give Increase, Unfixed, Fixed, which is used here. " + paper.TABLE4_NOTE)]

    # -- figures --------------------------------------------------------------
    b += [Heading("Fig. 3: the non-learning baseline"),
          Paragraph(f"Paper: 60 of 1600 stable (3.75%), a J-shaped region. Ours: {base.stable_count} of "
                    f"{base.grid.size} ({base.success_rate:.2f}%)."),
          Image(figs["fig3_baseline"], "Fig. 3 (ours): pink dots mark starts that are not stable.")]
    for p, fig, name in (("angle", "fig4", "Figs. 4A/4B: adapting the attack angle"),
                         ("stiffness", "fig6", "Figs. 6A/6B: adapting the stiffness")):
        sw = sweeps[p]
        published = paper.TABLE1 if p == "angle" else paper.TABLE2
        top_rows = tuple((str(n + 1), str(r), _pct(v), str(published[n][0]), _pct(published[n][1]))
                         for n, (r, v) in enumerate(sw.top(5)))
        b += [Heading(name),
              Table(("rank", "our top rule set", "ours", "paper's rule set", "paper"), top_rows),
              Image(figs[f"{fig}a_{p}_sweep"], f"{fig[:4].title()}A (ours): all 800 {p} rule sets; red line: "
                    "baseline; red circles: our top 5; black crosses: the paper's top 5."),
              Image(figs[f"{fig}b_{p}_map"], f"{fig[:4].title()}B (ours): starts that fail with our best {p} "
                    "rule set."),
              Image(figs[f"{fig}b_paper_rule_{p}_map"], f"The same map for the paper's best {p} rule set "
                    f"{published[0][0]}.")]
    b += [Heading("Fig. 5: the best angle rule on the distance landscape (k = 20,000 N/m)"),
          Paragraph("Paper: from a start left of the J the rule climbs to the stable region; from the right "
                    "it zig-zags away. Ours, for the paper's best angle rule set " + str(f5.rule) + ":")]
    for tag, life in (("a", f5.successful), ("b", f5.unsuccessful)):
        if life is not None:
            b.append(Image(figs[f"fig5{tag}_lifetime"], f"Fig. 5{tag.upper()} (ours): start α = {life.alpha0:.1f}°, "
                           f"{life.end.label} after {life.episodes} episodes."))
            movie = FIG5_ANIMATIONS[tag]
            if (out / FIG5_DIR / movie).is_file():
                b.append(Image(f"{FIG5_DIR}/{movie}", f"Fig. 5{tag.upper()} animated: every episode of the "
                               "lifetime, with the learner's path over D(α, k) (`slipadapt animate`)."))
    our_best = comb.best_pair("ours")
    published3 = {(a, s): v for a, s, v in paper.TABLE3}
    b += [Heading("Fig. 7 and Table 3: adapting both"),
          Paragraph(f"Paper: the best pair reaches {paper.FIG7_RATE}%; the top 5 of 25 combinations reach "
                    "75.56–76.31% and all use the best angle rule set."),
          Paragraph("The 25 pairs of the paper's own top-5 lists, best 5; the paper's rate for the same pair "
                    "where Table 3 lists it:"),
          Table(("rank", "angle rule set (Table 1 rank)", "stiffness rule set (Table 2 rank)", "ours", "paper"),
                tuple((str(n + 1), f"{c.angle_rule} (#{c.angle_rank})", f"{c.stiffness_rule} (#{c.stiffness_rank})",
                       _pct(c.success_rate), _pct(published3.get((c.angle_rank, c.stiffness_rank))))
                      for n, c in enumerate(comb.table("paper")[:5]))),
          Paragraph("The 25 pairs of our own top-5 lists, best 5:"),
          Table(("rank", "angle rule set (our rank)", "stiffness rule set (our rank)", "ours: our lists"),
                tuple((str(n + 1), f"{c.angle_rule} (#{c.angle_rank})", f"{c.stiffness_rule} (#{c.stiffness_rank})",
                       _pct(c.success_rate)) for n, c in enumerate(comb.table("ours")[:5]))),
          Image(figs["fig7_combined_paper"], f"Fig. 7 (ours) for the paper's pair: {fig7.success_rate:.2f}%."),
          Image(figs["fig7_combined_ours"], f"Fig. 7 for our best pair: {our_best.success_rate:.2f}%.")]

    b += _search_section(out, sweeps, base, comb, interp, made)
    b += _robustness_section(out, made)
    b += learners_section(out, made)
    b += dynamics_section(out, made)

    if calibration:
        b += [Heading("Calibration: which reading reproduces the paper?"),
              Paragraph("Each row is one candidate reading, scored by the mean absolute gap (percentage points) to "
                        "the 15 published learning rates (Tables 1–3, Fig. 7); best first. The default "
                        "interpretation was chosen from this table (docs/interpretation.md)."),
              Table(("reading (differences from the straightforward one)", "all", "Table 1", "Table 2", "Table 3",
                     "Fig. 5B zig-zag"),
                    tuple((s["label"], f"{s['errors']['all']:.2f}", f"{s['errors']['table1']:.2f}",
                           f"{s['errors']['table2']:.2f}", f"{s['errors']['table3']:.2f}",
                           "yes" if s["zigzag_right"] else "no") for s in calibration))]
    b += _factorial_section(out, made)
    if timings:
        b += [Heading("How long each part took"),
              Table(("part", "seconds"), tuple((k, f"{v:.1f}") for k, v in timings.items()))]
    b[1:1] = version_notice(out, made)
    return b


def _robustness_section(out: Path, made: list | None = None) -> list:
    """Beyond the paper: the robustness study, if ``out/robustness`` holds one (``reproduce --robustness``);
    its (name, metadata) is added to ``made``."""
    where = out / ROBUSTNESS_DIR
    b = [Heading("Beyond the paper: do the conclusions survive other integrators, noise and readings?")]
    if not (where / ROBUSTNESS_SUMMARY).exists():
        return b + [Paragraph(f"Not run. `slipadapt reproduce --robustness` (or `slipadapt robustness --out "
                              f"{where}`, then `slipadapt report --out {out}`) reruns the baseline, both sweeps, "
                              "Fig. 7 and Table 3 under Euler at 0.5 and 0.1 ms, in continuous time, with noisy "
                              "start states and with noisy measurements of D (docs/robustness.md).")]
    study = load_robustness(where)
    if made is not None:
        made.append((ROBUSTNESS_DIR, study.get("metadata")))
    b.append(Paragraph("Verdict. " + study["verdict"]["text"]))
    rows = []
    for c in study["conditions"]:
        held = sum(c["claims"].values())
        rho = ["—" if c[k] is None else f"{c[k]:.3f}" for k in ("spearman_angle", "spearman_stiffness")]
        seeds = c.get("seeds")
        spread = c.get("spread") or {}

        def shown(key, value, fmt):
            # the best rule sets are those of the best mean rate: their own interval, not the per-seed best's
            own = {"best_angle_rate": c["top_angle"][0].get("ci95"),
                   "best_stiffness_rate": c["top_stiffness"][0].get("ci95")}
            ci = own[key] if key in own else (spread.get(key) or {}).get("ci95")
            return f"{value:{fmt}}" + (f" ({ci[0]:{fmt}}–{ci[1]:{fmt}})" if ci else "")

        rows.append((f"{c['reading']}/{c['name']}", f"{seeds} seeds" if seeds else "—",
                     f"{shown('baseline_stable', c['baseline_stable'], 'g' if not seeds else '.1f')} of "
                     f"{c['starts']}",
                     shown("best_angle_rate", c["top_angle"][0]["success_rate"], ".2f") + "%",
                     shown("best_stiffness_rate", c["top_stiffness"][0]["success_rate"], ".2f") + "%",
                     shown("fig7_success_rate", c["fig7_success_rate"], ".2f") + "%", rho[0], rho[1],
                     f"{held} of {len(c['claims'])}"))
    b.append(Paragraph("For a noisy condition each number is its mean over the seeds, with a 95% interval of "
                       "the mean in brackets; the best rule sets are those with the best mean rate, a claim is "
                       "held only if it held under every seed, and ρ is the mean of the seeds' ρ."))
    b.append(Table(("reading/condition", "seeds", "baseline", "best angle", "best stiffness", "Fig. 7 pair",
                    "Spearman ρ angle", "Spearman ρ stiffness", "claims held"), tuple(rows)))
    for reading in dict.fromkeys(c["reading"] for c in study["conditions"]):
        steps = [c for c in study["conditions"] if c["reading"] == reading and not c.get("seeds")
                 and (c["integrator"] == "exact" or c["name"].startswith(("paper", "euler-")))]
        steps.sort(key=lambda c: (c["integrator"] == "exact", -c["dt"]))
        if len(steps) > 1 and steps[-1]["integrator"] == "exact":
            head = ("rule set", "paper") + tuple("exact" if c["integrator"] == "exact"
                                                 else f"Euler {c['dt'] * 1e3:g} ms" for c in steps)
            rows = []
            for table in ("table1", "table2"):
                for n, entry in enumerate(steps[0][table]):
                    rows.append((f"{'Table 1' if table == 'table1' else 'Table 2'} #{n + 1} [{entry['rule']}]",
                                 _pct(entry["paper"])) + tuple(_pct(c[table][n]["success_rate"]) for c in steps))
            rows.append(("Fig. 7 pair", _pct(paper.FIG7_RATE)) + tuple(_pct(c["fig7_success_rate"]) for c in steps))
            b += [Paragraph(f"The paper's rule sets as Euler's step shrinks towards continuous time ({reading} "
                            "reading):"), Table(head, tuple(rows))]
    if study.get("convergence"):
        b += [Paragraph("Euler's baseline map against the continuous-time one, by step:"),
              Table(("Δt (s)", "stable (Euler)", "stable (exact)", "cells that differ"),
                    tuple((f"{r['dt']:g}", str(r["stable"]), str(r["exact_stable"]), str(r["differing_cells"]))
                          for r in study["convergence"]))]
    for reading in ("default", "literal"):
        if (where / f"summary_{reading}.png").exists():
            b.append(Image(f"{ROBUSTNESS_DIR}/summary_{reading}.png",
                           f"The headline rates under each condition, {reading} reading, with their 95% interval "
                           "over the seeds of a noisy condition; dashed lines: the paper's."))
        if (where / f"maps_{reading}.png").exists():
            b.append(Image(f"{ROBUSTNESS_DIR}/maps_{reading}.png",
                           f"Figs. 4B, 6B and 7 under Euler at 1 ms (top) and in continuous time (bottom), "
                           f"{reading} reading."))
    return b


def _factorial_section(out: Path, made: list | None = None) -> list:
    """The full factorial of readings, if ``out/calibrate`` holds one (``calibrate --factorial``); its
    (name, metadata) is added to ``made``."""
    from ..results.calibration import FACTORIAL_FILE, load_factorial

    result = load_factorial(out / CALIBRATE_DIR)
    if result is None:
        return []
    if made is not None:
        made.append((f"{CALIBRATE_DIR}/{FACTORIAL_FILE}", result.get("metadata")))
    small = result["claims_text"]["small"]
    texts = small | result["claims_text"]["sweep"]
    best, default = result["best"], result["default"]
    ties = [r for r in result["readings"] if r["claims_held"] == best["claims_held"]
            and abs(r["errors"]["all"] - best["errors"]["all"]) < 1e-9]
    words = (f"All {result['n_readings']} readings of the open choices (every combination of the options of "
             f"docs/interpretation.md), each scored on the paper's 15 published rates and on {len(small)} "
             "claims of the text those rule sets can check, ranked by claims held, then by the mean gap. "
             f"The best reading is {'the default' if best['is_default'] else best['label']}: mean gap "
             f"{best['errors']['all']:.2f} points (Table 1 {best['errors']['table1']:.2f}, Table 2 "
             f"{best['errors']['table2']:.2f}, Table 3 {best['errors']['table3']:.2f}), "
             f"{best['claims_held']} of {len(small)} claims.")
    if len(ties) > 1:
        words += (f" {len(ties)} readings tie with it: they differ only in choices that the published rule sets "
                  "cannot feel.")
    if default is not None and not best["is_default"]:
        words += f" The default ranks {default['rank']} (mean gap {default['errors']['all']:.2f})."
    b = [Heading("Calibration: every reading of the open choices"), Paragraph(words),
         Table(("rank", "reading", "claims held", "mean gap", "Table 1", "Table 2", "Table 3", "Fig. 7"),
               tuple((str(r["rank"]), r["label"] + (" (default)" if r["is_default"] else ""), str(r["claims_held"]),
                      f"{r['errors']['all']:.2f}", f"{r['errors']['table1']:.2f}", f"{r['errors']['table2']:.2f}",
                      f"{r['errors']['table3']:.2f}", _pct(r["fig7"])) for r in result["readings"][:12]))]
    b.append(Table(("claim", "readings under which it holds"),
                   tuple((texts[k], f"{sum(r['claims'][k] for r in result['readings'])} of {result['n_readings']}")
                         for k in small)))
    if result["full"]:
        b.append(Paragraph(f"Both 800-rule sweeps for the {len(result['full'])} best readings: which claims hold "
                           "under every one of them."))
        b.append(Table(("claim", f"held under all {len(result['full'])}"),
                       tuple((texts[k], "yes" if ok else "no") for k, ok in result["held_under_all_full"].items())))
    return b


def _search_section(out: Path, sweeps, base, comb, interp, made: list | None = None) -> list:
    """Beyond §3.4: the combined search over all 640,000 pairs, if ``out/search-combined`` holds one; its
    (name, metadata) is added to ``made`` if it is shown."""
    where = out / SEARCH_DIR
    b = [Heading("Beyond the paper: every angle rule set × every stiffness rule set")]
    state, done, total = search_state(where)
    if state == "unfinished":
        return b + [Paragraph(f"{where} holds an unfinished search ({done} of {total} chunks); run the same "
                              f"`slipadapt search combined` command again to finish it, then `slipadapt report "
                              f"--out {out}`.")]
    if state == "none":
        return b + [Paragraph(f"Not run. The paper tested 25 of the 640,000 pairs (§3.4: testing all "
                              f"'would take just under 1 year'). Run `slipadapt search combined --out "
                              f"{where}` (resumable; docs/benchmarks.md gives its time on our machine), "
                              f"then `slipadapt report --out {out}`.")]
    search = load_search(where)
    if (search.interpretation != interp or search.grid != base.grid
            or search.params != base.params.to_dict() or search.integrator != base.integrator):
        return b + [Paragraph(f"{where} holds a search made with another interpretation, grid, integrator or "
                              "model constants than this study; it is not shown.")]
    if made is not None:
        made.append((SEARCH_DIR, search.metadata))
    full = search.pair.size == N_PAIRS
    scope = "all 640,000 pairs" if full else f"a uniform random sample of {search.pair.size:,} of the 640,000 pairs"
    where_ = "the whole search" if full else "the sample"
    best_ = "best pair" if full else "best sampled pair"
    rank_in = {p: sweeps[p].positions() for p in sweeps}
    index = {p: {r: i for i, r in enumerate(sweeps[p].rules)} for p in sweeps}
    best_single = max(float(sweeps[p].success_rates.max()) for p in sweeps)
    fig7 = comb.best_pair("paper")
    order = search.ranking()
    rates = search.success_rates

    def described(pos):
        a, s = search.rules(int(pos))
        return (f"{a.behaviour(interp.amount_pairing)} (#{rank_in['angle'][index['angle'][a]]})",
                f"{s.behaviour(interp.amount_pairing)} (#{rank_in['stiffness'][index['stiffness'][s]]})")

    top = []
    for n, (pos, count) in enumerate(_best_behaviours(search, interp, 10)):
        a, s = described(pos)
        published = (f"#{n + 1}: angle #{paper.TABLE3[n][0]} + stiffness #{paper.TABLE3[n][1]}, "
                     f"{_pct(paper.TABLE3[n][2])}") if n < len(paper.TABLE3) else ""
        top.append((str(search.rank(pos)), a, s, str(count), _pct(float(rates[pos])), published))
    b += [Paragraph(f"The search covers {scope}, each over the {search.grid.size} starts "
                    f"({search.pair.size * search.grid.size:,} lifetimes), with the interpretation above. "
                    "A rule set's rank in our own single-parameter sweep is given in brackets."),
          Heading(f"Table 3 over {where_}: the best pairs", 3),
          Paragraph("R5 is unused (written ·) when no Fixed change takes the amount R5 (an Increase rule set "
                    "whose decreases are Unfixed, for example), so pairs that differ only there give the same "
                    "lifetimes; each such group is one row, with the number of pairs it stands for (a rule "
                    "set's sweep rank is that of its R5 = 0.01 member)."),
          Table(("rank", "angle rule set (angle sweep rank)", "stiffness rule set (stiffness sweep rank)", "pairs",
                 "ours", "paper's Table 3 (25 pairs tested)"), tuple(top))]
    rows = []
    for a_rank, s_rank, v in paper.TABLE3:
        a, s = paper.TABLE1[a_rank - 1][0], paper.TABLE2[s_rank - 1][0]
        pos = search.position(a, s)
        rows.append((f"angle #{a_rank} + stiffness #{s_rank}", _pct(v),
                     "—" if pos is None else _pct(float(rates[pos])),
                     "not in the sample" if pos is None else f"{search.rank(pos):,}"))
    best = float(rates[order[0]])
    beat_single = int((rates > best_single).sum())
    beat_base = int((rates > base.success_rate).sum())
    b += [Heading(f"The paper's Table 3 pairs within {where_}", 3),
          Table(("pair (paper's ranks)", "paper", "ours", f"our rank of {search.pair.size:,}"), tuple(rows)),
          Paragraph(f"The {best_} reaches {best:.2f}% against {fig7.success_rate:.2f}% for the paper's Fig. 7 pair "
                    f"in our run (paper: {paper.FIG7_RATE}%, and at most {max(v for *_, v in paper.TABLE3)}% in its "
                    f"Table 3). {beat_single:,} pairs ({100 * beat_single / search.pair.size:.2f}%) beat the best "
                    f"single-parameter rule set ({best_single:.2f}%); {beat_base:,} "
                    f"({100 * beat_base / search.pair.size:.2f}%) beat the baseline ({base.success_rate:.2f}%).")]
    figs = _search_figures(out, search, {"baseline": base.success_rate, "best single rule set": best_single,
                                         "paper's Fig. 7 pair (ours)": fig7.success_rate, best_: best})
    b += [Image(figs["search_table"], "Success rate of every searched pair: rows angle rule sets, columns "
                "stiffness rule sets, in blocks of 100 by R1–R3 (I/D: Increase/Decrease, F/U: Fixed/Unfixed)."),
          Image(figs["search_histogram"], "How the pairs' success rates are distributed (log scale).")]
    return b


def _best_behaviours(search, interp, n: int) -> list[tuple[int, int]]:
    """The ``n`` best distinct pair behaviours: (position of the first such pair, pairs that act alike).

    Pairs whose rule sets differ only in an unused R5 give the same lifetimes,
    hence the same success count, so every member of a group sits in one run
    of equal counts in the ranking; scanning ends once the count drops below
    that of the n-th group.
    """
    groups: dict[tuple[str, str], list[int]] = {}
    last = None
    for pos in search.ranking():
        if last is not None and search.successes[pos] < last:
            break
        a, s = search.rules(int(pos))
        key = (a.behaviour(interp.amount_pairing), s.behaviour(interp.amount_pairing))
        if key in groups:
            groups[key][1] += 1
        elif len(groups) < n:
            groups[key] = [int(pos), 1]
            if len(groups) == n:
                last = search.successes[pos]
    return [(pos, count) for pos, count in groups.values()]


def _search_figures(out: Path, search, marks: dict[str, float]) -> dict[str, str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .figures import plot_search_histogram, plot_search_table, save_figure

    paths = {}
    _, ax = plt.subplots(figsize=(7.5, 6.5), layout="constrained")
    save_figure(plot_search_table(search, ax), out / FIGURES_DIR / "search_table.png")
    paths["search_table"] = f"{FIGURES_DIR}/search_table.png"
    save_figure(plot_search_histogram(search, marks), out / FIGURES_DIR / "search_histogram.png")
    paths["search_histogram"] = f"{FIGURES_DIR}/search_histogram.png"
    return paths


def write_report(out_dir: Path) -> tuple[Path, Path]:
    """Write ``report.md`` and ``report.html`` (and the figures) into ``out_dir``."""
    out = Path(out_dir)
    blocks = build_report(out)
    md, page = out / "report.md", out / "report.html"
    write_bytes(md, to_markdown(blocks).encode())
    write_bytes(page, to_html(blocks, "slipadapt reproduction report").encode())
    return md, page


COPES, DEGRADES = 0.9, 0.5
"""The verdict of the environment study: a learner *copes* with a condition where it keeps at least 90% of
its success rate on flat ground with a new leg, *degrades* where it keeps 50–90%, and *fails* below that.
Fixed before the study ran; they sort the numbers into words and are not fitted to them."""


def _word(kept: float) -> str:
    return "copes" if kept >= COPES else "degrades" if kept >= DEGRADES else "fails"


def _episodes(n: float | None) -> str:
    return "" if n is None else f" (median {n:g} episode{'' if n == 1 else 's'})"


def environment_verdict(summary: dict) -> list[str]:
    """One plain line per learner: which conditions it copes with, degrades under or fails (issue 13).

    Each learner is judged against its own rate on flat ground with a new
    leg (``wear-0%``); the changes in mid-life are judged by recovery, not by
    the success rate, which most lifetimes reach before the change. The
    baseline is not a learner and gets no verdict.
    """
    by = {c["name"]: {r["learner"]: r["success_rate"] for r in c["results"]} for c in summary["conditions"]}
    flat = by.get("wear-0%") or by.get("rough-0cm")
    if flat is None:
        return []
    midlife = {r["change"] for r in summary.get("recovery", [])}
    lines = []
    for learner in flat:
        if learner == "baseline":
            continue
        words: dict[str, list[str]] = {"copes": [], "degrades": [], "fails": []}
        for c in summary["conditions"]:
            if c["name"] in ("wear-0%", "rough-0cm") or c["name"] in midlife:
                continue
            rate = by[c["name"]][learner]
            kept = rate / flat[learner] if flat[learner] else float("nan")
            if kept == kept:
                words[_word(kept)].append(f"{c['name']} ({rate:.1f}%)")
        rec = [r for r in summary.get("recovery", []) if r["learner"] == learner]
        tail = "; ".join(f"after {r['change']}, {100 * (r['recovered_share'] or 0):.0f}% of the lifetimes "
                         f"stable before it are stable again{_episodes(r['median_episodes'])}" for r in rec)
        parts = [f"{w} with {', '.join(v)}" for w, v in words.items() if v]
        lines.append(f"- **{learner}** (flat ground: {flat[learner]:.1f}%): " + "; ".join(parts)
                     + (f". Mid-life: {tail}." if tail else "."))
    return lines


def environment_section(summary: dict, figures: dict[str, str]) -> list[str]:
    """The environment study as a report section (Markdown lines): its table, figures and verdict."""
    names = [r["learner"] for r in summary["conditions"][0]["results"]]
    lines = ["## Changing ground and ageing legs (§4, issue 13)", "",
             "Success rate (%) of each learner from the 1600 starts under each condition; rough ground and the "
             "mid-life change to rough ground are means over ground seeds with Student's t 95% interval of the "
             "mean.", "",
             "| condition | seeds | " + " | ".join(names) + " |", "|---|---|" + "---|" * len(names)]
    for c in summary["conditions"]:
        cells = []
        for r in c["results"]:
            ci = f" [{r['ci95'][0]:.1f}, {r['ci95'][1]:.1f}]" if r["ci95"] else ""
            cells.append(f"{r['success_rate']:.2f}{ci}")
        lines.append(f"| {c['name']} | {c['seeds']} | " + " | ".join(cells) + " |")
    lines += [""] + [f"![{k}]({v})" for k, v in figures.items()] + [""]
    if summary.get("recovery"):
        lines += ["Changes in mid-life (from episode 20, 0-based): lifetimes of 100 episodes that go on after "
                  "success, the learner holding its parameters while episodes are stable and learning again "
                  "after a fall.", "",
                  "| change | learner | stable before | stable again | first episode after already stable | "
                  "median episodes |", "|---|---|---|---|---|---|"]
        for r in summary["recovery"]:
            share = "—" if r["recovered_share"] is None else f"{100 * r['recovered_share']:.1f}%"
            first = "—" if r["unaffected_share"] is None else f"{100 * r['unaffected_share']:.1f}%"
            med = "—" if r["median_episodes"] is None else f"{r['median_episodes']:g}"
            lines.append(f"| {r['change']} | {r['learner']} | {r['stable_before']} | {share} | {first} | {med} |")
        lines.append("")
    lines += [f"Verdict (copes: keeps ≥ {COPES:.0%} of its flat-ground rate; degrades: {DEGRADES:.0%}–{COPES:.0%}; "
              "fails: less):", ""] + environment_verdict(summary) + [""]
    return lines


LEARNER_FIGURES = {"held out": "held_out.png", **{f: f"convergence_{f}.png" for f in
                                                  ("paper", "direction", "adaptive", "fall")}}
"""Figures of the learner campaign, in ``learners/``."""


def _fmt_values(values: dict) -> str:
    return ", ".join(f"{k} = {v:.4g}" if isinstance(v, float) else f"{k} = {v}" for k, v in values.items())


def learner_blocks(summary: dict, prefix: str = "") -> list:
    """The learner campaign (issue 14) as report blocks: the family × method table, the paper's learners on
    the same starts, the best learner of each family written out, the verdict on the goal and the figures
    (``prefix``: where the figures lie, relative to the report)."""
    held = " + ".join(f"{h['starts']} ({h['n_starts']})" for h in summary["held_out"])
    b = [Heading("Beyond the paper: better learners, judged on starts they never saw"),
         Paragraph(f"Each family's parameters optimised on the 1600 training starts by each method, "
                   f"{summary['seeds']} seed{'s' if summary['seeds'] != 1 else ''} of {summary['budget']} "
                   f"candidates each; the learner shown for a "
                   f"family and method is the run with the best training rate (chosen without looking at any "
                   f"held-out start), then scored on the held-out starts ({held}) under Euler at 1 ms and under "
                   f"exact. Rates in %."),
         Table(("family", "method", "training (Euler)", "seeds' training rates", "held out, Euler",
                "held out, exact", "midpoints / random, Euler"),
               tuple((r["family"], r["method"], _pct(r["training_rate"]),
                      " ".join(f"{v:.1f}" for v in r["seed_training_rates"]),
                      _pct(r["rates"]["euler"]["held_out"]), _pct(r["rates"]["exact"]["held_out"]),
                      f"{r['rates']['euler']['midpoints']:.2f} / {r['rates']['euler']['random']:.2f}")
                     for r in summary["rows"])),
         Paragraph("The paper's learners on the same starts:"),
         Table(("learner", "training, Euler", "training, exact", "held out, Euler", "held out, exact"),
               tuple((f"{p['preset']}: {p['source']}", _pct(p["rates"]["euler"]["training"]),
                      _pct(p["rates"]["exact"]["training"]), _pct(p["rates"]["euler"]["held_out"]),
                      _pct(p["rates"]["exact"]["held_out"])) for p in summary["paper"])),
         Paragraph("The best learner of each family (by training rate), in full:")]
    b.append(Table(("family", "found by", "held out, Euler / exact", "parameters"),
                   tuple((f, f"{v['method']}, seed {v['seed']}",
                          f"{v['rates']['euler']['held_out']:.2f} / {v['rates']['exact']['held_out']:.2f}",
                          _fmt_values(v["candidate"])) for f, v in summary["best"].items())))
    goal = summary["goal"]
    met = summary["goal_met_by"]
    both = {f: min(v["rates"]["euler"]["held_out"], v["rates"]["exact"]["held_out"])
            for f, v in summary["best"].items()}
    top = max(both, key=both.get)
    search = next((p for p in summary["paper"] if p["preset"] == "search-best"), None)
    verdict = (f"Goal ({goal:.0f}% on the held-out starts under both integrators): "
               + (f"met by {', '.join(met)}." if met else "not met.")
               + f" The best is the {top} family's learner, {both[top]:.2f}% under the worse of the two.")
    if search is not None:
        verdict += (f" Against it: the paper's best, Table 1's 78.93% (its own grid); the search's best pair, "
                    f"{search['rates']['euler']['training']:.2f}% on its training starts and "
                    f"{search['rates']['euler']['held_out']:.2f}% / {search['rates']['exact']['held_out']:.2f}% "
                    f"held out (Euler / exact).")
    b.append(Paragraph(verdict))
    b += [Image(f"{prefix}{name}", caption) for caption, name in LEARNER_FIGURES.items()
          if caption == "held out" or caption in summary["families"]]
    return b


def learners_section(out: Path, made: list | None = None) -> list:
    """The learner campaign, if ``out/learners`` holds one (``reproduce --optimize``); its (name, metadata)
    is added to ``made``."""
    path = out / LEARNERS_DIR / "learners.json"
    if not path.is_file():
        return [Heading("Beyond the paper: better learners, judged on starts they never saw"),
                Paragraph(f"Not run. `slipadapt reproduce --optimize` adds a short campaign (every rule family × "
                          f"every optimiser, one seed of 60 candidates; or `slipadapt learners --out "
                          f"{out / LEARNERS_DIR}` for the full one, then `slipadapt report --out {out}`): rule "
                          "families optimised on the grid and judged, with the paper's learners, on 5521 starts "
                          "none of them saw (docs/learners.md).")]
    summary = read_json(path)
    if made is not None:
        made.append((LEARNERS_DIR, summary.get("metadata")))
    return learner_blocks(summary, f"{LEARNERS_DIR}/")
