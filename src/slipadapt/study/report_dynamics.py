"""The report's "Dynamics" section (issue 15), built from ``dynamics/gaits.json`` and the viability results.

Reads stored results only; never simulates.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..results.store import read_json
from ..results.study_dir import DYNAMICS_DIR
from .document import Heading, Image, Paragraph, Table

NO_APEX_KEY = ("differ: no stable gait; the start's orbit loses its forward apex (backwards or downward lift-off) "
               "within the episode, but the body is still up at its end")

_EXPLAIN = {
    "differ: a stable gait, but the start lies outside its basin":
        "a stable gait exists, but the paper's start (y0 = 1 m) lies outside its basin, so the episode falls",
    "differ: no stable gait, and the start's orbit fails only after the episode's end":
        "no stable gait, but the instability is slow: the start's orbit fails only after the episode's end, "
        "so the episode is too short to see it",
    NO_APEX_KEY:
        "no stable gait; the start's orbit leaves the ground backwards or downwards before the episode's end, "
        "which ends the apex-to-apex map, but the body does not fall before the end",
    "differ: no stable gait found, but the start's orbit settles at a gait between two samples":
        "the sampling missed a stable gait that the start's orbit settles at",
    "differ: no stable gait found, and the start's orbit neither fails nor settles":
        "no stable gait was found, yet the start's orbit neither fails nor settles within the strides allowed "
        "(another attractor, such as a cycle of period 2)",
    "differ: Euler's verdict is not the exact model's (Euler's energy drift)":
        "Euler's verdict differs from the exact model's: its energy drifts",
    "differ: unexplained": "none of the above explains these",
}


def _rate(n: int, total: int) -> str:
    return f"{n} ({100.0 * n / total:.2f}%)" if total else str(n)


def gait_blocks(record: dict, prefix: str = "") -> list:
    """Report blocks of one gait directory's ``gaits.json`` (``prefix``: where its figures lie)."""
    g = record["gaits"]
    grid = g["grid"]
    b = [Heading("Beyond the paper: why the J has its shape (apex return maps, periodic gaits, viability)"),
         Paragraph(f"The apex return map y_(n+1) = P(y_n) of the exact model at E = {g['energy']:.1f} J"
                   + (" (the start's: apex 1 m at 5 m/s, §2.1)" if record.get("start_energy") else "")
                   + f", over {grid['n_alpha']} × {grid['n_stiffness']} (α, k), {g['samples']} apex heights "
                   f"each. A periodic gait is a fixed point y* = P(y*), self-stable when |P′(y*)| < 1 (Seyfarth "
                   f"et al. 2002). Of the {g['cells']} (α, k), {_rate(g['with_fixed_point'], g['cells'])} have a "
                   f"periodic gait, {_rate(g['with_stable_gait'], g['cells'])} a stable one, and from "
                   f"{_rate(g['start_in_basin'], g['cells'])} an apex at y0 = {g['start_height']:g} m reaches "
                   "it.")]
    ex = record.get("example")
    if ex:
        pts = "; ".join(f"y* = {f['apex_height']:.4f} m, P′ = {f['slope']:.3f} "
                        f"({'stable' if f['stable'] else 'unstable'})" for f in ex["fixed_points"]) or "none"
        b.append(Paragraph(f"At α = {ex['alpha']:g}°, k = {ex['stiffness']:g} N/m: {pts}."))
    ov = record.get("overlay")
    if ov:
        names = list(ov["integrators"])
        reasons = ov["reasons"]
        total = sum(ov["integrators"][names[0]]["counts"].values())
        rows = [("stable for 10 s (Fig. 3)",) + tuple(str(ov["integrators"][n]["stable_10s"]) for n in names),
                ("a stable gait",) + tuple(str(ov["integrators"][n]["stable_gait"]) for n in names),
                ("the start in its basin",) + tuple(str(ov["integrators"][n]["start_in_basin"]) for n in names),
                ("agree",) + tuple(_rate(ov["integrators"][n]["agree"], total) for n in names)]
        rows += [(r,) + tuple(str(ov["integrators"][n]["counts"][r]) for n in names) for r in reasons]
        b += [Paragraph(f"Set beside the 10-s simulation map (Fig. 3) on its {total} starts: a start agrees when "
                        "a stable gait exists exactly where the episode is still up at its end."),
              Table(("", *names), tuple(rows))]
        notes = []
        for r in reasons[reasons.index("differ: a stable gait, but the start lies outside its basin"):]:
            counts = {n: ov["integrators"][n]["counts"][r] for n in names}
            if any(counts.values()):
                shown = ", ".join(f"{c} under {n}" for n, c in counts.items() if c)
                notes.append(f"{shown}: {_EXPLAIN.get(r, r)}")
        for n in names:
            drift = ov["integrators"][n]["energy_change_of_drift_cells"]
            if drift:
                notes.append(f"those {n} episodes change their energy by {np.median(np.abs(drift)):.1%} "
                             f"(median of |ΔE/E| over 10 s; the exact model conserves it to 1e-11)")
        if notes:
            unexplained = sum(ov["integrators"][n]["counts"]["differ: unexplained"] for n in names)
            lead = "Every difference explained. " if unexplained == 0 else "The differences. "
            b.append(Paragraph(lead + "; ".join(notes) + "."))
    for caption, name in record["figures"].items():
        b.append(Image(f"{prefix}{name}", caption))
    return b


def viability_blocks(summaries: list[tuple[str, dict]]) -> list:
    """Report blocks of viability results: (directory relative to the report, ``viability.json``) pairs."""
    if not summaries:
        return []
    b = [Paragraph("Viability in vibly's sense: states are apex heights at the start's energy, actions the attack "
                   "angle of the next stride (the paper's 20–90°). The viability kernel is the set of states from "
                   "which some choice of angles keeps the body running for ever; a state's measure is the share "
                   "of angles that keep it in the kernel."),
         Table(("k (N/m)", "kernel (share of states)", "kernel (apex heights, m)", "mean measure in kernel",
                "largest measure"),
               tuple((f"{s['stiffness']:g}", f"{s['kernel_share']:.1%}",
                      ", ".join(f"{lo:.3f}–{hi:.3f}" for lo, hi in s["kernel_intervals"]) or "empty",
                      f"{s['mean_measure_in_kernel']:.3f}", f"{s['max_measure']:.3f}") for _, s in summaries))]
    b += [Image(f"{d}/viability.png", f"viability, k = {s['stiffness']:g} N/m") for d, s in summaries]
    return b


def dynamics_section(out: Path, made: list | None = None) -> list:
    """The "Dynamics" section, if ``out/dynamics`` holds one (``reproduce --dynamics``); the (name, metadata)
    of each result it reads is added to ``made``."""
    where = Path(out) / DYNAMICS_DIR
    if not (where / "gaits.json").is_file():
        return [Heading("Beyond the paper: why the J has its shape (apex return maps, periodic gaits, viability)"),
                Paragraph(f"Not run. `slipadapt reproduce --dynamics` (or `slipadapt gaits --out {where}`, then "
                          f"`slipadapt report --out {out}`) adds the apex return map's periodic gaits over (α, k), "
                          "their overlay on Fig. 3 and viability kernels (docs/dynamics.md).")]
    record = read_json(where / "gaits.json")
    b = gait_blocks(record, f"{DYNAMICS_DIR}/")
    found = [(f"{DYNAMICS_DIR}/{p.parent.name}", read_json(p))
             for p in sorted(where.glob("viability-k*/viability.json"))]
    found.sort(key=lambda item: item[1]["stiffness"])
    if made is not None:
        made.extend([(DYNAMICS_DIR, record.get("provenance")), *((d, s.get("metadata")) for d, s in found)])
    return b + viability_blocks(found)
