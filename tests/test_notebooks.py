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
            "supplementary", "ppo_pursuer"} <= names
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


#: Notebooks already run in this test process, by path: the PPO checks read the run of the
#: per-notebook test instead of training again.
_EXECUTED = {}


def run_quick(path, monkeypatch, cache=True):
    """``path`` executed in quick mode (raises CellExecutionError on the first failing cell)."""
    from nbclient import NotebookClient

    monkeypatch.setenv("HYDROTHEORY_QUICK", "1")
    monkeypatch.setenv("MPLBACKEND", "module://matplotlib_inline.backend_inline")
    if cache and path in _EXECUTED:
        return _EXECUTED[path]
    nb = jupytext.read(path)
    client = NotebookClient(nb, timeout=120, kernel_name="python3",
                            resources={"metadata": {"path": str(path.parent)}})
    client.execute()
    if cache:
        _EXECUTED[path] = nb
    return nb


def outputs_of(nb):
    return [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]


def printed(nb) -> str:
    return "".join(o.get("text", "") for o in outputs_of(nb) if o.get("output_type") == "stream")


def images(nb) -> int:
    return sum("image/png" in o.get("data", {}) for o in outputs_of(nb))


#: Whole pipelines, real processes: the slow tier (make test-all).
@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_runs_in_quick_mode(path, monkeypatch):
    nb = run_quick(path, monkeypatch)
    outputs = outputs_of(nb)
    assert not [o for o in outputs if o.get("output_type") == "error"]
    # the notebook shows what it is for: figures, or (theory) rendered formulas
    kinds = {k for o in outputs for k in o.get("data", {})}
    wanted = "text/markdown" if path.stem == "theory" else "image/png"
    assert wanted in kinds, f"{path.name} displayed no {wanted}"
    assert os.environ["HYDROTHEORY_QUICK"] == "1"


PPO_NOTEBOOK = ROOT / "notebooks" / "ppo_pursuer.py"
#: What the PPO notebook prints for each way the trained pursuer plays.
PPO_SCORE = r"PPO {} pursuer vs saved evader: capture fraction = ([0-9.]+), <T>/Tmax = ([0-9.]+)"
PPO_SKIPPED = "stable_baselines3 is not importable"


@pytest.mark.slow
def test_ppo_notebook_trains_and_scores_ppo_where_stable_baselines3_imports(monkeypatch):
    """With the rl extra the PPO cells run: the trained pursuer's scores are printed and its game drawn."""
    import re

    pytest.importorskip("stable_baselines3", reason='needs the rl extra (pip install -e ".[rl]")')
    nb = run_quick(PPO_NOTEBOOK, monkeypatch)
    text = printed(nb)
    assert PPO_SKIPPED not in text
    for mode in ("deterministic", "stochastic"):
        score = re.search(PPO_SCORE.format(mode), text)
        assert score, f"no {mode} PPO score printed:\n{text}"
        assert 0 <= float(score[1]) <= 1 and 0 < float(score[2]) <= 1
    assert images(nb) == 2, "the comparison and the rendered PPO game"


@pytest.mark.slow
def test_ppo_notebook_says_it_skips_ppo_without_stable_baselines3(tmp_path, monkeypatch):
    """A stable_baselines3 that fails to import (first on the kernel's path): one line says so, the
    PPO cells are skipped, and the package's learners are still compared in a figure."""
    (tmp_path / "stable_baselines3.py").write_text("raise ImportError('hidden by the test')\n")
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join(filter(None, [str(tmp_path), os.environ.get("PYTHONPATH")])))
    nb = run_quick(PPO_NOTEBOOK, monkeypatch, cache=False)
    text = printed(nb)
    assert text.count(PPO_SKIPPED) == 1
    assert "natural actor-critic pursuer vs saved evader: capture fraction" in text
    assert "PPO deterministic" not in text
    assert images(nb) == 1
