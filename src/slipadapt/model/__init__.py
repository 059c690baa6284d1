"""The model and its value types: constants, grids, rule sets, the paper's open choices, status codes.

Frozen dataclasses and enums only, with their validation; no numba, no
files. Every layer above reads them, and the kernels read their flat forms.
"""
