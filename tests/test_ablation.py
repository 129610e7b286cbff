"""The feature ablation of Appendix B: the labelling tasks, the packaged specs, the verdicts on the
paper's three claims, the figure and its wiring into the studies and ``make figures``."""
import json
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
from matplotlib.container import BarContainer

from hydrotheory.agents.policies import random_policy
from hydrotheory.analysis.strategies import MIRRORING, SWITCHING, TAILGATING, episode_strategies
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.params import FEATURE_SETS, Params
from hydrotheory.core.seeding import child_seed
from hydrotheory.figures.ablation import CATEGORIES, LEARNED, RANDOM, ablation_figure, ablation_summary, set_order
from hydrotheory.learning.training import train_learner
from hydrotheory.reproduce import render
from hydrotheory.reproduce.pipeline import PAPER, Context
from hydrotheory.reproduce.studies import KINDS, figure_groups, study_figure, study_kind, study_readme
from hydrotheory.reproduce.study_tables import ABLATION_SETS, ablation_verdicts, study_tables
from hydrotheory.sim import kinematic
from hydrotheory.sim.game import play_episode
from hydrotheory.sweep.spec import expand, load_spec, parse_spec
from hydrotheory.sweep.tasks import (TASKS, check_task_args, labelled_performance, learned_pursuer_labels,
                                     learned_pursuer_phase1, random_pursuer_labels, random_pursuer_phase)

#: Unequal speeds (the paper's) and unequal dipoles, short games.
PARAMS = Params().with_overrides(["evader.D=0.02", "game.Tmax_over_T0=8"])


# -- the tasks' census equals one taken independently from the stored trajectories ---------------
def _independent_shares(params, pursuer, episodes, seed):
    """Each game once: a switch (or both relations) first, then mirroring, then tailgating."""
    cats, captured = [], []
    for k in range(episodes):
        res = play_episode(params, pursuer, random_policy(), seed=seed, episode=k, trajectory=True)
        labels = episode_strategies(res.trajectory, params)
        both = MIRRORING in labels and TAILGATING in labels
        cats.append("switch" if SWITCHING in labels or both else
                    "mirroring" if MIRRORING in labels else "tailgating" if TAILGATING in labels else "other")
        captured.append(res.captured)
    cats, captured = np.array(cats), np.array(captured)
    out = {"games_with_capture": int(captured.sum())}
    for c in CATEGORIES:
        out[f"{c}_of_captures"] = float(np.mean(cats[captured] == c)) if captured.any() else math.nan
        out[f"{c}_of_games"] = float(np.mean(cats == c))
    return out


def _assert_same(out, expected):
    for name, value in expected.items():
        assert out[name] == pytest.approx(value, nan_ok=True), name


@pytest.mark.slow
def test_the_census_of_a_switching_pursuer_is_that_of_its_trajectories():
    """A controller that tailgates for 250 decisions, then mirrors: early captures are tailgating
    only, later games switch, some games end uncaptured."""
    gammas = np.r_[np.full(250, kinematic.strategy_gamma("tailgating")), np.full(600, kinematic.strategy_gamma("mirroring"))]
    pursuer = kinematic.controller(gammas)
    out = labelled_performance(PARAMS, pursuer, random_policy(), 12, seed=4)
    expected = _independent_shares(PARAMS, pursuer, 12, seed=4)
    assert 0 < expected["games_with_capture"] < 12                              # the two shares differ
    assert 0 < expected["tailgating_of_captures"] < 1 and 0 < expected["switch_of_captures"] < 1
    assert expected["switch_of_captures"] != expected["switch_of_games"]
    _assert_same(out, expected)


@pytest.mark.slow
def test_the_learned_census_plays_the_games_of_the_phase1_task():
    seed = 9
    out = learned_pursuer_labels(PARAMS, seed, episodes=30, eval_episodes=10, last=10)
    plain = learned_pursuer_phase1(PARAMS, seed, episodes=30, eval_episodes=10, last=10)
    assert {k: out[k] for k in plain} == plain and list(out)[:len(plain) - 2] == list(plain)[:-2]
    learned = train_learner(PARAMS, "pursuer", random_policy(), 30, seed=seed, key=(0,))
    _assert_same(out, _independent_shares(PARAMS, learned.policy, 10, child_seed(seed, 1)))


def test_the_random_census_plays_the_games_of_the_random_task():
    out = random_pursuer_labels(PARAMS, 3, episodes=12)
    plain = random_pursuer_phase(PARAMS, 3, episodes=12)
    assert {k: out[k] for k in plain} == plain
    _assert_same(out, _independent_shares(PARAMS, random_policy(), 12, 3))


# -- bad input: one line naming the field and its allowed range ------------------------------------
@pytest.mark.parametrize("task, given, needle", [
    ("learned_pursuer_labels", {"eval_episodes": 0}, "eval_episodes must be an integer in [1, 10000000]"),
    ("learned_pursuer_labels", {"episodes": 2.5}, "episodes must be an integer in [1, 10000000]"),
    ("random_pursuer_labels", {"episodes": True}, "episodes must be an integer"),
    ("random_pursuer_labels", {"N_p": 4}, "unknown argument 'N_p'; allowed: episodes"),
])
def test_bad_task_arguments_are_refused_in_one_line(task, given, needle):
    with pytest.raises(HydrotheoryError) as err:
        check_task_args(task, given, f"[args.{task}]")
    assert needle in str(err.value) and "\n" not in str(err.value)


def test_teams_and_unknown_feature_sets_are_refused_in_one_line():
    team = PARAMS.with_overrides(["game.n_pursuers=2"])
    with pytest.raises(HydrotheoryError, match=r"game.n_pursuers = 2.*allowed: 1") as err:
        random_pursuer_labels(team, 0, episodes=1)
    assert "\n" not in str(err.value)
    text = load_spec("ablation_small").source.replace('"no_memory"', '"no_such_set"')
    with pytest.raises(HydrotheoryError, match="features.set must be one of") as err:
        parse_spec(text)
    assert "\n" not in str(err.value)


# -- the packaged specs ---------------------------------------------------------------------------
def _cells(name):
    tasks = expand(load_spec(name))
    return tasks, {(t.task, t.params.features.set) for t in tasks}


@pytest.mark.parametrize("name", ["ablation", "ablation_small"])
def test_the_specs_vary_the_feature_sets_of_the_claims(name):
    spec = load_spec(name)
    tasks, cells = _cells(name)
    sets = {s for _, s in cells}
    assert set(ABLATION_SETS) <= sets <= set(FEATURE_SETS)
    assert cells == {(task, s) for task in (LEARNED, RANDOM) for s in sets}
    assert len(tasks) == len(cells) * spec.replicates
    assert {t.params.with_overrides(["features.set=table1"]).digest() for t in tasks} == {Params().digest()}
    assert "python -m hydrotheory.reproduce.studies ablation --out paper_figures/studies/ablation" in spec.source


def test_the_full_spec_is_paper_sized():
    spec = load_spec("ablation")
    assert spec.replicates >= 5
    assert spec.args[LEARNED]["episodes"] == 5000 and spec.args[LEARNED]["eval_episodes"] == 1000
    assert spec.args[RANDOM]["episodes"] >= 1000


def test_the_small_spec_stays_small():
    """make figures budget for this study: about 90 s on 2 cores (measured in the generated README)."""
    spec = load_spec("ablation_small")
    tasks, _ = _cells("ablation_small")
    assert spec.replicates == 1 and len(tasks) <= 8
    assert spec.args[LEARNED]["episodes"] + spec.args[LEARNED]["eval_episodes"] <= 1200
    assert spec.args[RANDOM]["episodes"] <= 100


# -- verdicts on synthetic results ------------------------------------------------------------------
def _table(shares: dict, random_share=0.03, seeds=3, mirroring_part=0.5):
    """Learned rows per set with the given share of captures by mirroring or tailgating (split
    ``mirroring_part`` : rest, no switches), random rows in every set with ``random_share`` of their
    games so labelled but a third of that of their captures; a small spread between seeds."""
    rows = []
    for s, share in shares.items():
        for r in range(seeds):
            wobble = 0.01 * (r - (seeds - 1) / 2)
            for task, p, part in ((LEARNED, share, mirroring_part), (RANDOM, random_share, 0.5)):
                p = max(p + wobble, 0.0)
                of_games = {"mirroring": p * part, "tailgating": p * (1 - part), "switch": 0.0}
                scale = 1 / 0.9 if task == LEARNED else 1 / 3
                rows.append({"task": task, "replicate": r, "features.set": s, "episodes": 1000,
                             "T_over_Tmax": 0.2 if task == LEARNED else 0.8, "T_over_Tmax_sem": 0.01,
                             "capture_fraction": 0.9 if task == LEARNED else 0.3,
                             "games_with_capture": 900 if task == LEARNED else 300,
                             **{f"{k}_of_games": v * (0.9 if task == LEARNED else 1) for k, v in of_games.items()},
                             **{f"{k}_of_captures": v * (1 if task == LEARNED else scale)
                                for k, v in of_games.items()}})
    return pd.DataFrame(rows)


def _status(table, larger=None):
    return [v.status for v in ablation_verdicts(table, larger)]


def test_the_claims_hold_where_the_numbers_say_so(monkeypatch):
    monkeypatch.setitem(FEATURE_SETS, "bigger", tuple(range(1, 20)))     # a set larger than Table I
    table = _table({"table1": 0.6, "no_memory": 0.5, "no_strain_harmonics": 0.04, "bigger": 0.55})
    # 0.04 +- 0.006 is within 2 s.e. of the random pursuer's games (0.03), not of its captures (0.01)
    verdicts = ablation_verdicts(table)
    assert [v.status for v in verdicts] == ["holds", "holds", "holds"]
    assert "`no_memory` 0.500 +- 0.006" in verdicts[0].text and "false-positive level 0.030 +- 0.002" in verdicts[0].text
    assert "`bigger` mirroring and tailgating" in verdicts[2].text


def test_the_claims_fail_where_the_numbers_say_so():
    lost = _table({"table1": 0.6, "no_memory": 0.04, "no_strain_harmonics": 0.5, "bigger": 0.6},
                  mirroring_part=1.0)
    assert _status(lost, larger=["bigger"]) == ["does not hold", "does not hold", "holds"]
    other = pd.concat([_table({"table1": 0.6, "no_memory": 0.5, "no_strain_harmonics": 0.03}, mirroring_part=1.0),
                       _table({"bigger": 0.6}, mirroring_part=0.0)], ignore_index=True)
    assert _status(other, larger=["bigger"]) == ["holds", "holds", "does not hold"]   # tailgating instead


def test_claims_without_their_evidence_are_not_tested():
    flat = _table({"table1": 0.03, "no_memory": 0.03, "no_strain_harmonics": 0.03, "bigger": 0.5})
    assert _status(flat, larger=["bigger"]) == ["does not hold", "not tested", "not tested"]
    no_larger = _table({"table1": 0.6, "no_memory": 0.5, "no_strain_harmonics": 0.03})
    assert ablation_verdicts(no_larger)[2].status == "not tested"
    assert "add one" in ablation_verdicts(no_larger)[2].text
    no_random = no_larger[no_larger["task"] == LEARNED]
    assert _status(no_random) == ["not tested"] * 3


def test_one_seed_takes_its_errors_from_its_games():
    s = ablation_summary(_table({"table1": 0.5}, seeds=1)).set_index(["task", "set", "quantity"])
    cell = s.loc[(LEARNED, "table1", "pursuit_of_captures")]
    assert cell["sem"] == pytest.approx(math.sqrt(0.5 * 0.5 / 900)) and cell["sem_over"] == "games"
    three = ablation_summary(_table({"table1": 0.5})).set_index(["task", "set", "quantity"])
    assert three.loc[(LEARNED, "table1", "pursuit_of_captures"), "sem"] == pytest.approx(0.01 / math.sqrt(3))


def test_the_readme_table_has_every_set_and_the_three_verdicts():
    lines = study_tables("ablation", _table({"no_strain_harmonics": 0.04, "table1": 0.6, "no_memory": 0.5}))
    assert "| quantity | `table1` | `no_memory` | `no_strain_harmonics` | random pursuer |" in lines
    assert "| captures by mirroring or tailgating | 0.600 +- 0.006 | 0.500 +- 0.006 | 0.040 +- 0.006 | " \
           "0.010 +- 0.001 |" in lines
    assert "| games with mirroring or tailgating | 0.540 +- 0.005 | 0.450 +- 0.005 | 0.036 +- 0.005 | " \
           "0.030 +- 0.003 |" in lines
    assert sum(line.startswith("- (") for line in lines) == 3
    assert any("standard error over 3 seeds" in line for line in lines)


# -- the figure and its wiring ----------------------------------------------------------------------
def test_the_figure_draws_both_panels():
    table = _table({"no_memory": 0.5, "table1": 0.6, "no_strain_harmonics": 0.04}, seeds=2)
    fig = ablation_figure(table)
    time_ax, share_ax = fig.axes
    assert [ax.get_gid() for ax in fig.axes] == ["panel:time", "panel:strategies"]
    assert [t.get_text() for t in share_ax.get_xticklabels()] == ["table1", "no memory", "no strain\nharmonics"]
    bars = [c for c in share_ax.containers if isinstance(c, BarContainer)]
    assert [len(b) for b in bars] == [3] * len(CATEGORIES)
    assert [p.get_height() for p in bars[0]] == pytest.approx([0.3, 0.25, 0.02])     # mirroring, sets in order
    dashed = [line for line in share_ax.lines if line.get_linestyle() == "--"]
    assert len(dashed) == 1 and dashed[0].get_ydata()[0] == pytest.approx(0.03)   # of games
    alone = study_figure({"ablation_small": table[table["task"] == LEARNED]})
    assert not [line for line in alone.axes[1].lines if line.get_linestyle() == "--"]
    with pytest.raises(ValueError, match="needs rows"):
        ablation_figure(table[table["task"] == RANDOM])


def test_the_study_is_registered_for_make_figures():
    assert "ablation" in KINDS and study_kind("ablation_small") == "ablation"
    assert "ablation_small" in PAPER.studies
    assert figure_groups(["ablation_small"]) == [("supplementary_ablation_small", ["ablation_small"])]
    assert "supplementary_ablation_small" in [g[0] for g in render.GALLERY]
    assert set_order(["zzz", "no_strain_harmonics", "table1"]) == ["table1", "no_strain_harmonics", "zzz"]
    assert {"learned_pursuer_labels", "random_pursuer_labels"} <= set(TASKS)


def _context(tmp_path, table):
    folder = tmp_path / "data" / "ablation_small"
    (folder / "tasks").mkdir(parents=True)
    table.to_parquet(folder / "results.parquet")
    (folder / "tasks" / "a.json").write_text(json.dumps({"elapsed_s": 12.5}))
    out = tmp_path / "out"
    out.mkdir()
    ctx = Context(Params(), PAPER, tmp_path / "data", out, "test", log=lambda *a: None)
    ctx.plan = type(PAPER)(studies=("ablation_small",))
    ctx.work["supplementary"] = SimpleNamespace(path=tmp_path / "data", reused=True, wall_s=1.0)
    return ctx


@pytest.mark.slow
def test_make_figures_draws_and_tabulates_the_study(tmp_path):
    ctx = _context(tmp_path, _table({"table1": 0.6, "no_memory": 0.5, "no_strain_harmonics": 0.04}, seeds=1))
    render.render_supplementary(ctx)
    assert (ctx.out_dir / "supplementary_ablation_small.png").is_file()
    text = "\n".join(render._studies_section(ctx))
    assert "### ablation_small" in text and "Summed task time 12 s" in text
    assert "python -m hydrotheory.reproduce.studies ablation --out paper_figures/studies/ablation" in text
    assert text.count("- (") == 3


def test_the_full_size_readme_carries_the_verdicts():
    spec = load_spec("ablation")
    manifest = {"command": "python -m hydrotheory.reproduce.studies ablation --out X", "size": "s", "tasks": 30,
                "workers": 2, "wall_s": 10.0, "task_seconds": 20.0, "cpu_s": 30.0,
                "git": {"commit": "abc", "dirty": False}}
    text = study_readme(spec, _table({"table1": 0.6, "no_memory": 0.5, "no_strain_harmonics": 0.04}), manifest)
    assert text.startswith("# Study `ablation`") and "![ablation](ablation.png)" in text
    assert "(1) Mirroring and tailgating survive" in text and "**holds here**" in text
