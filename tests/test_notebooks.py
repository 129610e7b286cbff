"""Every notebook runs in quick mode (HYDROTHEORY_QUICK=1) without an error.

The notebooks are jupytext percent-format scripts (``notebooks/*.py``), the single source;
``make notebooks`` writes the paired ``.ipynb`` files for Jupyter into ``notebooks/ipynb/``.
"""
from __future__ import annotations

import os
from pathlib import Path

import jupytext
import pytest

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.py"))
#: jupytext formats of every notebook: the script here, its .ipynb in notebooks/ipynb/.
PAIRING = "ipynb//ipynb,py:percent"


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
        assert nb["metadata"]["jupytext"]["formats"] == PAIRING, path.name
        assert readme.count(f"`{path.name}`") == 1, path.name


def test_each_script_pairs_with_one_ipynb_outside_the_scripts_folder():
    """Jupyter lists each notebook once: the pairing (each header and notebooks/jupytext.toml) puts
    the one .ipynb of NAME.py at notebooks/ipynb/NAME.ipynb, and it pairs back to the script."""
    import tomllib

    from jupytext.paired_paths import paired_paths

    config = tomllib.loads((ROOT / "notebooks" / "jupytext.toml").read_text())
    assert config["formats"] == PAIRING
    for path in NOTEBOOKS:
        formats = jupytext.read(path).metadata["jupytext"]["formats"]
        assert formats == PAIRING, path.name
        pairs = [Path(p) for p, _ in paired_paths(str(path), "py:percent", formats)]
        ipynb = [p for p in pairs if p.suffix == ".ipynb"]
        assert ipynb == [ROOT / "notebooks" / "ipynb" / f"{path.stem}.ipynb"], path.name
        back = [Path(p) for p, _ in paired_paths(str(ipynb[0]), "ipynb", formats)]
        assert path in back, path.name


def test_make_notebooks_writes_the_ipynb_beside_not_among_the_scripts(tmp_path):
    """The Makefile's recipe, run on a copy: one .ipynb per script in notebooks/ipynb/ with the
    Python 3 kernel and the pairing, none in notebooks/, the scripts' bytes untouched."""
    import json
    import re
    import shutil
    import subprocess
    import sys

    recipe = re.search(r"^notebooks:.*\n\t(.+)$", (ROOT / "Makefile").read_text(), re.MULTILINE).group(1)
    command = recipe.replace("$(BIN)", str(Path(sys.executable).parent)).replace("--quiet ", "")
    shutil.copytree(ROOT / "notebooks", tmp_path / "notebooks", ignore=shutil.ignore_patterns("ipynb", "*.ipynb"))
    before = {p.name: p.read_bytes() for p in (tmp_path / "notebooks").glob("*.py")}
    subprocess.run(command, shell=True, cwd=tmp_path, check=True, capture_output=True)
    assert not list((tmp_path / "notebooks").glob("*.ipynb"))
    written = sorted(p.name for p in (tmp_path / "notebooks" / "ipynb").glob("*.ipynb"))
    assert written == sorted(f"{Path(n).stem}.ipynb" for n in before)
    for name in written:
        meta = json.loads((tmp_path / "notebooks" / "ipynb" / name).read_text())["metadata"]
        assert meta["kernelspec"]["name"] == "python3" and meta["jupytext"]["formats"] == PAIRING
    assert {p.name: p.read_bytes() for p in (tmp_path / "notebooks").glob("*.py")} == before


def test_jupyter_lists_each_notebook_once_after_saving_it(tmp_path):
    """Jupyter's jupytext contents manager over a copy of notebooks/: saving each script as a
    notebook writes its .ipynb into ipynb/, and the folder still lists each notebook once."""
    import shutil

    cm_module = pytest.importorskip("jupytext.sync_contentsmanager")
    shutil.copytree(ROOT / "notebooks", tmp_path / "notebooks", ignore=shutil.ignore_patterns("ipynb", "*.ipynb"))
    cm = cm_module.TextFileContentsManager(root_dir=str(tmp_path / "notebooks"))
    for path in NOTEBOOKS:
        cm.save(cm.get(path.name), path.name)
    listed = [Path(c["name"]).stem for c in cm.get("", content=True)["content"] if c["type"] == "notebook"]
    assert all(listed.count(p.stem) == 1 for p in NOTEBOOKS), listed
    paired = sorted(c["name"] for c in cm.get("ipynb", content=True)["content"])
    assert paired == sorted(f"{p.stem}.ipynb" for p in NOTEBOOKS)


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
