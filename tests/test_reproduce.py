"""``reproduce`` on a tiny plan: every file, a manifest that tells the truth, reuse, and recompute on change."""
from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import pair_rows
from hydrotheory.agents.policies import pure_pursuit_policy, random_policy
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.sim.game import play_episode
from hydrotheory.sweep.spec import expand, load_spec
from hydrotheory.reproduce.pipeline import PAPER, Plan, plan_with, reproduce
from hydrotheory.reproduce.cache import cached, work_key

#: Whole pipelines, real processes and interruptions: the slow tier (make test-all).
pytestmark = pytest.mark.slow

TINY_STUDY = """
name = "noise_small"   # a tiny spec under the packaged study's name (the figure knows it)
root_seed = 7
replicates = 1
tasks = ["pure_pursuit_phase"]
[grid]
"game.D_r" = [0.0, 1.0]
[args.pure_pursuit_phase]
episodes = 4
N_p = 400
"""

#: Tiny team and arena studies under the packaged names (their kinds pick the figures and tables).
TEAM_STUDY = """
name = "{name}"
root_seed = 11
replicates = 1
tasks = ["random_pursuer_phase", "pure_pursuit_phase", "learned_pursuer_phase1"]
[base]
game = {{ Tmax_over_T0 = 2.0 }}
[grid]
"game.{axis}" = [1, 2]
[[linked]]
"pursuer.D" = [0.03, 0.0]
"evader.D" = [0.03, 0.0]
[args.random_pursuer_phase]
episodes = 4
[args.pure_pursuit_phase]
episodes = 4
[args.learned_pursuer_phase1]
episodes = 2
eval_episodes = 3
last = 2
"""
ARENA_STUDY = """
name = "arena_small"
root_seed = 12
replicates = 2
tasks = ["pure_pursuit_phase", "learned_pursuer_phase1"]
[base]
game = { Tmax_over_T0 = 1.0 }
[[linked]]
"arena.radius" = [3.0, 0.0, 0.0]
"game.wall" = ["none", "none", "plane"]
[args.pure_pursuit_phase]
episodes = 3
[args.learned_pursuer_phase1]
episodes = 2
eval_episodes = 2
last = 2
"""

FIGURES = ("fig1_model", "fig5_angles", "fig4_pure_pursuit", "fig2a_coevolution", "fig2_strategies",
           "fig3_switching", "reduced_model", "first_passage", "exploitability", "supplementary_noise_small",
           "supplementary_collective_small", "supplementary_arena_small", "census", "crossplay")
TABLES = ("table1.md", "table1.tex", "equation_audit.md", "README.md")


def tiny_specs(tmp_path):
    texts = {"tiny_noise": TINY_STUDY, "tiny_pack": TEAM_STUDY.format(name="collective_small", axis="n_pursuers"),
             "tiny_escape": TEAM_STUDY.format(name="group_escape_small", axis="n_evaders"),
             "tiny_arena": ARENA_STUDY}
    for stem, text in texts.items():
        (tmp_path / f"{stem}.toml").write_text(text)
    return tuple(str(tmp_path / f"{stem}.toml") for stem in texts)


def tiny_plan(tmp_path, **changes):
    plan = Plan(scan_np=(1, 400), scan_episodes=6, runs=2, phases=2, episodes_per_phase=12, switch_search=3,
                first_passage=5, exploit_episodes=5, exploit_eval=5, audit_equations=("(4)", "(C2)"),
                studies=tiny_specs(tmp_path), tournament_episodes=2, tournament_br_episodes=3,
                tournament_targets=(("pursuer", "tailgating"),), arena_game_radius=3.0, arena_game_episodes=2)
    return plan_with(plan, **changes)


def run(tmp_path, plan, out="out"):
    return reproduce(tmp_path / out, plan=plan, data_dir=tmp_path / "data", workers=1, progress=False,
                     log=lambda msg: None)


@pytest.fixture(scope="module")
def first(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("reproduce")
    plan = tiny_plan(tmp)
    ctx = run(tmp, plan)
    return tmp, plan, ctx, json.loads((tmp / "out" / "MANIFEST.json").read_text())


def test_every_file_is_written_or_its_absence_explained(first):
    tmp, _, ctx, manifest = first
    out = tmp / "out"
    for stem in FIGURES:
        drawn = (out / f"{stem}.pdf").exists() and (out / f"{stem}.png").exists()
        if not drawn:   # only Fig. 3 may lack data: no switch in so few games, and the manifest says so
            assert stem == "fig3_switching" and stem in manifest["skipped"], stem
    for name in TABLES:
        assert (out / name).stat().st_size > 0, name
    listed = set(manifest["files"])
    on_disk = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()} - {"MANIFEST.json"}
    assert listed == on_disk


def test_manifest_entries_carry_command_hash_seeds_data_and_time(first):
    tmp, plan, ctx, manifest = first
    assert manifest["param_hash"] == ctx.params.digest()
    assert manifest["plan"]["episodes_per_phase"] == plan.episodes_per_phase
    entry = manifest["files"]["fig4_pure_pursuit.pdf"]
    assert entry["command"] == "hydrotheory reproduce" and entry["param_hash"] == ctx.params.digest()
    assert entry["seeds"] == {"seed": plan.seed} and entry["wall_s"] >= 0
    assert any("scan-" in d for d in entry["data"]) and any("training-" in d for d in entry["data"])
    assert set(manifest["work"]) == {"audit", "scan", "training", "switching", "supplementary", "arena_game",
                                     "reduced", "exploit", "tournament"}
    assert not any(w["reused"] for w in manifest["work"].values())


def test_readme_reports_the_numbers_of_the_data(first):
    import pandas as pd

    tmp, _, ctx, _ = first
    text = (tmp / "out" / "README.md").read_text()
    # escaped: GitHub would read <T> as an HTML tag
    assert "meta-game value \\<T>/Tmax = **" in text and "| br:tailgating | evader | tailgating |" in text
    scan = pd.read_csv(ctx.work["scan"].path / "pure_pursuit_scan.csv")
    best = scan.loc[scan["mean_T_over_Tmax"].idxmin()]
    assert f"{best['mean_T_over_Tmax']:.3f}" in text and f"N_p = {int(best['N_p'])}" in text
    assert "~0.4 at N_p ~ 400" in text and "~0.19" in text
    assert "![Fig. 4 - randomized pure pursuit](fig4_pure_pursuit.png)" in text


def test_second_call_reuses_and_a_change_recomputes_only_what_depends_on_it(first):
    tmp, plan, ctx, _ = first
    again = run(tmp, plan, out="out2")
    assert all(w.reused for w in again.work.values()), {k: w.reused for k, w in again.work.items()}
    assert {k: w.path for k, w in again.work.items()} == {k: w.path for k, w in ctx.work.items()}
    # more scan games: the scan is recomputed, training (and what follows it) reused
    changed = run(tmp, plan_with(plan, scan_episodes=7), out="out3")
    assert not changed.work["scan"].reused and changed.work["scan"].path != ctx.work["scan"].path
    assert all(changed.work[k].reused for k in ("audit", "training", "switching", "reduced", "exploit",
                                                 "supplementary", "arena_game"))


def _section(text, heading):
    """The README lines under ``### heading`` up to the next heading."""
    lines = text.split(f"### {heading}\n", 1)[1].split("\n### ", 1)[0].split("## ", 1)[0]
    return lines.splitlines()


def _replayed(spec_path, task, replicate=0, **point):
    """(T/Tmax of each game, mean, s.e.) of one task, its games played again here from its seed."""
    t = next(t for t in expand(load_spec(spec_path))
             if t.task == task and t.point == point and t.replicate == replicate)
    pursuer = pure_pursuit_policy(400) if task == "pure_pursuit_phase" else random_policy()
    x = np.array([play_episode(t.params, pursuer, random_policy(), seed=t.seed, episode=k).T_over_Tmax
                  for k in range(t.args["episodes"])])
    return x, x.mean(), x.std(ddof=1) / np.sqrt(len(x))


def test_team_and_arena_studies_are_drawn_and_tabulated(first):
    tmp, plan, ctx, manifest = first
    text = (tmp / "out" / "README.md").read_text()
    assert "## Studies beyond the paper" in text
    # pack hunting, two pursuers with flows, the random pursuer: one seed, so the s.e. is over its games
    _, mean, sem = _replayed(plan.studies[1], "random_pursuer_phase", **{"game.n_pursuers": 2, "pursuer.D": 0.03,
                                                                          "evader.D": 0.03})
    pack = _section(text, "collective_small")
    assert "| pursuer | 1 pursuer | 2 pursuers |" in pack
    row = next(line for line in pack if line.startswith("| random, flows |"))
    assert row.split(" | ")[2].strip(" |") == f"{mean:.3f} +- {sem:.3f}"
    assert any(line.startswith("| learned (phase 1), D = 0 |") for line in pack)
    escape = _section(text, "group_escape_small")
    assert any("first capture / Tmax" in line for line in escape) and "| pursuer | 1 evader | 2 evaders |" in escape
    # the arena: two seeds, so the s.e. is over the seeds' means
    arena = _section(text, "arena_small")
    assert "| pursuer | R_a = 3 R0 | unbounded | plane wall |" in arena
    assert "python -m hydrotheory.reproduce.studies arena --out paper_figures/studies/arena" in "\n".join(arena)
    means = [_replayed(plan.studies[3], "pure_pursuit_phase", replicate=r, **{"arena.radius": 3.0,
                                                                              "game.wall": "none"})[1] for r in (0, 1)]
    row = next(line for line in arena if line.startswith("| pure pursuit N_p = 400 |"))
    assert row.split(" | ")[1] == f"{np.mean(means):.3f} +- {np.std(means, ddof=1) / np.sqrt(2):.3f}"
    entry = manifest["files"]["supplementary_arena_small.png"]
    assert any("arena_game-" in d for d in entry["data"]) and "panel (c)" in entry["note"]
    assert "![Beyond the paper - the circular arena](supplementary_arena_small.png)" in text


def test_a_different_parameter_recomputes_the_simulations(tmp_path, first):
    tmp, plan, ctx, _ = first
    from hydrotheory.core.params import Params

    faster = Params().with_overrides(["pursuer.v=0.12"])
    new = reproduce(tmp / "out4", faster, plan_with(plan, studies=(), runs=1), data_dir=tmp / "data", workers=1,
                    progress=False, log=lambda m: None)
    assert new.work["audit"].reused                       # symbolic: independent of the numbers
    assert not new.work["scan"].reused and not new.work["training"].reused
    manifest = json.loads((tmp / "out4" / "MANIFEST.json").read_text())
    assert manifest["param_hash"] == faster.digest() != ctx.params.digest()


def test_bad_input_fails_before_any_file(tmp_path):
    with pytest.raises(HydrotheoryError, match="studies"):
        reproduce(tmp_path / "o", plan=plan_with(PAPER, studies=("no_such_study",)), data_dir=tmp_path / "d",
                  progress=False, log=lambda m: None)
    with pytest.raises(HydrotheoryError, match="episodes_per_phase"):
        plan_with(PAPER, episodes_per_phase=0)
    with pytest.raises(HydrotheoryError, match="run2/phase01 is not a phase learner"):
        plan_with(PAPER, runs=2)                       # the paper plan targets every run's phase learners
    (tmp_path / "file").write_text("x")
    with pytest.raises(HydrotheoryError, match="--out"):
        reproduce(tmp_path / "file", plan=PAPER, data_dir=tmp_path / "d", progress=False, log=lambda m: None)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


def test_cache_never_mixes_specs(tmp_path):
    calls = []

    def compute(path, resume):
        calls.append(resume)
        (path / "value.txt").write_text(str(len(calls)))

    a = cached(tmp_path, "w", {"x": 1}, compute, log=lambda m: None)
    assert not a.reused and cached(tmp_path, "w", {"x": (1,)[0]}, compute, log=lambda m: None).reused
    # a folder whose marker holds another spec (edited, or a key collision) is wiped and recomputed
    marker = json.loads((a.path / "work.json").read_text())
    marker["spec"] = {"x": 2}
    (a.path / "work.json").write_text(json.dumps(marker))
    (a.path / "stale.txt").write_text("old")
    b = cached(tmp_path, "w", {"x": 1}, compute, log=lambda m: None)
    assert not b.reused and not (b.path / "stale.txt").exists()
    # interrupted (no marker): resumed only if the work is resumable
    (b.path / "work.json").unlink()
    cached(tmp_path, "w", {"x": 1}, compute, resumable=True, log=lambda m: None)
    assert calls[-1] is True
    assert work_key({"a": [1, 2]}) == work_key({"a": (1, 2)}) != work_key({"a": [2, 1]})


def test_npz_codec_round_trips_nested_frames_and_scalars(tmp_path):
    import numpy as np
    import pandas as pd

    from hydrotheory.core.io import atomic_savez
    from hydrotheory.reproduce.steps import _flatten, unflatten

    data = {"flow": pd.DataFrame({"t": [0.0, 0.1], "R_full": [1.0, 0.9]}), "T0": 10.0, "strategy": "mirroring",
            "v_p = v_e": {"full simulation, $D=0$": np.array([1.0, 0.5])}}
    atomic_savez(tmp_path / "d.npz", **_flatten(data))
    with np.load(tmp_path / "d.npz", allow_pickle=False) as z:
        back = unflatten(z)
    pd.testing.assert_frame_equal(back["flow"], data["flow"])
    assert back["T0"] == 10.0 and back["strategy"] == "mirroring"
    np.testing.assert_array_equal(back["v_p = v_e"]["full simulation, $D=0$"], [1.0, 0.5])


def test_learned_phase1_averages_the_last_episodes_of_phase_1_only():
    import pandas as pd

    from hydrotheory.reproduce.runs import learned_phase1

    rows = [{"run": r, "phase": ph, "episode": k, "T_over_Tmax": (0.9 if k < 6 else 0.2 + 0.1 * r) if ph == 1
             else 1.0} for r in (0, 1) for ph in (1, 2) for k in range(10)]
    mean, sem = learned_phase1(pd.DataFrame(rows), episodes_per_phase=10, last=4)
    assert mean == pytest.approx(0.25)             # runs at 0.2 and 0.3, phase 2 and early episodes excluded
    assert sem == pytest.approx(pd.Series([0.2] * 4 + [0.3] * 4).std(ddof=1) / 8 ** 0.5)


def test_switching_episode_prefers_a_captured_stored_switch_and_skips_non_switching_ones():
    import math

    import numpy as np

    from hydrotheory.core.params import Params
    from hydrotheory.analysis.switching import switching_episode
    from hydrotheory.learning.runs import RunData, Trajectory

    params = Params()
    n = 400
    k, zero = np.arange(n + 1), np.zeros(n + 1)
    x_e = np.linspace(1.0, 0.5, n + 1)
    path = (x_e, zero, zero)
    rows = pair_rows(k * params.tau, path, x_e, zero + 0.3, np.where(k < n // 2, math.pi - 0.3, -0.3),
                     (zero, zero))                                           # tailgating, then mirroring
    steady = pair_rows(k * params.tau, path, x_e, zero + 0.3, zero - 0.3, (zero, zero))   # mirroring throughout
    run = RunData(path=None, manifest={"plan": {"run": 0}}, episodes=None,
                  trajectories=[Trajectory(0, 1, 5, "pursuer", n, True, steady),
                                Trajectory(0, 1, 7, "pursuer", n, True, rows)])
    traj, label, info = switching_episode([run], params, search=0)
    assert traj is rows and "episode 7" in label
    assert info["found"] and info["switch_t_over_Tmax"] == pytest.approx(rows[info["switch_index"], 0] / params.Tmax)
    assert 0.3 < info["switch_index"] / n < 0.7
    run.trajectories.pop()
    traj, _, info = switching_episode([run], params, search=0)   # no policies stored: nothing fresh to play
    assert traj is None and not info["found"]
