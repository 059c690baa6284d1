"""The calibration of the paper's open choices (``calibrate.json``): every candidate reading's scores."""

from __future__ import annotations

import json
from pathlib import Path

from .store import write_json

CALIBRATE_FILE = "calibrate.json"


def save_calibration(scores: list[dict], out_dir: Path, metadata: dict) -> Path:
    """Write the score summaries (best first) with their provenance into ``out_dir/calibrate.json``."""
    return write_json(Path(out_dir) / CALIBRATE_FILE, {"scores": scores, "metadata": metadata})


def load_calibration(out_dir: Path) -> list[dict] | None:
    """The score summaries stored in ``out_dir``, best first, or None if there are none."""
    path = Path(out_dir) / CALIBRATE_FILE
    return json.loads(path.read_text())["scores"] if path.exists() else None
