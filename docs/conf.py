"""Sphinx configuration of the granpde documentation.

Build: ``sphinx-build -W -b html docs docs/_build/html`` (after
``pip install -e '.[docs]'``). Nothing is executed: the gallery scripts and the
notebooks are rendered from their sources (the test suite runs them), and the
gallery shows the figures committed in ``gallery/images``.
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(DOCS / "_ext"))

import granpde  # noqa: E402

project = "granpde"
author = "the granpde developers"
copyright = "the granpde developers"
release = version = granpde.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.napoleon",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "sphinx_gallery.gen_gallery",
    "myst_nb",
    "granpde_docs",
]

exclude_patterns = ["_build", "Thumbs.db", ".DS_Store", "**.ipynb_checkpoints",
                    "_generated/gallery/*.ipynb", "_generated/gallery/*.py"]
templates_path = []
root_doc = "index"

# -- autodoc: Google-style docstrings through napoleon ---------------------------------
autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_typehints_format = "short"
# no default "members": with one, Sphinx replaces the member lists that directives give
# (every automodule of docs/api says :members: or :no-members:)
autodoc_default_options = {"show-inheritance": False}
napoleon_google_docstring = True
napoleon_numpy_docstring = False
napoleon_use_rtype = False

# -- the notebooks: rendered, not executed (tests/test_notebooks.py runs them) ---------
nb_execution_mode = "off"
myst_enable_extensions = ["dollarmath", "amsmath"]
myst_heading_anchors = 3
NOTEBOOKS = DOCS / "_generated" / "notebooks"

# -- the gallery: rendered, not executed (tests/test_gallery.py runs the scripts) ------
sphinx_gallery_conf = {
    "examples_dirs": [str(ROOT / "gallery")],
    "gallery_dirs": ["_generated/gallery"],
    "plot_gallery": "False",
    "download_all_examples": False,
    "remove_config_comments": True,
    "write_computation_times": False,
    "show_memory": False,
    "show_signature": False,
    "within_subsection_order": "FileNameSortKey",
}

# -- HTML ------------------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = f"granpde {release}"
html_static_path = []
html_theme_options = {"navigation_depth": 3, "show_toc_level": 2}
html_show_sourcelink = False


def _copy_notebooks() -> None:
    """The notebooks live in ``notebooks/``; Sphinx reads sources under ``docs/`` only."""
    NOTEBOOKS.mkdir(parents=True, exist_ok=True)
    for path in sorted((ROOT / "notebooks").glob("*.ipynb")):
        target = NOTEBOOKS / path.name
        if not target.exists() or target.read_bytes() != path.read_bytes():
            shutil.copyfile(path, target)


_copy_notebooks()
