"""No finished work replaced: a sweep folder holding another spec's sweep is refused in
one line naming what differs and how to proceed; ``--force`` replaces it only once complete."""
from __future__ import annotations


import pandas as pd
import pytest

from conftest import run_cli
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.sweep import dask_sweep

SPEC = ('name = "{name}"\nroot_seed = 1\nreplicates = 1\ntasks = ["pure_pursuit_phase"]\n'
        '[base]\ngame = {{ Tmax_over_T0 = 2.0 }}\npursuer = {{ v = 0.2, D = 0.05 }}\nevader = {{ D = -0.02 }}\n'
        '[args.pure_pursuit_phase]\nepisodes = 2\nN_p = {n_p}\n')



def _tree(folder):
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.fixture()
def specs(tmp_path):
    a, b = tmp_path / "A.toml", tmp_path / "B.toml"
    a.write_text(SPEC.format(name="alpha", n_p=5))
    b.write_text(SPEC.format(name="beta", n_p=7))
    return a, b


def test_a_foreign_sweep_is_refused_and_force_replaces_it_once_complete(tmp_path, specs, monkeypatch):
    a, b = specs
    out = tmp_path / "out"
    assert run_cli("sweep", str(a), "--out", str(out), "--workers", "1")[0] == 0
    finished_a = _tree(out)
    # another spec: refused, naming what differs and --force, nothing touched
    rc, err = run_cli("sweep", str(b), "--out", str(out), "--workers", "1")
    assert rc == 2 and len(err.strip().splitlines()) == 1, err
    assert "'alpha' there, 'beta' here" in err and "args" in err and "--force" in err and "1 finished task" in err
    assert _tree(out) == finished_a
    # the same spec with a comment added is the same sweep
    a.write_text("# the same sweep\n" + a.read_text())
    assert run_cli("sweep", str(a), "--out", str(out), "--workers", "1")[0] == 0
    # --force, interrupted: the old results stay
    real = dask_sweep._compute

    def interrupted(*args, **kw):
        raise KeyboardInterrupt

    monkeypatch.setattr(dask_sweep, "_compute", interrupted)
    assert run_cli("sweep", str(b), "--out", str(out), "--workers", "1", "--force")[0] == 130
    assert (out / "results.parquet").read_bytes() == finished_a["results.parquet"]
    assert (out / "spec.toml").read_text().startswith("# the same sweep")
    monkeypatch.setattr(dask_sweep, "_compute", real)
    # --force, to the end: the new sweep in place, equal to a fresh one, no staging left
    assert run_cli("sweep", str(b), "--out", str(out), "--workers", "1", "--force")[0] == 0
    assert run_cli("sweep", str(b), "--out", str(tmp_path / "fresh"), "--workers", "1")[0] == 0
    pd.testing.assert_frame_equal(pd.read_parquet(out / "results.parquet"),
                                  pd.read_parquet(tmp_path / "fresh" / "results.parquet"))
    assert (out / "spec.toml").read_text() == b.read_text()
    assert not (tmp_path / ".out.replacing").exists()


def test_the_studies_entry_refuses_a_foreign_folder(tmp_path, specs):
    """``python -m hydrotheory.reproduce.studies NAME --out DIR`` runs the study through run_sweep."""
    a, _ = specs
    out = tmp_path / "out"
    out.mkdir()
    (out / "spec.toml").write_text(a.read_text())
    with pytest.raises(HydrotheoryError, match="holds the sweep of another spec.*'alpha' there, 'arena_small' here"):
        dask_sweep.run_sweep("arena_small", out, workers=1, progress=False)
    assert [p.name for p in out.iterdir()] == ["spec.toml"]
