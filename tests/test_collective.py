"""Teams on the command line and in the sweep tasks; the collective figure."""
import hashlib
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from hydrotheory.agents.policies import random_policy
from hydrotheory.core.params import Params
from hydrotheory.figures.collective import collective_figure, collective_summary
from hydrotheory.sim.game import play_episode
from hydrotheory.sweep.tasks import team_performance

GOLDEN = Path(__file__).parent / "golden"
CLI = [sys.executable, "-m", "hydrotheory.cli"]


def _cli(*args):
    return subprocess.run([*CLI, *args], capture_output=True, text=True)


def test_one_against_one_is_the_papers_game_byte_for_byte(tmp_path):
    out = tmp_path / "t.csv"
    r = _cli("simulate", "--pursuer", "random", "--evader", "random", "--init", "0.1,-0.2,0.3,0.9,0.4,2.0",
             "--seed", "7", "--trajectory", str(out), "--set", "game.n_pursuers=1", "--set", "game.n_evaders=1")
    assert r.returncode == 0, r.stderr
    expected = dict(line.split()[::-1] for line in (GOLDEN / "sha256.txt").read_text().splitlines())
    assert hashlib.sha256(out.read_bytes()).hexdigest() == expected["random_random_trajectory.csv"]


def test_team_trajectory_has_a_column_per_swimmer(tmp_path):
    out = tmp_path / "t.csv"
    r = _cli("simulate", "--pursuer", "pure-pursuit:400", "--evader", "random", "--init",
             "0,0,0, 1,0,1, 0.5,0.5,2", "--set", "game.n_pursuers=2", "--trajectory", str(out),
             "--set", "game.Tmax_over_T0=2")
    assert r.returncode == 0, r.stderr
    df = pd.read_csv(out)
    assert list(df.columns[:10]) == ["t", "x_p0", "y_p0", "theta_p0", "x_p1", "y_p1", "theta_p1", "x_e0", "y_e0",
                                     "theta_e0"]
    dist = np.hypot(df[["x_p0", "x_p1"]].to_numpy() - df[["x_e0"]].to_numpy(),
                    df[["y_p0", "y_p1"]].to_numpy() - df[["y_e0"]].to_numpy()).min(axis=1)
    assert np.allclose(df["R"], dist)


@pytest.mark.parametrize("args, word", [
    (["--set", "game.n_pursuers=0", "--episodes", "3"], "game.n_pursuers"),
    (["--set", "game.n_evaders=-2", "--episodes", "3"], "game.n_evaders"),
    (["--set", "game.n_evaders=2", "--init", "0,0,0,1,0,0"], "--init"),
    (["--set", "game.wall=plane", "--init", "0,-1,0,1,1,0"], "above the wall"),
])
def test_bad_team_sizes_and_starts_give_one_line_and_write_nothing(tmp_path, args, word):
    out = tmp_path / "never.csv"
    extra = ["--out", str(out)] if "--episodes" in args else ["--trajectory", str(out)]
    r = _cli("simulate", "--pursuer", "random", "--evader", "random", *args, *extra)
    assert r.returncode != 0 and word in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr
    assert not out.exists()


def test_team_performance_reports_the_first_capture():
    p = Params().with_overrides(["game.n_evaders=2", "game.Tmax_over_T0=5"])
    out = team_performance(p, random_policy(), random_policy(), 6, seed=3)
    firsts, all_caught = [], []
    for k in range(6):
        res = play_episode(p, random_policy(), random_policy(), seed=3, episode=k)
        caught = res.capture_k[1:]
        firsts.append(caught[caught > 0].min() if (caught > 0).any() else p.max_decisions)
        all_caught.append(res.captured)
    assert out["first_capture_over_Tmax"] == pytest.approx(np.mean(firsts) / p.max_decisions)
    assert out["capture_fraction"] == pytest.approx(np.mean(all_caught))
    assert out["first_capture_over_Tmax"] <= out["T_over_Tmax"] + 1e-12


def test_collective_summary_and_figure():
    rows = []
    for task in ("random_pursuer_phase", "pure_pursuit_phase"):
        for n in (1, 2):
            for D in (0.03, 0.0):
                for rep in (0, 1):
                    rows.append({"task": task, "replicate": rep, "game.n_pursuers": n, "game.n_evaders": n,
                                 "pursuer.D": D, "T_over_Tmax": 0.5 / n + 0.1 * rep + (0.05 if D else 0)})
    table = pd.DataFrame(rows)
    s = collective_summary(table, "game.n_pursuers")
    one = s[(s.task == "pure_pursuit_phase") & (s.n == 2) & s.flows].iloc[0]
    assert one["mean"] == pytest.approx(0.25 + 0.05 + 0.05) and one["seeds"] == 2
    assert one["sem"] == pytest.approx(0.1 / np.sqrt(2) / np.sqrt(2))
    fig = collective_figure(table, table)
    assert len(fig.axes) == 2 and len(fig.axes[0].lines) > 0
