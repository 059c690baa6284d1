"""Sphinx configuration of the slipadapt documentation site.

Build it strict, so that every warning fails (CI does, in ``.ci/publish``)::

    pip install -e '.[docs]'
    sphinx-build -W --keep-going -b html docs docs/_build/html

The pages are the Markdown files of ``docs/`` (MyST); the API reference is
generated from the docstrings (autodoc, autosummary); the getting-started
figures are drawn at build time by the code shown with them (matplotlib's plot
directive).
"""

from __future__ import annotations

import re
import tempfile

import slipadapt

project = "slipadapt"
author = "The slipadapt developers"
copyright = "2026, The slipadapt developers"
version = release = slipadapt.__version__

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.viewcode",
    "matplotlib.sphinxext.plot_directive",
]
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
root_doc = "index"
exclude_patterns = ["_build"]
myst_heading_anchors = 3

autosummary_generate = True
autodoc_default_options = {"members": True, "show-inheritance": True}
autodoc_typehints = "description"
autodoc_member_order = "bysource"
napoleon_numpy_docstring = True
napoleon_google_docstring = False
napoleon_use_ivar = True  # "Attributes" sections as fields: a NamedTuple's fields are not documented twice

plot_include_source = True
plot_html_show_source_link = False
plot_html_show_formats = False
plot_formats = [("png", 110)]
plot_rcparams = {"figure.figsize": (7.5, 4.5)}
plot_working_directory = tempfile.mkdtemp(prefix="slipadapt-docs-")  # what the examples write stays out of docs/

html_theme = "pydata_sphinx_theme"
html_title = f"slipadapt {release}"
html_theme_options = {"header_links_before_dropdown": 3, "show_toc_level": 2}

# Docstrings write absolute values as plain text, |x|, which reStructuredText would read as a
# substitution; escape the bars so that they print as written.
_ABS = re.compile(r"(?<![\w|`\\])\|([^|\s`][^|`]*?)\|(?![\w|`])")


def _escape_bars(app, what, name, obj, options, lines):
    lines[:] = [_ABS.sub(r"\\|\1\\|", line) for line in lines]


def setup(app):
    app.connect("autodoc-process-docstring", _escape_bars)
