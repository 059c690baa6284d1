"""Results: the value types experiments return, and the files they live in.

Nothing here simulates or imports a kernel, so the report, the figures and
anyone reading stored results need neither numba nor a compiler. Every file
is written atomically (:mod:`~slipadapt.results.store`), and every stored
result carries its provenance (:mod:`~slipadapt.results.provenance`).
``docs/formats.md`` documents every file.
"""
