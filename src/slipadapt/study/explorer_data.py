"""What the explorer page holds: stored results turned into one JSON-ready payload (issue 16).

Every block is built from the result types of :mod:`slipadapt.results` and
the paper's numbers (:mod:`slipadapt.model.paper`); nothing here simulates.
Large arrays travel as :func:`packed` blocks (little-endian bytes, zlib
compressed, base64), which the page inflates with the browser's own
``DecompressionStream``. ``docs/explorer.md`` documents the payload.

Maps are indexed by start: start ``s`` is (α = ``grid.alpha[s // n_k]``,
k = ``grid.stiffness[s % n_k]``), the order of ``Grid.pairs`` and of every
stored sweep.
"""

from __future__ import annotations

import base64
import zlib

import numpy as np

from ..model import paper
from ..model.status import LifetimeEnd

PAYLOAD_FORMAT = 1
"""Version of the payload's layout (``docs/explorer.md``)."""
DTYPES = {"uint8": "<u1", "int16": "<i2", "uint16": "<u2", "int32": "<i4", "float32": "<f4", "float64": "<f8"}
"""The array types a packed block may hold, by the name the page's typed arrays use."""
NOT_SEARCHED = 65535
"""Success count of a pair the search did not run, in the search's 800 × 800 table (uint16)."""


def packed(array, dtype: str) -> dict:
    """``array`` as a block the page inflates: ``{"dtype", "shape", "data"}`` (zlib + base64, little-endian)."""
    a = np.ascontiguousarray(np.asarray(array).astype(DTYPES[dtype]))
    return {"dtype": dtype, "shape": list(a.shape),
            "data": base64.b64encode(zlib.compress(a.tobytes(), 6)).decode("ascii")}


def packed_codes(codes) -> dict:
    """Codes 0–3 (outcomes of lifetimes) four to a byte, base64 without compression: ``{"dtype": "code2", ...}``.

    Code ``i`` sits in bits 2·(i mod 4) of byte i // 4. The page decodes these at once, without the
    browser's asynchronous decompression, because a map must be drawn within 200 ms of a click.
    """
    c = np.ascontiguousarray(np.asarray(codes).astype(np.uint8))
    if c.size and c.max() > 3:
        raise ValueError("code2 holds codes 0–3 only")
    flat = np.concatenate([c.ravel(), np.zeros(-c.size % 4, np.uint8)]).reshape(-1, 4)
    byte = (flat[:, 0] | flat[:, 1] << 2 | flat[:, 2] << 4 | flat[:, 3] << 6).astype(np.uint8)
    return {"dtype": "code2", "shape": list(c.shape), "data": base64.b64encode(byte.tobytes()).decode("ascii")}


def unpacked(block: dict) -> np.ndarray:
    """The array of a :func:`packed` or :func:`packed_codes` block (tests read the payload back with it)."""
    if block["dtype"] == "code2":
        byte = np.frombuffer(base64.b64decode(block["data"]), np.uint8)
        codes = np.stack([(byte >> shift) & 3 for shift in (0, 2, 4, 6)], axis=1).ravel()
        return codes[:int(np.prod(block["shape"]))].reshape(block["shape"])
    raw = zlib.decompress(base64.b64decode(block["data"]))
    return np.frombuffer(raw, DTYPES[block["dtype"]]).reshape(block["shape"])


CONSTANT_FLAGS = {"mass": "--mass", "rest_length": "--rest-length", "gravity": "--gravity", "dt": "--dt",
                  "duration": "--duration", "vx0": "--speed", "y0": "--height"}
"""The command-line option of each model constant (``slipadapt lifetime --help``)."""
INTERPRETATION_FLAGS = {"alpha_min": "--learn-alpha-min", "alpha_max": "--learn-alpha-max"}
"""Options of the open choices whose names are not the field's with dashes."""


def lifetime_options(interpretation, params, integrator: str) -> list[str]:
    """The ``slipadapt lifetime`` options that give a lifetime the stored settings: the integrator, each open
    choice and each constant that differs from its default (the page appends them to the rule options)."""
    from ..model.integrators import EULER
    from ..model.interpretation import DEFAULT, INTERPRETATION_FIELDS
    from ..model.params import SLIPParams

    opts = [] if integrator == EULER else ["--integrator", integrator]
    ours, default = interpretation.to_dict(), DEFAULT.to_dict()
    for name in INTERPRETATION_FIELDS:
        if ours[name] != default[name]:
            opts += [INTERPRETATION_FLAGS.get(name, "--" + name.replace("_", "-")), str(ours[name])]
    paper_params = SLIPParams()
    for name, flag in CONSTANT_FLAGS.items():
        if getattr(params, name) != getattr(paper_params, name):
            opts += [flag, repr(float(getattr(params, name)))]
    return opts


class Pool:
    """Packed blocks stored once each: equal blocks share one position (the payload's ``pool``)."""

    def __init__(self) -> None:
        self.blocks: list[dict] = []
        self._where: dict[tuple[str, str], int] = {}

    def add(self, block: dict) -> int:
        """The position of ``block`` in :attr:`blocks`, appending it if no equal block is there."""
        key = (block["dtype"], block["data"])
        if key not in self._where:
            self._where[key] = len(self.blocks)
            self.blocks.append(block)
        return self._where[key]


def grid_block(grid) -> dict:
    """The grid's angles (°) and stiffnesses (N/m), and its settings."""
    return {"alpha": grid.alpha_deg.tolist(), "stiffness": grid.stiffness.tolist(), "settings": grid.to_dict()}


def paper_block() -> dict:
    """The paper's published numbers the page sets beside ours (:mod:`slipadapt.model.paper`)."""
    return {"baseline_stable": paper.BASELINE_STABLE, "baseline_total": paper.BASELINE_TOTAL,
            "baseline_rate": paper.BASELINE_RATE,
            "table1": [[str(r), v] for r, v in paper.TABLE1], "table2": [[str(r), v] for r, v in paper.TABLE2],
            "fig7_rate": paper.FIG7_RATE, "table3": [list(row) for row in paper.TABLE3]}


def baseline_block(bmap) -> dict:
    """§3.1, Fig. 3: which starts are stable without learning, and each first episode's D (m)."""
    return {"stable": bmap.stable.ravel().astype(int).tolist(), "distance": bmap.distance.ravel().tolist(),
            "stable_count": bmap.stable_count, "total": bmap.grid.size, "success_rate": bmap.success_rate,
            "integrator": bmap.integrator}


def sweep_block(sweep, paper_table, pool: Pool) -> dict:
    """Figs. 4 and 6: every rule set of one parameter, its success count and its outcome from every start.

    ``end`` holds :class:`~slipadapt.model.status.LifetimeEnd` codes (:func:`packed_codes`),
    ``episodes`` the episodes each lifetime ran (uint16: ``--max-episodes`` goes to 10,000) and ``final``
    the adapted parameter at its end (° for angle rules, N/m for stiffness rules; float32, ample for the
    page's three decimals, and half the size), all shaped (rule sets, starts); the last two are positions
    in ``pool``, which the page reads only when a start is clicked. ``paper`` gives the paper's rate (%)
    of the rule sets its table lists.
    """
    index = {str(r): i for i, r in enumerate(sweep.rules)}
    final = sweep.alpha if sweep.parameter == "angle" else sweep.stiffness
    return {
        "parameter": sweep.parameter, "integrator": sweep.integrator,
        "rules": [str(r) for r in sweep.rules], "column": [r.column for r in sweep.rules],
        "successes": sweep.successes.astype(int).tolist(), "rank": sweep.positions().astype(int).tolist(),
        "paper": {str(index[str(r)]): v for r, v in paper_table if str(r) in index},
        "end": packed_codes(sweep.end), "episodes": pool.add(packed(sweep.episodes, "uint16")),
        "final": pool.add(packed(final, "float32")),
    }


def pair_row(source: str, angle_rule, stiffness_rule, end: np.ndarray, *, rank: int | None = None,
             angle_rank: int | None = None, stiffness_rank: int | None = None,
             paper_rate: float | None = None) -> dict:
    """One (angle rule set, stiffness rule set) pair with its map (LifetimeEnd codes per start) and the
    success count taken from it."""
    return {"source": source, "angle_rule": str(angle_rule), "stiffness_rule": str(stiffness_rule),
            "successes": int((end == int(LifetimeEnd.SUCCESS)).sum()), "rank": rank, "angle_rank": angle_rank,
            "stiffness_rank": stiffness_rank, "paper_rate": paper_rate, "end": packed_codes(end)}


def combine_block(comb) -> list[dict]:
    """Table 3 and Fig. 7: the 25 pairs of our top 5 and the 25 of the paper's, with their maps."""
    paper_rates = {(a, s): v for a, s, v in paper.TABLE3}
    rows = []
    for i, c in enumerate(comb.combinations):
        rate = paper_rates.get((c.angle_rank, c.stiffness_rank)) if c.source == "paper" else None
        if c.source == "paper" and c.angle_rank == 1 and c.stiffness_rank == 1:
            rate = paper.FIG7_RATE
        rows.append(pair_row(c.source, c.angle_rule, c.stiffness_rule, comb.end[i], angle_rank=c.angle_rank,
                             stiffness_rank=c.stiffness_rank, paper_rate=rate))
    return rows


def search_block(search, maps: dict[int, np.ndarray], pool: Pool) -> dict:
    """§3.4's 640,000-pair search: every searched pair's success count as an 800 × 800 table
    (rows angle rule set, columns stiffness rule set; :data:`NOT_SEARCHED` where not run; its position in
    ``pool``) and the maps of
    the best pairs, ``maps`` (pair index → LifetimeEnd codes per start), best first."""
    from ..results.search import N_PAIRS, N_RULES, pair_rules

    table = np.full(N_PAIRS, NOT_SEARCHED, np.int64)
    table[search.pair] = search.successes
    order = search.ranking()
    position = {int(search.pair[i]): int(i) for i in order[:len(maps)]}
    best = []
    for p, end in maps.items():
        a, s = pair_rules(p)
        best.append(dict(pair_row("search", a, s, end, rank=search.rank(position[p])), pair=p))
    return {"pairs": int(search.pair.size), "completed": int(search.completed), "n_rules": N_RULES,
            "not_searched": NOT_SEARCHED,
            "table": pool.add(packed(table.reshape(N_RULES, N_RULES), "uint16")), "best": best,
            "integrator": search.integrator}


def lifetime_block(episodes: np.ndarray, log: np.ndarray, pool: Pool) -> dict:
    """Every lifetime of one learner from every start, episode by episode.

    ``episodes`` (starts,) is how many episodes each ran; ``log`` (starts, max_episodes, 5) is
    :attr:`~slipadapt.simulation.engine.LifetimeOutcomes.log` in the columns of
    :data:`~slipadapt.results.lifetime.LOG_COLUMNS`. The page slices start ``s`` out of the concatenated
    columns at the running sum of ``episodes``. Each column is a :func:`packed` block kept in ``pool``, and
    the returned block holds its position there, so learners that behave alike (rule sets whose last rule
    never acts, say) share their columns instead of repeating them.
    """
    episodes = np.asarray(episodes, np.int64)
    rows = np.concatenate([log[s, :n] for s, n in enumerate(episodes)]) if episodes.sum() else np.zeros((0, 5))
    return {"episodes": pool.add(packed(episodes, "uint16")), "alpha": pool.add(packed(rows[:, 0], "float64")),
            "stiffness": pool.add(packed(rows[:, 1], "float64")),
            "distance": pool.add(packed(rows[:, 2], "float64")),
            "stable": pool.add(packed(rows[:, 4] == 1.0, "uint8"))}


def robustness_block(summary: dict) -> dict:
    """Issue 7's study: each condition's baseline, Fig. 7 pair and rank agreement, and the verdict."""
    keep = ("name", "reading", "seed", "integrator", "dt", "baseline_stable", "baseline_rate",
            "fig7_success_rate", "spearman_angle", "spearman_stiffness", "starts")
    rows = [{k: c.get(k) for k in keep} for c in summary.get("conditions", [])]
    return {"conditions": rows, "verdict": summary.get("verdict", {}).get("text", "")}


def environment_block(summary: dict) -> dict:
    """Issue 8's study: every learner's success rate (%) on each ground, wear and load condition."""
    rows = []
    for c in summary.get("conditions", []):
        rows.append({"name": c["name"], "family": c["family"], "value": c.get("value"), "seeds": c.get("seeds"),
                     "results": [{"learner": r["learner"], "success_rate": r["success_rate"],
                                  "min": r.get("min"), "max": r.get("max")} for r in c.get("results", [])]})
    return {"conditions": rows}


def learners_block(summary: dict) -> dict:
    """Issue 9's campaign: each run's family, method and best candidate, with its success rate (%) on the
    training starts and on the held-out starts under both integrators; the paper's learners for reference."""
    def row(r, method):
        rates = r.get("rates", {})
        return {"family": r.get("family"), "method": method, "seed": r.get("seed"),
                "training": rates.get("euler", {}).get("training"),
                "held_out": rates.get("euler", {}).get("held_out"),
                "held_out_exact": rates.get("exact", {}).get("held_out"),
                "candidate": ", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}"
                                       for k, v in sorted(r.get("candidate", {}).items()))}
    return {"rows": [row(r, r.get("method")) for r in summary.get("rows", [])],
            "paper": [row(r, r.get("source", r.get("preset"))) for r in summary.get("paper", [])],
            "goal": summary.get("goal"), "goal_met_by": summary.get("goal_met_by", []),
            "budget": summary.get("budget"), "seeds": summary.get("seeds")}


def gaits_block(gmap, summary: dict | None) -> dict:
    """Issue 10's gait map: over (α, k), how many fixed points the apex return map has and the stable
    gait's apex height (m; NaN where none), with the overlay's counts on the paper's grid."""
    overlay = (summary or {}).get("overlay", {})
    counts = {name: {k: v for k, v in block.items() if isinstance(v, int)}
              for name, block in overlay.get("integrators", {}).items()}
    return {"alpha": gmap.grid.alpha_deg.tolist(), "stiffness": gmap.grid.stiffness.tolist(),
            "n_fixed": packed(gmap.n_fixed, "uint8"), "n_stable": packed(gmap.n_stable, "uint8"),
            "stable_height": packed(gmap.stable_height, "float32"), "summary": gmap.summary(),
            "overlay": counts, "integrator": gmap.integrator}
