"""Sphinx configuration of the sphsim documentation (MyST Markdown, the tutorial notebook, autodoc).

Build it from the repository root with warnings as errors, so that a broken link, a missing
reference or a docstring that does not parse fails the build:

    pip install '.[docs]' && sphinx-build -W -b html docs docs/_build/html
"""
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(ROOT))   # autodoc documents this checkout's sphsim
sys.path.insert(0, str(DOCS))   # layers_diagram

project = "sphsim"
author = "the sphsim authors"
copyright = "sphsim authors, MIT licence"

extensions = [
    "myst_nb",                  # MyST Markdown pages and the notebook (it brings myst_parser)
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.viewcode",
]

root_doc = "index"
exclude_patterns = ["_build", "**.ipynb_checkpoints", "Thumbs.db", ".DS_Store"]

# MyST: `page.md#a-heading` links resolve to headings down to ###, as they do on GitHub.
myst_heading_anchors = 3
myst_enable_extensions = ["colon_fence"]

# The test suite executes docs/tutorial.ipynb (tests/test_notebook.py); the site shows it as stored.
nb_execution_mode = "off"

autodoc_member_order = "bysource"
autodoc_default_options = {"members": True}
autodoc_typehints = "description"
autosummary_generate = False

html_theme = "furo"
html_title = "sphsim"
html_static_path = []


def _draw_layers(app):
    """docs/layers.png from the import-linter contract in pyproject.toml, so it cannot drift."""
    import layers_diagram

    title, rows, others = layers_diagram.read_contract()
    layers_diagram.draw(rows, title, DOCS / "layers.png", others)


def setup(app):
    app.connect("builder-inited", _draw_layers)
