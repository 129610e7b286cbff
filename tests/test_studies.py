"""The team and arena studies: who is caught first, the errors of every cell, the tables, the
figures' grouping, the full-size command's refusals, and the packaged specs' sizes."""
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from hydrotheory.agents.policies import pure_pursuit_policy, random_policy
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.params import Params
from hydrotheory.figures.collective import cell_summary, collective_figure
from hydrotheory.reproduce.pipeline import PAPER, plan_with
from hydrotheory.reproduce.studies import figure_groups, main, study_kind
from hydrotheory.reproduce.study_tables import flow_verdicts, study_tables
from hydrotheory.sim.game import episode_rng, play_episode, team_start
from hydrotheory.sweep.spec import expand, load_spec
from hydrotheory.sweep.tasks import _singled_out, team_performance


def test_the_evader_ahead_and_the_isolated_one():
    # pursuer at the origin facing -x; evader 1 straight ahead; evaders 1 and 2 close together
    start = np.array([[0.0, 0.0, math.pi], [1.0, 0.2, 0.0], [-1.0, 0.0, 0.0], [-0.8, 0.5, 0.0]])
    assert _singled_out(start, 1) == (1, 0)
    start[0, 2] = 0.0                                   # facing +x: evader 0 is ahead
    assert _singled_out(start, 1) == (0, 0)
    assert _singled_out(start[:3], 1) == (0, -1)        # two evaders: neither is more isolated


def _ahead_and_isolated(start):
    """Independent of the task code: unit vectors and a loop over the pairs."""
    p, evaders = start[0], start[1:]
    heading = np.array([math.cos(p[2]), math.sin(p[2])])
    facing = [heading @ ((e[:2] - p[:2]) / np.linalg.norm(e[:2] - p[:2])) for e in evaders]
    nearest = [min(np.linalg.norm(e[:2] - f[:2]) for j, f in enumerate(evaders) if j != i)
               for i, e in enumerate(evaders)]
    return int(np.argmax(facing)), int(np.argmax(nearest))


def test_first_caught_shares_are_those_of_the_games():
    p = Params().with_overrides(["game.n_evaders=3", "game.Tmax_over_T0=6"])
    n, seed = 10, 5
    out = team_performance(p, pure_pursuit_policy(400), random_policy(), n, seed=seed)
    first, ahead, isolated, times = [], [], [], []
    for k in range(n):
        res = play_episode(p, pure_pursuit_policy(400), random_policy(), seed=seed, episode=k)
        caught = res.capture_k[1:]
        times.append(caught[caught > 0].min() if (caught > 0).any() else p.max_decisions)
        if (caught > 0).any():
            first.append(int(np.argmin(np.where(caught > 0, caught, np.iinfo(np.int64).max))))
            a, i = _ahead_and_isolated(team_start(p, 1, 3, episode_rng(seed, k)))
            ahead.append(a)
            isolated.append(i)
    assert len(first) >= 3 and out["games_with_capture"] == len(first)
    assert out["first_caught_ahead"] == pytest.approx(np.mean(np.array(first) == np.array(ahead)))
    assert out["first_caught_isolated"] == pytest.approx(np.mean(np.array(first) == np.array(isolated)))
    x = np.array(times) / p.max_decisions
    assert out["first_capture_over_Tmax_sem"] == pytest.approx(x.std(ddof=1) / math.sqrt(n))


def test_one_against_one_reports_its_capture_as_the_first():
    p = Params().with_overrides(["game.Tmax_over_T0=3"])
    out = team_performance(p, pure_pursuit_policy(400), random_policy(), 4, seed=2)
    x = [play_episode(p, pure_pursuit_policy(400), random_policy(), seed=2, episode=k).T_over_Tmax for k in range(4)]
    assert out["first_capture_over_Tmax"] == pytest.approx(np.mean(x)) and "first_caught_ahead" not in out


def test_errors_are_over_seeds_or_over_one_seeds_games():
    table = pd.DataFrame({"task": ["a", "a", "b"], "replicate": [0, 1, 0], "T_over_Tmax": [0.2, 0.4, 0.7],
                          "T_over_Tmax_sem": [0.01, 0.02, 0.05], "capture_fraction": [0.5, 0.5, 0.25],
                          "episodes": [10, 10, 12]})
    frame = table[["task"]]
    s = cell_summary(frame, ["task"], table, "T_over_Tmax").set_index("task")
    assert s.loc["a", "mean"] == pytest.approx(0.3) and s.loc["a", "sem"] == pytest.approx(0.1)
    assert s.loc["a", "sem_over"] == "seeds" and s.loc["b", "sem_over"] == "games"
    assert s.loc["b", "sem"] == pytest.approx(0.05)
    c = cell_summary(frame, ["task"], table, "capture_fraction").set_index("task")
    assert c.loc["b", "sem"] == pytest.approx(math.sqrt(0.25 * 0.75 / 12)) and c.loc["a", "sem"] == pytest.approx(0.0)
    with pytest.raises(ValueError, match="missing"):
        cell_summary(frame, ["task"], table.drop(columns="replicate"), "T_over_Tmax")


def _team_table(axis):
    rows = [{"task": task, "replicate": r, axis: n, "pursuer.D": D, "T_over_Tmax": 0.1 * n + 0.2 * r + D,
             "capture_fraction": 0.5} for task in ("random_pursuer_phase", "learned_pursuer_phase1")
            for n in (1, 3) for D in (0.03, 0.0) for r in (0, 1)]
    return pd.DataFrame(rows)


def test_tables_give_every_cell_its_mean_and_error():
    lines = study_tables("collective", _team_table("game.n_pursuers"))
    assert "| pursuer | 1 pursuer | 3 pursuers |" in lines
    # the two seeds differ by 0.2: mean 0.1 n + 0.1 + D, s.e. std / sqrt(2) = 0.2 / sqrt(2) / sqrt(2) = 0.1
    assert "| learned (phase 1), flows | 0.230 +- 0.100 | 0.430 +- 0.100 |" in lines
    assert "| random, D = 0 | 0.200 +- 0.100 | 0.400 +- 0.100 |" in lines
    assert any("standard error over 2 seeds" in line for line in lines)
    escape = _team_table("game.n_evaders").assign(first_caught_ahead=lambda t: np.where(t["game.n_evaders"] > 1,
                                                                                         0.5 + 0.1 * t["replicate"],
                                                                                         np.nan))
    shares = study_tables("group_escape", escape)
    title = next(line for line in shares if "most nearly ahead" in line)
    assert "over 2 seeds:" in title                      # the undefined one-evader cells do not count
    assert "| random, flows | - | 0.550 +- 0.050 |" in shares
    rows = [{"task": "pure_pursuit_phase", "replicate": 0, "arena.radius": r, "game.wall": w, "T_over_Tmax": 0.5,
             "T_over_Tmax_sem": 0.05, "capture_fraction": 0.5, "episodes": 4}
            for r, w in ((5.0, "none"), (0.0, "plane"), (1.5, "none"), (0.0, "none"))]
    arena = study_tables("arena", pd.DataFrame(rows))
    assert "| pursuer | R_a = 1.5 R0 | R_a = 5 R0 | unbounded | plane wall |" in arena
    assert "| pure pursuit N_p = 400 | " + " | ".join(["0.500 +- 0.050"] * 4) + " |" in arena
    assert "| pure pursuit N_p = 400 | " + " | ".join(["0.500 +- 0.250"] * 4) + " |" in arena
    with pytest.raises(ValueError, match="kind"):
        study_tables("nonsense", pd.DataFrame(rows))


def test_the_team_studies_share_one_figure():
    groups = figure_groups(["noise_small", "group_escape_small", "arena_small", "collective_small"])
    assert groups == [("supplementary_noise_small", ["noise_small"]),
                      ("supplementary_group_escape_small", ["group_escape_small", "collective_small"]),
                      ("supplementary_arena_small", ["arena_small"])]
    assert [g[0] for g in figure_groups(["collective", "collective_small"])] == \
        ["supplementary_collective", "supplementary_collective_small"]
    pack = collective_figure(_team_table("game.n_pursuers"), None)
    assert [ax.get_gid() for ax in pack.axes] == ["panel:pack"] and len(pack.axes[0].lines) > 0
    both = collective_figure(_team_table("game.n_pursuers"), _team_table("game.n_evaders"))
    assert [ax.get_gid() for ax in both.axes] == ["panel:pack", "panel:escape"]
    with pytest.raises(ValueError, match="needs"):
        collective_figure(None, None)
    with pytest.raises(ValueError, match="no known kind"):
        study_kind("tiny")


@pytest.mark.parametrize("argv, needle", [(["nonsense"], "unknown study"), (["arena", "--workers", "0"], "--workers")])
def test_the_full_size_command_refuses_bad_input_in_one_line(tmp_path, capsys, argv, needle):
    out = tmp_path / "o"
    assert main([*argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert needle in err and "\n" not in err and not out.exists()


def test_a_bad_arena_game_radius_is_refused():
    with pytest.raises(HydrotheoryError, match="arena_game_radius"):
        plan_with(PAPER, arena_game_radius=1.0)          # the start would not fit inside
    with pytest.raises(HydrotheoryError, match="arena_game_radius"):
        plan_with(PAPER, arena_game_radius="3")


def _one_against_one(name):
    return {t.key for t in expand(load_spec(name)) if t.params.game.n_pursuers == t.params.game.n_evaders == 1}


@pytest.mark.parametrize("size", ["", "_small"])
def test_the_team_studies_share_their_one_against_one_games(size):
    pack, escape = _one_against_one(f"collective{size}"), _one_against_one(f"group_escape{size}")
    assert pack == escape and len(pack) == 3 * 2 * load_spec(f"collective{size}").replicates


def test_the_packaged_team_and_arena_studies_vary_what_they_claim():
    full = {t.params.game.n_pursuers for t in expand(load_spec("collective"))}
    assert full == {1, 2, 3, 4}
    assert {t.params.game.n_evaders for t in expand(load_spec("group_escape"))} == {1, 2, 3}
    for name in ("collective", "group_escape", "arena"):
        spec = load_spec(name)
        assert spec.replicates == 3 and set(spec.tasks) == {"random_pursuer_phase", "pure_pursuit_phase",
                                                           "learned_pursuer_phase1"}
        assert f"python -m hydrotheory.reproduce.studies {name} --out paper_figures/studies/{name}" in spec.source
    D = {(t.params.pursuer.D, t.params.evader.D) for t in expand(load_spec("collective_small"))}
    assert D == {(0.03, 0.03), (0.0, 0.0)}


def test_the_small_studies_stay_small():
    """make figures budget: about 2 minutes on 2 cores for the three together (the arena's rim-locked
    games are the dear ones, hence the arena's few games)."""
    tasks = {(t.key, t.seed): t for s in ("collective_small", "group_escape_small", "arena_small")
             for t in expand(load_spec(s))}.values()
    games = {t.key: t.args["episodes"] + t.args.get("eval_episodes", 0) for t in tasks}
    arena = [t for t in tasks if t.params.arena.enabled]
    assert len(tasks) <= 50 and max(games.values()) <= 120
    assert all(games[t.key] <= 60 for t in arena)


@pytest.mark.parametrize("name", ["collective", "group_escape", "arena", "ablation"])
def test_the_committed_full_studies_were_run_from_the_packaged_spec(name):
    """paper_figures/studies/NAME is what the packaged spec makes: same tasks, keys carrying every
    parameter and argument, so a spec changed without rerunning the study fails here."""
    out = Path(__file__).resolve().parents[1] / "paper_figures" / "studies" / name
    packaged = {t.key for t in expand(load_spec(name))}
    assert {t.key for t in expand(load_spec(out / "spec.toml"))} == packaged
    assert {p.stem for p in (out / "tasks").glob("*.json")} == packaged


def _team_results(name):
    return pd.read_parquet(Path(__file__).resolve().parents[1] / "paper_figures" / "studies" / name / "results.parquet")


def _verdicts(kind, table):
    return [line for line in flow_verdicts(kind, table, ["pure_pursuit_phase"]) if line.startswith("- ")]


def test_the_flow_verdicts_follow_the_ratios_of_team_to_one_on_one():
    """A pack whose flows halve every team time against D = 0 is helped; the same numbers with and
    without flows show no effect; a group whose first capture comes later with flows is shielded."""
    pack = _team_results("collective")
    team, flows = pack["game.n_pursuers"] > 1, pack["pursuer.D"] != 0
    same = pack.copy()
    same.loc[flows, "T_over_Tmax"] = same.loc[~flows, "T_over_Tmax"].to_numpy()
    assert all("no measurable effect" in line for line in _verdicts("collective", same))
    helped = same.copy()
    helped.loc[flows & team, "T_over_Tmax"] *= 0.5
    lines = _verdicts("collective", helped)
    assert len(lines) == 3 and all("the flows help the pack" in line for line in lines)
    escape = _team_results("group_escape")
    flows, team = escape["pursuer.D"] != 0, escape["game.n_evaders"] > 1
    shielded = escape.copy()
    shielded.loc[~flows, "first_capture_over_Tmax"] = shielded.loc[flows, "first_capture_over_Tmax"].to_numpy()
    shielded.loc[flows & team, "first_capture_over_Tmax"] *= 2.0
    lines = _verdicts("group_escape", shielded)
    assert len(lines) == 2 and all("the flows help the group" in line for line in lines)
