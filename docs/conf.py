"""Sphinx configuration of the edmd documentation site (``python -m sphinx -W docs OUT``).

The API reference is generated from pyedmd's docstrings (autodoc; the numpy style is read by
napoleon); the Markdown pages are read by MyST. Importing pyedmd needs the built library
(``pip install .`` or EDMD_LIBRARY), as for the tests.
"""

project = "edmd"
author = "the edmd developers"
copyright = "2026, the edmd developers"

extensions = ["sphinx.ext.autodoc", "sphinx.ext.napoleon", "myst_parser"]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
master_doc = "index"
exclude_patterns = ["_build"]
napoleon_google_docstring = False
napoleon_numpy_docstring = True
# "Attributes" sections as fields of the class, not a second description of each member
napoleon_use_ivar = True
autodoc_member_order = "bysource"
autodoc_default_options = {"members": True, "undoc-members": False}
myst_heading_anchors = 3
html_theme = "alabaster"
nitpicky = False
