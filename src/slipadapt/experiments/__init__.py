"""Experiments: the paper's study and what goes beyond it, run over grids of starts.

The baseline map, the success map of one learner, the 800-rule sweeps, the
combinations, the 640,000-pair search, Fig. 5's landscape and the
calibration of the open choices. Each computes with the simulation layer and
hands a result object (:mod:`slipadapt.results`) to the stores.
"""
