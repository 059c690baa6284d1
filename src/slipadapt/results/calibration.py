"""The calibration of the paper's open choices (``calibrate.json``): every candidate reading's scores."""

from __future__ import annotations

from pathlib import Path

from .store import loader, read_json, write_json

CALIBRATE_FILE = "calibrate.json"
FACTORIAL_FILE = "factorial.json"


def save_calibration(scores: list[dict], out_dir: Path, metadata: dict) -> Path:
    """Write the score summaries (best first) with their provenance into ``out_dir/calibrate.json``."""
    return write_json(Path(out_dir) / CALIBRATE_FILE, {"scores": scores, "metadata": metadata})


@loader("calibration")
def load_calibration(out_dir: Path) -> list[dict] | None:
    """The score summaries stored in ``out_dir``, best first, or None if there are none."""
    path = Path(out_dir) / CALIBRATE_FILE
    return read_json(path)["scores"] if path.exists() else None


def save_factorial(result: dict, out_dir: Path, metadata: dict) -> Path:
    """Write the full factorial's scores (:func:`slipadapt.experiments.factorial.run_factorial`) into
    ``out_dir/factorial.json``."""
    return write_json(Path(out_dir) / FACTORIAL_FILE, {**result, "metadata": metadata})


@loader("factorial calibration")
def load_factorial(out_dir: Path) -> dict | None:
    """The full factorial's scores stored in ``out_dir``, or None if there are none."""
    path = Path(out_dir) / FACTORIAL_FILE
    if not path.exists():
        return None
    result = read_json(path)
    result["readings"], result["full"], result["best"], result["claims_text"]["small"]
    return result
