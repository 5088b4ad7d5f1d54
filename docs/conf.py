"""Sphinx configuration of the sphchannel documentation.

Build: ``.venv/bin/python -m sphinx -W -b html docs docs/_build/html``
(after ``pip install .[docs]`` into the environment that holds sphchannel).
The settings table and the command-line help are generated from the
installed package at build time (generate_pages.py), never pasted.
"""

import sys
from pathlib import Path

HERE = Path(__file__).parent
sys.path.insert(0, str(HERE))

import sphchannel
from generate_pages import write_generated_pages

project = "sphchannel"
author = "the sphchannel developers"
copyright = "2026, the sphchannel developers"
version = release = sphchannel.__version__

extensions = [
    "myst_parser",
    "numpydoc",
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
]
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 3
exclude_patterns = ["_build", "_generated"]
html_theme = "furo"
html_title = f"sphchannel {release}"

autodoc_member_order = "bysource"
autodoc_typehints = "none"          # numpydoc's sections give the types
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_validation_checks = set()

write_generated_pages(HERE / "_generated")
