"""The study: what each command does, the whole reproduction, the report and the figures.

:mod:`~slipadapt.study.jobs` holds one function per command,
:mod:`~slipadapt.study.reproduce` runs the paper's study into one directory;
:mod:`~slipadapt.study.report` and :mod:`~slipadapt.study.figures` read
stored results only and never import a kernel.
"""
