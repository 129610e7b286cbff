"""Supplementary studies: the packaged specs vary what they claim to, and the figures show the seeds' statistics."""
import numpy as np
import pandas as pd
import pytest

from hydrotheory.figures.supplementary import SMALL_SPECS, STUDIES, study_summary, supplementary_figure
from hydrotheory.sweep.dask_sweep import results_table
from hydrotheory.sweep.spec import expand, load_spec, parse_spec
from hydrotheory.sweep.tasks import run_task

BOTH = {"pure_pursuit_phase", "learned_pursuer_phase1"}


@pytest.mark.parametrize("name", ["speed_ratio", "speed_ratio_small"])
def test_speed_ratio_keeps_the_curvature_radius(name):
    tasks = expand(load_spec(name))
    ratios = {t.params.pursuer.v / t.params.evader.v for t in tasks}
    assert len(ratios) >= 3 and min(ratios) == pytest.approx(1.0)
    for t in tasks:
        assert t.params.pursuer.v / t.params.pursuer.varpi == pytest.approx(t.params.evader.v / t.params.evader.varpi)


@pytest.mark.parametrize("name", ["dipole", "dipole_small"])
def test_dipole_study_includes_pullers_and_no_flow(name):
    tasks = expand(load_spec(name))
    D = {t.params.pursuer.D for t in tasks}
    assert all(t.params.pursuer.D == t.params.evader.D for t in tasks)
    assert min(D) < 0 < max(D) and 0.0 in D


@pytest.mark.parametrize("name", ["noise", "noise_small", "speed_ratio", "dipole", *SMALL_SPECS])
def test_every_study_has_both_pursuers_and_several_seeds(name):
    spec = load_spec(name)
    assert set(spec.tasks) == BOTH and spec.replicates >= 2
    if name.startswith("noise"):
        assert 0.0 in {t.params.game.D_r for t in expand(spec)}


def test_small_specs_stay_small():
    """make figures budget: ~2 minutes on 2 cores for the three together."""
    tasks = [t for s in SMALL_SPECS for t in expand(load_spec(s))]
    distinct = {(t.key, t.seed) for t in tasks}
    learned = [t for t in distinct if t[0].startswith("learned")]
    assert len(distinct) <= 45 and len(learned) <= 24
    assert all(t.args["episodes"] <= 1000 for t in tasks if t.task == "learned_pursuer_phase1")


def _fake_table(study, xs, seeds=3, rng=np.random.default_rng(0)):
    column = {"noise": ["game.D_r"], "speed_ratio": ["pursuer.v"], "dipole": ["pursuer.D"]}[study]
    rows = []
    for task in BOTH:
        for x in xs:
            for r in range(seeds):
                row = {"task": task, "replicate": r, column[0]: x, "evader.v": 0.1,
                       "T_over_Tmax": rng.uniform(0, 1), "capture_fraction": rng.uniform(0, 1)}
                rows.append(row)
    return pd.DataFrame(rows)


def test_summary_is_mean_and_standard_error_over_seeds():
    table = _fake_table("speed_ratio", [0.1, 0.15, 0.2])
    s = study_summary("speed_ratio_small", table)
    assert list(s["x"].unique()) == pytest.approx([1.0, 1.5, 2.0])
    for _, row in s.iterrows():
        sel = table[(table["task"] == row["task"]) & np.isclose(table["pursuer.v"] / 0.1, row["x"])]["T_over_Tmax"]
        vals = sel.to_numpy()
        assert row["n"] == 3 and row["mean"] == pytest.approx(vals.mean())
        assert row["sem"] == pytest.approx(np.sqrt(np.sum((vals - vals.mean()) ** 2) / 2) / np.sqrt(3))


@pytest.mark.parametrize("study, xs", [("noise", [0.0, 0.1, 1.0]), ("dipole", [-0.03, 0.0, 0.03]),
                                       ("speed_ratio", [0.1, 0.2])])
def test_figure_draws_the_summary(study, xs):
    table = _fake_table(study, xs)
    fig = supplementary_figure(study, table)
    ax = fig.axes[0]
    summary = study_summary(study, table)
    drawn = [c.lines[0] for c in ax.containers]          # the data line of each errorbar series
    assert len(drawn) == 2
    expected = {tuple(np.round(g["mean"].to_numpy(), 12)) for _, g in summary.groupby("task")}
    assert {tuple(np.round(np.asarray(line.get_ydata(), float), 12)) for line in drawn} == expected
    assert ax.get_xscale() == ("symlog" if study == "noise" else "linear")


def test_unknown_study_and_empty_table_are_refused():
    with pytest.raises(ValueError, match="unknown study"):
        supplementary_figure("viscosity", _fake_table("noise", [0.0]))
    with pytest.raises(ValueError, match="needs rows"):
        supplementary_figure("noise", _fake_table("noise", [0.0]).iloc[:0])
    assert set(STUDIES) == {"noise", "speed_ratio", "dipole"}


def test_real_tasks_feed_the_figure():
    """A miniature study through the real task functions and the sweep's table, without Dask."""
    spec = parse_spec("""
name = "dipole_tiny"
replicates = 2
tasks = ["pure_pursuit_phase", "learned_pursuer_phase1"]
[base]
game = { Tmax_over_T0 = 1.0 }
[[linked]]
"pursuer.D" = [-0.03, 0.03]
"evader.D" = [-0.03, 0.03]
[args.pure_pursuit_phase]
episodes = 4
[args.learned_pursuer_phase1]
episodes = 3
eval_episodes = 3
last = 3
""")
    tasks = expand(spec)
    records = {t.key: {"result": run_task(t.task, t.params, t.seed, t.args)} for t in tasks}
    table = results_table(tasks, records)
    s = study_summary("dipole", table)
    assert len(s) == 4 and (s["n"] == 2).all() and s["mean"].between(0, 1).all()
    supplementary_figure("dipole", table)
