"""Sphinx helpers of the hydrotheory site: the layer pages, the landing page's table of contents,
the notebook reader and one docstring convention.

* ``layer-modules PACKAGE`` (reST directive): a section with the ``automodule`` of every module of
  PACKAGE, subpackages included, in name order, found at build time -- a new module appears on its
  layer's page without editing the docs, and nothing is generated into the source tree.
* :func:`read_percent`: a jupytext percent script read as a Python notebook.
* :func:`docs_kernel`: the kernel that executes the notebook pages -- this Python, at the quick
  size, with the compiler on (the build itself reads the docstrings with ``NUMBA_DISABLE_JIT=1``)
  and progress bars off -- and the jupyter-cache folder beside the doctrees.
* :func:`escape_markdown`: ``<T>`` and every other ``<`` that would open an HTML tag in a Markdown
  page (the generated READMEs included) shows as written; code and math are left alone.
* :func:`escape_bars`: docstrings write absolute values and norms as ``|x|`` in plain text, which
  reST would take for a substitution reference; outside literals, math and tables the bars are
  escaped, so ``|x|`` shows as written.  Math (``:math:``, ``.. math::``) is left alone.
"""
from __future__ import annotations

import json
import os
import pkgutil
import re
import sys
from pathlib import Path

import jupytext
from docutils import nodes
from docutils.statemachine import StringList
from sphinx.util.docutils import SphinxDirective
from sphinx.util.nodes import nested_parse_with_titles

from hydrotheory.core.markdown import markdown_escape

#: Appended (hidden) to the landing page, so that README.md itself stays plain GitHub Markdown.
TOCTREE = """

```{toctree}
:hidden:
:caption: Results

paper_figures/README
paper_figures/table1
paper_figures/equation_audit
```

```{toctree}
:hidden:
:caption: Studies
:glob:

paper_figures/studies/*/README
```

```{toctree}
:hidden:
:caption: Notebooks
:glob:

notebooks/README
notebooks/*
```

```{toctree}
:hidden:
:caption: API reference, by layer (lowest first)

docs/api/core
docs/api/symbolic
docs/api/physics
docs/api/agents
docs/api/sim
docs/api/theory
docs/api/analysis
docs/api/learning
docs/api/figures
docs/api/sweep
docs/api/reproduce
docs/api/commands
```

```{toctree}
:hidden:
:caption: Guides

docs/extending
docs/cluster
```
"""

_PYTHON = {"kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"},
           "language_info": {"name": "python", "pygments_lexer": "ipython3"}}


def read_percent(text: str):
    """A notebook from a jupytext percent script, marked as Python (for the code cells' highlighting)."""
    nb = jupytext.reads(text, fmt="py:percent")
    for key, value in _PYTHON.items():
        nb.metadata.setdefault(key, value)
    return nb


class LayerModules(SphinxDirective):
    """``.. layer-modules:: PACKAGE``: the package docstring, then one section per module."""

    required_arguments = 1

    def run(self):
        name = self.arguments[0]
        package = __import__(name, fromlist=["__path__"])
        found = sorted(m.name for m in pkgutil.walk_packages(package.__path__, prefix=name + ".")
                       if not m.name.rsplit(".", 1)[-1].startswith("_"))
        lines = [f".. automodule:: {name}", ""]
        for module in found:
            lines += [module, "-" * len(module), "", f".. automodule:: {module}", ""]
        container = nodes.container()
        nested_parse_with_titles(self.state, StringList(lines, source=f"layer-modules {name}"), container)
        return container.children


_LITERAL = re.compile(r"(``.*?``|:\w+:`[^`]*`|`[^`]*`_?)")


def _escape_line(line: str) -> str:
    parts = _LITERAL.split(line)
    return "".join(p if i % 2 else p.replace("|", r"\|") for i, p in enumerate(parts))


def escape_bars(app, what, name, obj, options, lines):
    """autodoc-process-docstring: escape the bars of ``|x|`` in prose (see the module docstring)."""
    block = None          # indentation of the literal / math block we are in, if any
    for i, line in enumerate(lines):
        stripped = line.lstrip()
        indent = len(line) - len(stripped)
        if block is not None:
            if not stripped or indent > block:
                continue
            block = None
        if stripped == "|" or stripped.startswith(("| ", "+-", "+=")):   # line blocks and grid tables
            continue
        if "|" in line:
            lines[i] = _escape_line(line)
        if stripped.endswith("::"):                     # literal block or directive (math, code) follows
            block = indent


def _append_toctree(app, docname, source):
    if docname == app.config.root_doc:
        source[0] += TOCTREE


#: Left as they are by :func:`escape_markdown`: fenced and inline code, display and inline math.
_KEEP = re.compile(r"(```.*?```|`+[^`\n]*`+|\$\$.*?\$\$|\$[^$\n]+\$)", re.S)


def escape_markdown(text: str) -> str:
    """``text`` with :func:`hydrotheory.core.markdown.markdown_escape` applied outside
    code and math (idempotent)."""
    parts = _KEEP.split(text)
    return "".join(p if i % 2 else markdown_escape(p) for i, p in enumerate(parts))


def _escape_page(app, docname, source):
    if Path(app.env.doc2path(docname)).suffix == ".md":
        source[0] = escape_markdown(source[0])


#: What the notebook kernel is given (the quick size, the compiler, no progress widgets).
KERNEL_ENV = {"HYDROTHEORY_QUICK": "1", "NUMBA_DISABLE_JIT": "0", "TQDM_DISABLE": "1",
              "MPLBACKEND": "module://matplotlib_inline.backend_inline"}


def docs_kernel(app, config):
    """config-inited: a ``python3`` kernelspec of this Python with :data:`KERNEL_ENV` (found first
    through ``JUPYTER_PATH``), and the execution cache beside the doctrees."""
    build = Path(app.doctreedir).parent
    spec = build / "jupyter" / "kernels" / "python3"
    spec.mkdir(parents=True, exist_ok=True)
    (spec / "kernel.json").write_text(json.dumps({
        "argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}", "--IPKernelApp.log_level=40"],
        "display_name": "Python 3 (hydrotheory docs)", "language": "python", "env": KERNEL_ENV}))
    os.environ["JUPYTER_PATH"] = os.pathsep.join(filter(None, [str(build / "jupyter"), os.environ.get("JUPYTER_PATH")]))
    config.nb_execution_cache_path = str(build / "jupyter_cache")


def setup(app):
    app.connect("config-inited", docs_kernel)
    app.connect("source-read", _append_toctree)
    app.connect("source-read", _escape_page)
    app.connect("autodoc-process-docstring", escape_bars)
    app.add_directive("layer-modules", LayerModules)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
