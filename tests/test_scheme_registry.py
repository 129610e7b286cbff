"""The learning schemes behind one interface: one registry read by ``train``, the comparison and the
parser; the scheme recorded in every run's manifest and read from there, never guessed; adding a
scheme is one module (``tests/iterated_scheme.py``) and a registry entry."""
from __future__ import annotations

import json
import shutil

import numpy as np
import pytest

from conftest import run_cli
from hydrotheory import cli
from hydrotheory.commands.parsers import train as train_options
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.params import Params
from hydrotheory.learning import comparison, runs
from hydrotheory.learning.schemes import SCHEMES, scheme_named
from hydrotheory.learning.schemes.mmd import train_mmd_run
from hydrotheory.learning.mmd import MmdConfig

import iterated_scheme

#: Short games, and pursuer and evader unlike in speed and dipole, so that a swapped role shows.
SET = ["--set", "game.Tmax_over_T0=1", "--set", "pursuer.D=0.05", "--set", "evader.D=-0.02",
       "--set", "evader.v=0.12"]
PARAMS = Params().with_overrides([s for s in SET if s != "--set"])
TRAIN = ["train", "--runs", "1", "--episodes-per-phase", "3", "--seed", "4", "--workers", "1", *SET]
#: Per scheme, the options of a tiny run.
TINY = {"alternating": ["--phases", "2"], "mmd": ["--phases", "2"],
        "psro": ["--psro-iterations", "1", "--psro-episodes", "2", "--psro-eval-episodes", "2"]}



def _tree(folder):
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file() and p.name not in ("manifest.json", "run.lock")}


@pytest.fixture
def iterated(monkeypatch):
    """The test scheme registered as every scheme is: its name -> its module."""
    monkeypatch.setitem(SCHEMES, iterated_scheme.NAME, iterated_scheme.__name__)
    return iterated_scheme.NAME


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    """A tiny finished run folder of every registered scheme."""
    base = tmp_path_factory.mktemp("schemes")
    for name in SCHEMES:
        rc, err = run_cli(*TRAIN, "--scheme", name, *TINY[name], "--out", str(base / name))
        assert rc == 0, err
    return base


# -- one registry -------------------------------------------------------------------------------------
def test_every_entry_names_its_scheme_and_every_reader_lists_the_registry():
    assert [scheme_named(name).name for name in SCHEMES] == list(SCHEMES)
    assert comparison.SCHEMES == tuple(SCHEMES)
    assert train_options.SCHEMES is SCHEMES                      # the parser's choices: the registry itself


def test_the_command_line_offers_a_registered_scheme(iterated):
    args = cli.build_parser(["train"]).parse_args(["train", "--scheme", iterated, "--out", "x"])
    assert args.scheme == iterated


def test_an_unknown_scheme_is_refused_in_one_line():
    with pytest.raises(HydrotheoryError, match=r"^unknown learning scheme 'nope'; known: alternating, psro, mmd$"):
        scheme_named("nope")


# -- the scheme in the manifest -------------------------------------------------------------------------
@pytest.mark.parametrize("name", list(SCHEMES))
def test_the_manifest_records_the_scheme_and_resume_reads_it(trained, tmp_path, name):
    assert json.loads((trained / name / "run0" / "manifest.json").read_text())["scheme"] == name
    assert runs.recorded_scheme(trained / name / "run0") == name
    out = tmp_path / "out"
    shutil.copytree(trained / name, out)
    rc, err = run_cli("train", "--out", str(out), "--resume")          # no --scheme: the manifest's
    assert rc == 0, err
    assert _tree(out) == _tree(trained / name)


@pytest.mark.parametrize("stored, asked", [("alternating", "mmd"), ("mmd", "psro"), ("psro", "alternating")])
def test_another_schemes_resume_is_refused_naming_the_file_and_the_scheme(trained, tmp_path, stored, asked):
    out = tmp_path / "out"
    shutil.copytree(trained / stored, out)
    before = _tree(out)
    rc, err = run_cli(*TRAIN, "--scheme", asked, "--out", str(out), "--resume")
    lines = err.strip().splitlines()
    assert rc == 2 and len(lines) == 1, err
    assert str(out / "run0" / "manifest.json") in lines[0] and f"the {stored} scheme" in lines[0], err
    assert _tree(out) == before


def test_a_checkpoint_of_another_scheme_is_refused_naming_the_file_and_the_scheme(trained, tmp_path):
    d = tmp_path / "run0"
    shutil.copytree(trained / "mmd" / "run0", d)
    shutil.copy(trained / "psro" / "run0" / "checkpoint.npz", d / "checkpoint.npz")
    before = _tree(d)
    with pytest.raises(runs.ForeignCheckpoint, match=rf"^{d / 'checkpoint.npz'}: not a hydrotheory checkpoint of mmd"):
        train_mmd_run(PARAMS, d, MmdConfig(), seed=4, phases=2, episodes_per_phase=3, resume=True)
    assert _tree(d) == before


def test_a_manifest_without_a_scheme_is_refused_in_one_line(trained, tmp_path):
    out = tmp_path / "out"
    shutil.copytree(trained / "mmd", out)
    path = out / "run0" / "manifest.json"
    manifest = json.loads(path.read_text())
    del manifest["scheme"]
    path.write_text(json.dumps(manifest))
    rc, err = run_cli("train", "--out", str(out), "--resume")
    lines = err.strip().splitlines()
    assert rc == 2 and len(lines) == 1 and f"{path}: records no learning scheme" in lines[0], err
    assert "--force" in lines[0], err                   # the way out, named


# -- adding a scheme: one module and a registry entry --------------------------------------------------------
def test_a_new_scheme_trains_checkpoints_and_resumes_through_the_command(iterated, tmp_path):
    whole, part = tmp_path / "whole", tmp_path / "part"
    for out, phases in ((whole, "3"), (part, "2")):
        rc, err = run_cli(*TRAIN, "--scheme", iterated, "--phases", phases, "--out", str(out))
        assert rc == 0, err
    assert json.loads((part / "run0" / "manifest.json").read_text())["scheme"] == iterated
    rc, err = run_cli("train", "--out", str(part), "--resume", "--phases", "3")     # the scheme from the manifest
    assert rc == 0, err
    assert _tree(part) == _tree(whole)
    files = sorted(_tree(whole))
    assert files == ["run0/checkpoint.npz"] + [f"run0/policies/round{k:02d}_{r}.npz" for k in (1, 2, 3)
                                                for r in ("evader", "pursuer")]
    with np.load(whole / "run0" / "policies" / "round03_pursuer.npz") as z:
        assert z["xi"].shape == (3, 13) and np.abs(z["xi"]).max() > 0


def test_a_new_scheme_refuses_the_options_of_another(iterated, tmp_path):
    rc, err = run_cli(*TRAIN, "--scheme", iterated, "--mmd-eta", "0.1", "--out", str(tmp_path / "out"))
    assert rc == 2 and err.strip().endswith("--mmd-eta applies only to --scheme mmd"), err
    assert not (tmp_path / "out").exists()


def test_a_new_scheme_enters_the_comparison_by_its_registry_entry(iterated, tmp_path):
    sizes = comparison.Sizes(budget=6, checkpoints=1, br_episodes=2, eval_episodes=2, seeds=1, psro_iterations=1,
                             psro_eval_episodes=2, crossplay_episodes=2)
    budget = comparison._budget(sizes)
    points = scheme_named(iterated).snapshots(PARAMS, 3, budget, tmp_path)
    assert [games for games, _, _ in points] == [2 * sizes.phase_games]
    again = scheme_named(iterated).snapshots(PARAMS, 3, budget, tmp_path)      # resumed: the same policies
    assert all(np.array_equal(a[1].xi, b[1].xi) and np.array_equal(a[2].xi, b[2].xi) for a, b in zip(points, again))
