"""Simulation: episodes, lifetimes and the lifetime engines, the validating wrappers around the kernels.

This layer checks inputs, converts them to the kernels' flat arrays, runs
the compiled code and decodes its records into named results. It is the
only layer that knows the kernels' slots; user-written rules
(:mod:`~slipadapt.simulation.userrule`) are compiled here.
"""
