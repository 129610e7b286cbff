"""Run directories: manifest, checkpoint refusal (corrupted / foreign), phase summary, reading back."""
import json
import zipfile

import numpy as np
import pandas as pd
import pytest

from hydrotheory.learning import runs
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.params import Params
from hydrotheory.learning.phases import train_run, train_runs

SHORT = Params().with_overrides(["game.Tmax_over_T0=4"])
PLAN = dict(episodes_per_phase=20, checkpoint_every=10, trajectory_every=10, trajectory_last=2, progress=False)


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory):
    out = tmp_path_factory.mktemp("runs") / "out"
    train_runs(SHORT, out, runs_=2, seed=5, phases=1, workers=1, **PLAN)
    return out


def _snapshot(d):
    return {str(p): (p.read_bytes(), p.stat().st_mtime_ns) for p in sorted(d.rglob("*")) if p.is_file()}


def test_manifest_records_parameters_seed_versions_git_and_times(two_runs):
    m = json.loads((two_runs / "run1" / "manifest.json").read_text())
    assert m["format"] == runs.RUN_FORMAT
    assert Params.from_dict(m["params"]) == SHORT and m["params_digest"] == SHORT.digest()
    assert m["plan"]["seed"] == 5 and m["plan"]["run"] == 1 and m["plan"]["episodes_per_phase"] == 20
    assert {"python", "numpy", "numba", "pyarrow"} <= set(m["versions"])
    assert set(m["git"]) == {"commit", "dirty"}
    assert m["git"]["commit"] is None or len(m["git"]["commit"]) == 40
    assert m["started"] <= m["finished"]


def test_independent_runs_have_independent_logs(two_runs):
    a, b = runs.load_runs(two_runs)
    assert (a.run, b.run) == (0, 1)
    assert not np.array_equal(a.episodes["T"], b.episodes["T"])


def test_trajectories_are_sampled_every_k_and_at_the_end(two_runs):
    data = runs.load_run(two_runs / "run0")
    assert sorted(t.episode for t in data.trajectories) == [0, 10, 18, 19]
    for t in data.trajectories:
        row = data.episodes[(data.episodes.phase == t.phase) & (data.episodes.episode == t.episode)].iloc[0]
        assert t.T == row["T"] and t.captured == row["captured"] and t.data.shape == (t.T + 1, 12)
        R = np.hypot(t.data[:, 4] - t.data[:, 1], t.data[:, 5] - t.data[:, 2])
        np.testing.assert_allclose(R[0], SHORT.game.R0, rtol=1e-6)            # start at R0 (float32 store)
        assert (R[-1] <= SHORT.Rc * (1 + 1e-5)) == t.captured


def _resume(d):
    train_run(SHORT, d, seed=5, phases=2, resume=True, **PLAN)


def test_corrupted_checkpoint_is_not_trusted_but_rebuilt_from_the_phase_end(two_runs, tmp_path, capsys):
    """A flipped byte or a truncation: the checkpoint is rebuilt from the phase-1 policies and log."""
    import shutil

    for spoil in ("flip", "truncate"):
        d = tmp_path / spoil / "run0"
        shutil.copytree(two_runs / "run0", d)
        ck = d / "checkpoint.npz"
        good = runs.read_checkpoint(d, SHORT, runs.RunPlan(run=0, seed=5, phases=1, **_PLAN_FIELDS))
        raw = bytearray(ck.read_bytes())
        if spoil == "flip":
            raw[len(raw) // 2] ^= 0xFF                           # one byte inside the stored arrays
        ck.write_bytes(bytes(raw if spoil == "flip" else raw[: len(raw) // 3]))
        train_run(SHORT, d, seed=5, phases=1, resume=True, **PLAN)
        assert "checkpoint.npz damaged" in capsys.readouterr().out
        again = runs.read_checkpoint(d, SHORT, runs.RunPlan(run=0, seed=5, phases=1, **_PLAN_FIELDS))
        assert again.done == good.done == 20 and np.array_equal(again.T, good.T)
        assert all(np.array_equal(again.states[r][k], good.states[r][k]) for r in runs.ROLES for k in ("xi", "v", "w"))


_PLAN_FIELDS = dict(episodes_per_phase=20, checkpoint_every=10, trajectory_every=10, trajectory_last=2)


def test_checkpoint_with_valid_zip_but_edited_array_fails_the_checksum(two_runs, tmp_path):
    import shutil

    d = tmp_path / "run0"
    shutil.copytree(two_runs / "run0", d)
    with np.load(d / "checkpoint.npz") as z:
        arrays = {k: z[k] for k in z.files}
    arrays["pursuer_xi"] = arrays["pursuer_xi"] + 1e-9
    np.savez(d / "checkpoint.npz", **arrays)
    with pytest.raises(runs.CheckpointDamaged, match="checksum"):
        runs.read_checkpoint(d, SHORT, runs.RunPlan(run=0, seed=5, phases=1, **_PLAN_FIELDS))


def test_foreign_checkpoint_is_refused(two_runs, tmp_path):
    import shutil

    d = tmp_path / "run0"
    shutil.copytree(two_runs / "run0", d)
    shutil.copy(two_runs / "run1" / "checkpoint.npz", d / "checkpoint.npz")   # another run's checkpoint
    before = _snapshot(d)
    with pytest.raises(HydrotheoryError, match="belongs to another run"):
        _resume(d)
    assert _snapshot(d) == before
    shutil.copy(d / "policies" / "phase01_pursuer.npz", d / "checkpoint.npz")  # not a checkpoint at all
    before = _snapshot(d)
    with pytest.raises(HydrotheoryError, match="not a hydrotheory checkpoint"):
        _resume(d)
    assert _snapshot(d) == before


def test_resume_with_other_parameters_or_plan_is_refused(two_runs):
    d = two_runs / "run0"
    before = _snapshot(d)
    with pytest.raises(HydrotheoryError, match="other parameters"):
        train_run(Params(), d, seed=5, phases=2, resume=True, **PLAN)
    with pytest.raises(HydrotheoryError, match="seed"):
        train_run(SHORT, d, seed=6, phases=2, resume=True, **PLAN)
    with pytest.raises(HydrotheoryError, match="already exists"):
        train_run(SHORT, d, seed=5, phases=2, **PLAN)
    assert _snapshot(d) == before


def test_policy_files_hold_no_pickle_and_load(two_runs):
    from hydrotheory.agents.policies import load_policy

    for path in (two_runs / "run0" / "policies").glob("*.npz"):
        with zipfile.ZipFile(path) as z:
            for name in z.namelist():
                np.load(z.open(name), allow_pickle=False)          # raises on object arrays
        assert load_policy(path).xi.shape == (3, 13)


def test_phase_summary_against_a_direct_computation():
    rng = np.random.default_rng(0)
    rows = []
    for run in range(2):
        for phase in (1, 2):
            x = rng.random(30)
            rows += [(run, phase, runs.role_of_phase(phase), k, 0, x[k], False) for k in range(30)]
    df = pd.DataFrame(rows, columns=list(runs.EPISODE_COLUMNS[:7])).sample(frac=1, random_state=1)   # shuffled
    table = runs.phase_summary(df, last=7)
    assert list(table.columns) == ["run", "phase", "learner", "episodes", "mean_T_over_Tmax", "sem"]
    for row in table.itertuples():
        g = df[(df.run == row.run) & (df.phase == row.phase)].sort_values("episode")
        x = g.T_over_Tmax.to_numpy()[-7:]
        assert row.mean_T_over_Tmax == pytest.approx(x.mean())
        assert row.sem == pytest.approx(np.std(x, ddof=1) / np.sqrt(7))
        assert row.learner == ("pursuer" if row.phase == 1 else "evader") and row.episodes == 7
    with pytest.raises(HydrotheoryError, match="last"):
        runs.phase_summary(df, last=0)


def test_plan_validation_names_the_field():
    with pytest.raises(HydrotheoryError, match="episodes_per_phase must be an integer >= 1"):
        runs.RunPlan(episodes_per_phase=0).validate()
    with pytest.raises(HydrotheoryError, match="seed"):
        runs.RunPlan(seed=-1).validate()


def test_fig2a_running_mean_and_markings():
    import matplotlib

    from hydrotheory.figures.fig2_coevolution import fig2a_coevolution, running_mean

    x = np.random.default_rng(2).random(37)
    direct = [x[max(0, i - 5):i + 5].mean() for i in range(37)]          # previous 5 and next 4 + itself
    np.testing.assert_allclose(running_mean(x, 10), direct, rtol=1e-12)
    rows = [(run, p, runs.role_of_phase(p), k, 0, 0.1 * p + 0.01 * run, False)
            for run in range(3) for p in (1, 2, 3) for k in range(40)]
    df = pd.DataFrame(rows, columns=list(runs.EPISODE_COLUMNS[:7]))
    fig = fig2a_coevolution(df, episodes_per_phase=40, baseline=0.4, window=10)
    ax = fig.axes[0]
    curves = [ln for ln in ax.get_lines() if ln.get_label().startswith("run")]
    assert [ln.get_label() for ln in curves] == ["run0", "run1", "run2"]   # named as their folders
    for run, ln in enumerate(curves):
        xs, ys = ln.get_data()
        assert list(xs) == list(range(120))
        assert ys[20] == pytest.approx(0.1 + 0.01 * run) and ys[100] == pytest.approx(0.3 + 0.01 * run)
    dashed = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
    assert len(dashed) == 1 and set(dashed[0].get_ydata()) == {0.4}
    bounds = sorted({ln.get_xdata()[0] for ln in ax.get_lines() if ln.get_xdata()[0] == ln.get_xdata()[-1]
                     and ln.get_linestyle() == "-" and not ln.get_label().startswith("run")})
    assert bounds == [40, 80]
    labels = [t.get_text() for t in ax.texts]
    assert labels == ["1: pursuer", "2: evader", "3: pursuer"]
    matplotlib.pyplot.close(fig)
    no_base = fig2a_coevolution(df, episodes_per_phase=40)
    assert not [ln for ln in no_base.axes[0].get_lines() if ln.get_linestyle() == "--"]


def test_run_killed_before_its_manifest_starts_afresh_but_foreign_folders_are_refused(tmp_path):
    d = tmp_path / "run0"
    d.mkdir()
    (d / "run.lock").write_text("")                           # what a kill right after the mkdir leaves
    train_run(SHORT, d, seed=5, phases=1, resume=True, **PLAN)
    assert runs.read_manifest(d)["finished"] is not None
    other = tmp_path / "other"
    other.mkdir()
    (other / "data.csv").write_text("x")
    with pytest.raises(HydrotheoryError, match="no manifest"):
        train_run(SHORT, other, seed=5, phases=1, resume=True, **PLAN)
    assert [p.name for p in other.iterdir()] == ["data.csv"]


def test_every_label_names_a_run_as_its_folder(two_runs):
    """Captions of stored games (gallery, switching figure) name run r as its folder run_dir(., r)."""
    from hydrotheory.analysis.gallery_picker import describe_episode
    from hydrotheory.analysis.switching import _stored_switch

    data = runs.load_runs(two_runs)
    for r in data:
        t = r.trajectories[0]
        summary = describe_episode(t.data, SHORT, t.run, t.phase, t.episode, t.captured)
        assert summary.caption().split()[0] == r.path.name == runs.run_dir(two_runs, t.run).name
    found = _stored_switch(data, SHORT)
    if found is not None:
        assert found[2].split()[0] in {r.path.name for r in data}


def test_no_writer_numbers_runs_from_one():
    """No f-string of the package turns a run index into run{index + 1} (the folders count from 0)."""
    import ast
    from pathlib import Path

    import hydrotheory

    bad = []
    for path in Path(hydrotheory.__file__).parent.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if not isinstance(node, ast.JoinedStr):
                continue
            parts = node.values
            for before, value in zip(parts, parts[1:]):
                if (isinstance(before, ast.Constant) and str(before.value).lower().endswith(("run", "run "))
                        and isinstance(value, ast.FormattedValue) and isinstance(value.value, ast.BinOp)
                        and isinstance(value.value.op, ast.Add)):
                    bad.append(f"{path.name}:{node.lineno}")
    assert not bad, bad
