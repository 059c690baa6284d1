"""slipadapt: the spring-mass (SLIP) model of legged locomotion that adapts its
attack angle (control) and leg stiffness (morphology) by trial and error.

Reproduces and extends "Adapting stiffness and attack angle through trial and
error to increase self-stability in locomotion".

Everything the README and the docs use imports from here. Names load on
first use, so ``import slipadapt`` is quick and reading stored results does
not import numba; ``docs/architecture.md`` shows the layers they come from.
"""

from __future__ import annotations

import importlib

from ._version import __version__

_EXPORTS: dict[str, str] = {
    # errors
    "SlipadaptError": "errors", "InputError": "errors",
    # the model and its value types
    "SLIPParams": "model.params", "Grid": "model.grid",
    "Interpretation": "model.interpretation", "DEFAULT": "model.interpretation",
    "PAPER_LITERAL": "model.interpretation", "FirstDelta": "model.interpretation",
    "ZeroDelta": "model.interpretation", "Eq1Denominator": "model.interpretation",
    "AmountPairing": "model.interpretation", "AngleUnit": "model.interpretation",
    "SuccessCriterion": "model.interpretation", "Distance": "model.interpretation",
    "UnfixedScaling": "model.interpretation", "JointUpdate": "model.interpretation",
    "RuleSet": "model.rules", "all_rule_sets": "model.rules", "rules_array": "model.rules",
    "EpisodeEnd": "model.status", "LifetimeEnd": "model.status", "INTEGRATORS": "model.integrators",
    "Environment": "model.environment", "Ground": "model.environment",
    "Family": "model.families", "FAMILIES": "model.families", "StartSet": "model.startset",
    "HELD_OUT": "model.startset", "PRESETS": "model.presets", "preset": "model.presets",
    # simulation
    "run_episode": "simulation.episode", "run_lifetime": "simulation.lifetime",
    "FirstEpisodes": "simulation.engine", "RulePairs": "simulation.engine", "run_lifetimes": "simulation.engine",
    "LifetimeOutcomes": "simulation.engine", "ENGINES": "simulation.engine",
    "UserRule": "simulation.userrule", "compile_rule": "simulation.userrule",
    "load_rule_file": "simulation.userrule", "RuleError": "simulation.userrule",
    "FamilyLearner": "simulation.families", "learner_for": "simulation.families",
    # results and their files
    "EpisodeResult": "results.episode", "LifetimeResult": "results.lifetime", "BaselineMap": "results.baseline",
    "save_baseline": "results.baseline", "load_baseline": "results.baseline", "SuccessMap": "results.success",
    "SweepResult": "results.sweep", "load_sweep": "results.sweep", "CombineResult": "results.combine",
    "load_combinations": "results.combine", "SearchResult": "results.search", "load_search": "results.search",
    "Fig5": "results.fig5", "load_fig5": "results.fig5",
    # experiments
    "baseline_map": "experiments.baseline", "success_map": "experiments.success", "run_sweep": "experiments.sweep",
    "run_combinations": "experiments.combine", "run_search": "experiments.search",
    "calibrate": "experiments.calibrate", "fig5": "experiments.landscape",
    "run_robustness": "experiments.robustness", "Condition": "model.conditions", "CONDITIONS": "model.conditions",
    "load_robustness": "results.robustness", "run_environment": "experiments.environment",
    "score": "experiments.evaluate", "success_on": "experiments.evaluate", "Settings": "experiments.optimize",
    "optimize": "experiments.optimize", "run_learners": "experiments.learners",
    # dynamics: the apex return map, periodic gaits, viability (issue 15)
    "StrideEnd": "model.status", "strides": "simulation.stride", "paper_energy": "simulation.stride",
    "return_map": "experiments.returnmap", "orbits": "experiments.returnmap", "gait_map": "experiments.gaits",
    "overlay": "experiments.gaits", "viability": "experiments.viability", "ReturnMap": "results.returnmap",
    "FixedPoint": "results.returnmap", "GaitMap": "results.gaits", "load_gaits": "results.gaits",
    "Viability": "results.viability", "load_viability": "results.viability",
    "plot_return_map": "study.figures_dynamics", "plot_gait_maps": "study.figures_dynamics",
    "plot_viability": "study.figures_dynamics",
    # the study
    "reproduce": "study.reproduce", "write_report": "study.report",
    "plot_baseline": "study.figures", "plot_rule_sweep": "study.figures", "plot_learning_map": "study.figures",
    "plot_combination": "study.figures", "plot_lifetime_on_landscape": "study.figures",
    "plot_search_table": "study.figures", "plot_search_histogram": "study.figures",
    "save_figure": "study.figures", "plot_environment": "study.figures", "plot_recovery": "study.figures",
    "plot_convergence": "study.figures", "plot_held_out": "study.figures",
}

__all__ = ["__version__", *sorted(_EXPORTS)]


def __getattr__(name: str):
    if name not in _EXPORTS:
        raise AttributeError(f"module 'slipadapt' has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
