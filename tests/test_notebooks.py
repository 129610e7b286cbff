"""Every notebook runs in quick mode (HYDROTHEORY_QUICK=1) without an error, and is committed clean."""
from __future__ import annotations

import os
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))


def test_every_notebook_is_present_and_clean():
    names = {p.name for p in NOTEBOOKS}
    assert {"theory.ipynb", "model_and_angles.ipynb", "coevolution_gallery_switching.ipynb",
            "pure_pursuit_scan.ipynb", "reduced_model.ipynb", "supplementary.ipynb"} <= names
    for path in NOTEBOOKS:
        nb = nbformat.read(path, as_version=4)
        nbformat.validate(nb)
        code = [c for c in nb.cells if c.cell_type == "code"]
        assert all(not c.outputs and c.execution_count is None for c in code), f"{path.name} has outputs"
        first = code[0]
        assert "parameters" in first.metadata.get("tags", []), f"{path.name}: first code cell is not tagged"
        assert "QUICK" in first.source and "HYDROTHEORY_QUICK" in first.source


def test_generator_reproduces_the_committed_notebooks(tmp_path):
    import importlib.util

    spec = importlib.util.spec_from_file_location("build_notebooks", ROOT / "notebooks" / "build_notebooks.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    for path in mod.build(tmp_path):
        assert path.read_bytes() == (ROOT / "notebooks" / path.name).read_bytes(), \
            f"{path.name}: rerun python notebooks/build_notebooks.py"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_runs_in_quick_mode(path, tmp_path, monkeypatch):
    from nbclient import NotebookClient

    monkeypatch.setenv("HYDROTHEORY_QUICK", "1")
    monkeypatch.setenv("MPLBACKEND", "module://matplotlib_inline.backend_inline")
    nb = nbformat.read(path, as_version=4)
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
