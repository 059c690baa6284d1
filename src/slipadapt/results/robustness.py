"""The robustness study's files: one ``condition.json`` per (reading, condition) and ``robustness.json``.

A robustness directory holds, for each reading (``default``, ``literal``)
and each condition (:mod:`slipadapt.model.conditions`),
``READING/CONDITION/`` (for a noisy condition, ``READING/CONDITION/seed-N/``
for each seed, and the seeds' joint ``condition.json`` above them) with the
condition's two sweeps (``sweep-angle/``,
``sweep-stiffness/``, resumable as any sweep), ``combine/`` (Fig. 7 and
Table 3's pairs) and ``condition.json`` (the summary the report and
``--json`` give). ``robustness.json`` gathers every summary, the Δt
convergence of the baseline map and the verdict. ``docs/robustness.md``
documents the keys.
"""

from __future__ import annotations

from pathlib import Path

from .store import loader, read_json, write_json

CONDITION_FILE = "condition.json"
SUMMARY = "robustness.json"


def condition_dir(out_dir: Path, reading: str, condition: str, seed: int | None = None) -> Path:
    """Where the results of ``condition`` under ``reading`` live inside ``out_dir``: ``READING/CONDITION``,
    and ``READING/CONDITION/seed-N`` for seed N of a noisy condition."""
    where = Path(out_dir) / reading / condition
    return where if seed is None else where / f"seed-{seed}"


def save_condition(summary: dict, directory: Path) -> Path:
    """Write one condition's summary (``condition.json``)."""
    return write_json(Path(directory) / CONDITION_FILE, summary)


@loader("robustness condition")
def load_condition(directory: Path) -> dict:
    """Read one condition's summary, checking that it has the keys the report uses."""
    summary = read_json(Path(directory) / CONDITION_FILE)
    for key in ("name", "reading", "baseline_stable", "top_angle", "top_stiffness", "fig7_success_rate", "claims"):
        summary[key]
    return summary


def save_robustness(summary: dict, out_dir: Path) -> Path:
    """Write the whole study's summary (``robustness.json``)."""
    return write_json(Path(out_dir) / SUMMARY, summary)


@loader("robustness study")
def load_robustness(out_dir: Path) -> dict:
    """Read ``robustness.json``."""
    summary = read_json(Path(out_dir) / SUMMARY)
    summary["conditions"], summary["verdict"]
    return summary
