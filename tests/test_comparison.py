"""The equal-budget comparison of the training schemes by their duality gap, on short games (Tmax = 2 T0)."""
import json
import sys
import shutil
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from kill9 import kill_after_checkpoint

from hydrotheory.core.errors import ParameterError
from hydrotheory.core.params import Params
from hydrotheory.figures.schemes import schemes_figure
from hydrotheory.learning import comparison
from hydrotheory.learning.schemes import alternating as alternating_scheme
from hydrotheory.learning.comparison import GOAL, SCHEMES, Sizes, main, run_comparison

SHORT = Params().with_overrides(["game.Tmax_over_T0=2"])
TINY = Sizes(budget=12, checkpoints=2, br_episodes=2, eval_episodes=2, seeds=2, psro_iterations=2,
             psro_eval_episodes=2, crossplay_episodes=3, gap_seed=7)
OUTPUTS = ("schemes.csv", "crossplay.csv", "census.csv", "summary.json", "manifest.json")


def quiet(_msg):
    pass


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    out = tmp_path_factory.mktemp("schemes") / "a"
    run_comparison(SHORT, TINY, out, log=quiet)
    return out


@pytest.mark.parametrize("field, value", [("budget", 5), ("checkpoints", 7), ("br_episodes", 0),
                                          ("eval_episodes", 1), ("seeds", True), ("crossplay_episodes", 1.5),
                                          ("final_br_episodes", 0)])
def test_a_bad_size_is_refused_naming_the_field(field, value):
    with pytest.raises(ParameterError, match=rf"^sizes\.{field} must be"):
        Sizes(**{field: value})


def test_the_command_refuses_a_bad_size_before_writing(tmp_path, capsys):
    out = tmp_path / "never"
    assert main(["--out", str(out), "--size", "smoke", "--br-episodes", "0"]) == 2
    err = capsys.readouterr().err
    assert "sizes.br_episodes" in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_a_tiny_comparison_writes_every_table(tiny):
    for name in OUTPUTS:
        assert (tiny / name).stat().st_size > 0, name
    table = pd.read_csv(tiny / "schemes.csv")
    assert list(table.columns) == ["scheme", "seed", "checkpoint", "training_episodes", "G", "G_sem", "upper",
                                   "lower", "value", "br_episodes", "eval_episodes"]
    assert len(table) == len(SCHEMES) * TINY.seeds * (TINY.checkpoints + 1)
    assert np.allclose(table.G, table.upper - table.lower)
    assert set(table.br_episodes) == {2} and set(table.eval_episodes) == {2}
    # equal budgets: every scheme has spent 12 games at the last checkpoint, 6 at the first
    assert set(table[table.checkpoint == 2].training_episodes) == {12}
    assert set(table[table.checkpoint == 1].training_episodes) == {6}
    start = table[table.checkpoint == 0]
    assert start.G.nunique() == 1 and set(start.training_episodes) == {0}
    cross = pd.read_csv(tiny / "crossplay.csv")
    assert len(cross) == 9 and cross.mean_T_over_Tmax.between(0, 1).all()
    census = pd.read_csv(tiny / "census.csv")
    for (seed, role), g in census.groupby(["seed", "role"]):
        assert g.share.sum() == pytest.approx(1.0) and (g.won_share <= g.share + 1e-12).all()
    assert set(census.seed) == {0, 1}


def test_a_rerun_reuses_every_finished_unit(tiny, monkeypatch):
    before = {p.name: (p.stat().st_mtime_ns, p.read_bytes()) for p in (tiny / "units").glob("*.npz")}
    csv = (tiny / "schemes.csv").read_bytes()

    def must_not_run(job):
        raise AssertionError(f"recomputed {job[0]}")

    monkeypatch.setattr(comparison, "_compute_unit", must_not_run)
    monkeypatch.setattr(comparison, "_final_games", must_not_run)
    run_comparison(SHORT, TINY, tiny, log=quiet)
    after = {p.name: (p.stat().st_mtime_ns, p.read_bytes()) for p in (tiny / "units").glob("*.npz")}
    assert after == before and len(before) == 1 + len(SCHEMES) * TINY.seeds + 1
    assert (tiny / "schemes.csv").read_bytes() == csv


def _payload_offset(npz, member: str) -> int:
    """Offset of a member's stored bytes in a zip file (after its local header)."""
    import struct
    import zipfile
    info = zipfile.ZipFile(npz).getinfo(member)
    head = npz.read_bytes()[info.header_offset:info.header_offset + 30]
    name_len, extra_len = struct.unpack("<HH", head[26:30])
    return info.header_offset + 30 + name_len + extra_len


def test_a_damaged_unit_is_recomputed_alone(tiny, tmp_path, monkeypatch):
    import shutil
    out = tmp_path / "copy"
    shutil.copytree(tiny, out)
    victim = out / "units" / "mmd-seed1.npz"
    data = bytearray(victim.read_bytes())
    data[_payload_offset(victim, "gap.npy") + 130] ^= 0xFF      # a byte of the gap values themselves
    victim.write_bytes(bytes(data))
    done = []
    real = comparison._compute_unit
    monkeypatch.setattr(comparison, "_compute_unit", lambda job: done.append(job[0].stem) or real(job))
    run_comparison(SHORT, TINY, out, log=quiet)
    assert done == ["mmd-seed1"]
    for name in ("schemes.csv", "crossplay.csv", "census.csv"):
        assert (out / name).read_bytes() == (tiny / name).read_bytes(), name


def test_same_seed_same_bytes_other_gap_seed_other_numbers(tiny, tmp_path):
    again = tmp_path / "b"
    run_comparison(SHORT, TINY, again, log=quiet)
    for name in ("schemes.csv", "crossplay.csv", "census.csv", "summary.json"):
        assert (again / name).read_bytes() == (tiny / name).read_bytes(), name
    other = tmp_path / "c"
    run_comparison(SHORT, Sizes(**{**TINY.__dict__, "gap_seed": 8}), other, schemes=("alternating",), log=quiet)
    a, b = pd.read_csv(tiny / "schemes.csv"), pd.read_csv(other / "schemes.csv")
    assert not np.array_equal(a[a.scheme == "alternating"].value.to_numpy(), b.value.to_numpy())


def test_the_figure_draws_the_numbers_of_a_doctored_table():
    rows = []
    for scheme, base in (("alternating", 0.5), ("mmd", 0.3)):
        for seed, shift in ((0, -0.1), (1, 0.1)):
            for k in range(3):
                rows.append({"scheme": scheme, "seed": seed, "checkpoint": k, "training_episodes": 100 * k,
                             "G": base / (k + 1) + shift, "br_episodes": 77, "eval_episodes": 11})
    table = pd.DataFrame(rows)
    cross = pd.DataFrame([{"pursuer_scheme": p, "evader_scheme": e, "mean_T_over_Tmax": v}
                          for (p, e), v in {("alternating", "alternating"): 0.9, ("alternating", "mmd"): 0.1,
                                            ("mmd", "alternating"): 0.4, ("mmd", "mmd"): 0.6}.items()])
    fig = schemes_figure(table, cross, GOAL)
    gaps, heat = fig.axes[0], fig.axes[1]
    lines = [line for line in gaps.lines if line.get_label().startswith(("alternating", "mmd"))]
    assert [line.get_label() for line in lines] == ["alternating (2 seeds)", "mmd (2 seeds)"]
    np.testing.assert_allclose(lines[0].get_xdata(), [0, 100, 200])
    np.testing.assert_allclose(lines[0].get_ydata(), [0.5, 0.25, 0.5 / 3])
    np.testing.assert_allclose(lines[1].get_ydata(), [0.3, 0.15, 0.1])
    assert "77" in gaps.get_title()
    np.testing.assert_allclose(heat.images[0].get_array(), [[0.9, 0.1], [0.4, 0.6]])
    with pytest.raises(ValueError, match="G"):
        schemes_figure(table.drop(columns="G"), cross, GOAL)


def test_the_reproduce_step_caches_draws_and_reports_the_comparison(tiny, tmp_path):
    from hydrotheory.reproduce.pipeline import PAPER, QUICK, Context, plan_with
    from hydrotheory.reproduce.render import readme_text, render_schemes
    from hydrotheory.reproduce.steps import STEPS, step_schemes

    assert PAPER.schemes == comparison.SIZES["small"] and QUICK.schemes == comparison.SIZES["smoke"]
    assert ("schemes", step_schemes) in STEPS
    ctx = Context(SHORT, plan_with(PAPER, schemes=TINY), tmp_path / "data", tmp_path / "out", "cmd",
                  progress=False, log=quiet)
    step_schemes(ctx)
    assert not ctx.work["schemes"].reused
    for name in ("schemes.csv", "crossplay.csv", "census.csv"):   # the same numbers as the module's own run
        assert (ctx.work["schemes"].path / name).read_bytes() == (tiny / name).read_bytes(), name
    ctx.out_dir.mkdir()
    render_schemes(ctx)
    assert (ctx.out_dir / "schemes.png").stat().st_size > 0 and "schemes.pdf" in ctx.files
    text = readme_text(ctx)
    table = pd.read_csv(tiny / "schemes.csv")
    last = table[(table.scheme == "psro") & (table.seed == 1)].sort_values("checkpoint").iloc[-1]
    assert "## Learning toward the equilibrium" in text and f"{last.G:.3f} +- {last.G_sem:.3f}" in text
    for size, folder in (("large", "schemes"), ("paper", "schemes-paper")):   # no committed study in tmp_path
        assert f"--out paper_figures/studies/{folder} --size {size}" in text
        assert f"(no outputs of it in `studies/{folder}/`)" in text
    step_schemes(ctx)
    assert ctx.work["schemes"].reused


def test_the_goal_and_the_bracket_come_from_the_last_checkpoint_of_every_seed():
    rows = [{"scheme": s, "seed": k, "checkpoint": c, "G": G, "G_sem": 0.02, "upper": up, "lower": up - G}
            for s, finals in (("alternating", (0.15, 0.25)), ("psro", (0.1, 0.19)))
            for k, G in enumerate(finals)
            for c, G, up in ((0, 0.9, 1.0), (1, G, 0.6 + 0.1 * k))]
    s = comparison.summary_of(pd.DataFrame(rows), "psro")
    assert s["goal_reached"] == {"alternating": False, "psro": True}
    assert s["goal_reached_beyond_noise"] == {"alternating": False, "psro": False}   # 0.19 + 0.04 > 0.2
    # bracket: max over seeds of the lower ends (0.5, 0.51), min of the upper ends (0.6, 0.7)
    assert s["bracket"]["lower"] == pytest.approx(0.51) and s["bracket"]["upper"] == pytest.approx(0.6)


@pytest.mark.slow
def test_two_worker_processes_give_the_same_bytes(tiny, tmp_path):
    run_comparison(SHORT, TINY, tmp_path / "w2", workers=2, log=quiet)
    for name in ("schemes.csv", "crossplay.csv", "census.csv"):
        assert (tmp_path / "w2" / name).read_bytes() == (tiny / name).read_bytes(), name


def test_an_interrupted_unit_keeps_its_measured_gaps_and_ends_with_the_same_bytes(tiny, tmp_path, monkeypatch):
    """A failure during the second gap of a unit leaves its work folder; the rerun measures only what is missing."""
    out, calls = tmp_path / "cut", []
    real = comparison.duality_gap

    def failing(*a, **k):
        calls.append(k["seed"])
        if len(calls) == 3:             # uniform k=0, alternating-seed0 k=1, then its k=2 fails
            raise RuntimeError("killed")
        return real(*a, **k)

    monkeypatch.setattr(comparison, "duality_gap", failing)
    with pytest.raises(RuntimeError, match="killed"):
        run_comparison(SHORT, TINY, out, log=quiet)
    work = out / ".work" / "alternating-seed0"
    assert (work / "gap1.json").exists() and not (work / "gap2.json").exists()
    assert (work / "run" / "manifest.json").exists()
    rows = {r["unit"]: r for r in comparison.progress_rows(SHORT, TINY, out)}
    assert rows["uniform"]["state"] == "done"
    assert (rows["alternating-seed0"]["state"], rows["alternating-seed0"]["training_games"],
            rows["alternating-seed0"]["gaps"]) == ("in progress", TINY.budget, 1)
    assert rows["mmd-seed1"]["state"] == "not started" and rows["mmd-seed1"]["training_games"] == 0
    other = {r["unit"]: r for r in comparison.progress_rows(SHORT, replace(TINY, gap_seed=8), out)}
    for unit in ("uniform", "alternating-seed0"):       # work of other sizes is not counted, and says why
        assert (other[unit]["state"], other[unit]["why"]) == ("stale", "sizes")
    assert main(["--out", str(out), "--size", "smoke", "--status"]) == 0 and not (out / "schemes.csv").exists()
    calls.clear()
    monkeypatch.setattr(comparison, "duality_gap", lambda *a, **k: calls.append(k["seed"]) or real(*a, **k))
    run_comparison(SHORT, TINY, out, log=quiet)
    # alternating-seed0's k=2, then both checkpoints of the 5 other units
    assert len(calls) == 1 + 2 * (len(SCHEMES) * TINY.seeds - 1)
    assert not (out / ".work").exists()
    for name in ("schemes.csv", "crossplay.csv", "census.csv", "summary.json"):
        assert (out / name).read_bytes() == (tiny / name).read_bytes(), name


def test_the_status_says_why_finished_units_are_stale(tiny, tmp_path, monkeypatch):
    """Units of older code or other parameters are named with the part of their identity that differs;
    a unit file whose bytes no longer match its checksum is damaged."""
    out = tmp_path / "copy"
    shutil.copytree(tiny, out)
    assert {r["state"] for r in comparison.progress_rows(SHORT, TINY, out)} == {"done"}
    faster = replace(SHORT, pursuer=replace(SHORT.pursuer, v=0.2))
    assert {r["why"] for r in comparison.progress_rows(faster, TINY, out)} == {"params"}
    real = comparison._code_digest()
    monkeypatch.setattr(comparison, "_code_digest", lambda: "0123456789abcdef")
    rows = comparison.progress_rows(SHORT, TINY, out)
    assert {(r["state"], r["why"]) for r in rows} == {("stale", f"code {real} not 0123456789abcdef")}
    assert f"(code {real} not 0123456789abcdef)" in comparison._status_lines(rows)[1]
    monkeypatch.undo()
    unit = out / "units" / "mmd-seed1.npz"
    with np.load(unit) as z:
        arrays = {k: np.array(z[k]) for k in z.files}
    arrays["gap"] = arrays["gap"] + 0.1
    np.savez(unit, **arrays)
    rows = {r["unit"]: r for r in comparison.progress_rows(SHORT, TINY, out)}
    assert (rows["mmd-seed1"]["state"], rows["mmd-seed1"]["why"]) == ("stale", "damaged")
    assert rows["mmd-seed0"]["state"] == "done"


def test_a_work_folder_of_another_identity_is_not_reused(tiny, tmp_path, monkeypatch):
    out = tmp_path / "stale"
    stale = out / ".work" / "psro-seed0"
    stale.mkdir(parents=True)
    (stale / "identity.json").write_text("another comparison")
    (stale / "gap1.json").write_text('{"gap": 99}')
    run_comparison(SHORT, TINY, out, log=quiet)
    for name in ("schemes.csv", "crossplay.csv", "census.csv"):
        assert (out / name).read_bytes() == (tiny / name).read_bytes(), name


def test_the_psro_mixtures_of_an_earlier_iteration_are_those_solved_then():
    from hydrotheory.learning.psro import PsroPlan, psro_iterations
    seen = {}
    state = psro_iterations(SHORT, PsroPlan(iterations=3, episodes=2, eval_episodes=2, seed=4),
                            on_iteration=lambda i, st: seen.__setitem__(i, st.mixtures()))
    for i, (p, e) in seen.items():
        q, f = state.mixtures(i)
        assert [m.name for m in q.policies] == [m.name for m in p.policies] and len(q.policies) == i + 1
        np.testing.assert_array_equal(q.weights, p.weights)
        np.testing.assert_array_equal(f.weights, e.weights)
        for a, b in zip(q.policies + f.policies, p.policies + e.policies):
            np.testing.assert_array_equal(a.xi, b.xi)
    with pytest.raises(Exception, match=r"iteration must lie in \[0, 3\]"):
        state.mixtures(4)


@pytest.mark.slow
def test_kill_9_during_training_then_rerun_gives_the_same_bytes(tmp_path, monkeypatch):
    args = ["--size", "smoke", "--schemes", "alternating", "--budget", "6000", "--seeds", "1",
            "--final-br-episodes", "4", "--set", "game.Tmax_over_T0=2"]
    ref, hit = tmp_path / "ref", tmp_path / "hit"
    assert main(["--out", str(ref), *args]) == 0
    cmd = [sys.executable, "-m", "hydrotheory.learning.comparison", "--out", str(hit), *args]
    killed = kill_after_checkpoint(cmd, hit / ".work" / "alternating-seed0" / "run" / "checkpoint.npz",
                                   lambda z: True, deadline_s=120)
    assert killed, "the comparison finished or never checkpointed before it could be killed"
    assert not (hit / "units" / "alternating-seed0.npz").exists()
    resumed = []
    real = alternating_scheme.train_run

    def spy(*a, **k):
        d = real(*a, **k)
        resumed.append(len(json.loads((d / "manifest.json").read_text())["resumed"]))
        return d

    monkeypatch.setattr(alternating_scheme, "train_run", spy)
    assert main(["--out", str(hit), *args]) == 0
    assert resumed == [1]                       # continued from the killed run's checkpoint
    table = pd.read_csv(hit / "schemes.csv")
    assert table.set_index("checkpoint").br_episodes.to_dict() == {0: 3, 1: 3, 2: 4}   # the goal's budget last
    for name in ("schemes.csv", "crossplay.csv", "census.csv", "summary.json"):
        assert (hit / name).read_bytes() == (ref / name).read_bytes(), name


def test_the_status_counts_the_training_games_of_a_psro_unit(tmp_path, monkeypatch):
    real, calls = comparison.duality_gap, []

    def failing(*a, **k):
        calls.append(k["seed"])
        if len(calls) == 6:             # uniform, 2 x 2 alternating, then psro-seed0's first gap fails
            raise RuntimeError("killed")
        return real(*a, **k)

    monkeypatch.setattr(comparison, "duality_gap", failing)
    with pytest.raises(RuntimeError, match="killed"):
        run_comparison(SHORT, TINY, tmp_path, log=quiet)
    rows = {r["unit"]: r for r in comparison.progress_rows(SHORT, TINY, tmp_path)}
    assert [r["state"] for r in rows.values()][:4] == ["done"] * 3 + ["in progress"]
    # 2 PSRO iterations of two responses of budget / 4 = 3 games each
    assert (rows["psro-seed0"]["training_games"], rows["psro-seed0"]["gaps"]) == (12, 0)
