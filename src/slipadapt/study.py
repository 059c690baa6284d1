"""Where each part of the study lives inside a ``slipadapt reproduce`` output directory."""

BASELINE_DIR = "baseline"
SWEEP_DIRS = {"angle": "sweep-angle", "stiffness": "sweep-stiffness"}
COMBINE_DIR = "combine"
FIG5_DIR = "fig5"
CALIBRATE_DIR = "calibrate"
CALIBRATE_FILE = "calibrate.json"
TIMINGS = "timings.json"
FIGURES_DIR = "figures"
SEARCH_DIR = "search-combined"
