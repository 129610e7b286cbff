"""Sphinx configuration of the hydrotheory documentation (``make docs``).

The source folder is the repository root, restricted by ``include_patterns`` to what the site
shows: ``README.md`` (the landing page), ``docs/``, the jupytext notebooks ``notebooks/*.py`` and
the committed ``paper_figures/`` pages with the study READMEs.

Offline: MathJax is copied into the build by ``sphinx-mathjax-offline`` (no CDN at view time) and no
widget script is linked.  The notebooks are executed at their quick size (``HYDROTHEORY_QUICK=1``)
in a kernel of this Python with the compiler on (``docs/_ext/hydrodocs.docs_kernel``), cached by
jupyter-cache beside the doctrees (``docs/_build/jupyter_cache`` for ``make docs``): a notebook runs
again only when its code cells change.  Nothing is generated
into the source tree: each layer page lists its modules with the ``layer-modules`` directive
of ``docs/_ext/hydrodocs.py``, which expands to one ``automodule`` per module found in the package at build time.
"""
from __future__ import annotations

import os
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent / "_ext"))
# Autodoc reads the plain Python functions behind the compiled kernels (same docstrings,
# introspectable signatures) and the build compiles nothing.
os.environ.setdefault("NUMBA_DISABLE_JIT", "1")

import hydrotheory  # noqa: E402

project = "hydrotheory"
author = "hydrotheory developers"
copyright = "hydrotheory developers"
release = version = getattr(hydrotheory, "__version__", "")

extensions = ["myst_nb", "sphinx.ext.autodoc", "sphinx.ext.napoleon", "sphinx.ext.mathjax",
              "sphinx.ext.doctest", "sphinx-mathjax-offline", "hydrodocs"]
root_doc = "README"
include_patterns = ["README.md", "docs/**.md", "docs/**.rst", "notebooks/*.py", "notebooks/README.md",
                    "paper_figures/README.md", "paper_figures/table1.md", "paper_figures/equation_audit.md",
                    "paper_figures/studies/*/README.md"]
exclude_patterns = ["docs/_build/**", ".venv/**"]

# Markdown (MyST) and notebooks: jupytext percent scripts read as notebooks, executed at quick size.
myst_enable_extensions = ["dollarmath", "amsmath"]
myst_heading_anchors = 3
nb_custom_formats = {".py": ["hydrodocs.read_percent", {}, False]}
nb_execution_mode = "cache"          # the cache's folder: hydrodocs, beside the doctrees
nb_execution_timeout = 600
nb_execution_raise_on_error = True
nb_merge_streams = True
nb_ipywidgets_js = {}                # no widget scripts from a CDN (progress bars are off in the kernel)

# API reference from the docstrings.
autodoc_default_options = {"members": True, "show-inheritance": True}
autodoc_member_order = "bysource"
autodoc_typehints = "none"       # signatures as written; the types live in the docstrings
autodoc_inherit_docstrings = False   # a method without its own docstring shows none (not gymnasium's)
napoleon_numpy_docstring = True
napoleon_google_docstring = False

html_theme = "alabaster"
html_title = "hydrotheory"
html_theme_options = {"description": "Pursuit and evasion of microswimmers at low Reynolds number "
                                     "(Borra et al. 2022), reproduced", "fixed_sidebar": True}
# The landing page is README.html; index.html sends a browser there.
html_extra_path = ["_extra"]
