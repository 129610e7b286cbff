"""Every notebook runs in quick mode (HYDROTHEORY_QUICK=1) without an error.

The notebooks are jupytext percent-format scripts (``notebooks/*.py``), the single source;
``make notebooks`` writes the paired ``.ipynb`` files for Jupyter.
"""
from __future__ import annotations

import os
from pathlib import Path

import jupytext
import pytest

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.py"))


def test_every_notebook_is_present_and_starts_with_its_parameters():
    names = {p.stem for p in NOTEBOOKS}
    assert {"theory", "model_and_angles", "coevolution_gallery_switching", "pure_pursuit_scan", "reduced_model",
            "supplementary"} <= names
    for path in NOTEBOOKS:
        nb = jupytext.read(path)
        code = [c for c in nb.cells if c.cell_type == "code"]
        first = code[0]
        assert "parameters" in first.metadata.get("tags", []), f"{path.name}: first code cell is not tagged"
        assert "QUICK" in first.source and "HYDROTHEORY_QUICK" in first.source
        assert nb.cells[0].cell_type == "markdown", f"{path.name} does not open with its title"


def test_paired_notebooks_keep_their_kernel_and_each_is_listed_once():
    """What ``make notebooks`` writes opens in Jupyter with the Python 3 kernel (no kernel prompt),
    paired with its script; the notebooks' README lists every notebook exactly once."""
    import json

    readme = (ROOT / "notebooks" / "README.md").read_text()
    for path in NOTEBOOKS:
        nb = json.loads(jupytext.writes(jupytext.read(path), fmt="ipynb"))
        assert nb["metadata"]["kernelspec"] == {"display_name": "Python 3", "language": "python", "name": "python3"}
        assert nb["metadata"]["jupytext"]["formats"] == "ipynb,py:percent", path.name
        assert readme.count(f"`{path.name}`") == 1, path.name


#: Whole pipelines, real processes: the slow tier (make test-all).
@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_runs_in_quick_mode(path, monkeypatch):
    from nbclient import NotebookClient

    monkeypatch.setenv("HYDROTHEORY_QUICK", "1")
    monkeypatch.setenv("MPLBACKEND", "module://matplotlib_inline.backend_inline")
    nb = jupytext.read(path)
    client = NotebookClient(nb, timeout=120, kernel_name="python3",
                            resources={"metadata": {"path": str(path.parent)}})
    client.execute()   # raises CellExecutionError on the first failing cell
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    assert not [o for o in outputs if o.get("output_type") == "error"]
    # the notebook shows what it is for: figures, or (theory) rendered formulas
    kinds = {k for o in outputs for k in o.get("data", {})}
    wanted = "text/markdown" if path.stem == "theory" else "image/png"
    assert wanted in kinds, f"{path.name} displayed no {wanted}"
    assert os.environ["HYDROTHEORY_QUICK"] == "1"
