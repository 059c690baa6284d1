"""Compiled kernels: flat float64 arrays and scalars in, integer status codes out.

Nothing here validates input or raises; the wrappers one layer up do that.
"""
