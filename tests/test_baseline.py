"""Randomized pure-pursuit scan (Sec. IV.A.1, Fig. 4): CSV schema, statistics, determinism, refusals."""
import math

import numpy as np
import pandas as pd
import pytest

from hydrotheory.analysis import baseline
from hydrotheory.cli import main
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.sim.game import play_episodes
from hydrotheory.core.params import Params
from hydrotheory.agents.policies import pure_pursuit_policy, random_policy

QUICK = ["--set", "game.Tmax_over_T0=5"]


def quick():
    return Params().with_overrides(["game.Tmax_over_T0=5"])


def test_cli_writes_the_scan_and_reruns_byte_identical(tmp_path, capsys):
    a, b, c = tmp_path / "a", tmp_path / "b", tmp_path / "c"
    for out, seed, w in ((a, 3, "1"), (b, 3, "2"), (c, 4, "1")):
        assert main(["baseline", "--np", "1,20,400", "--episodes", "12", "--seed", str(seed), "--out", str(out),
                     "--workers", w, *QUICK]) == 0
    text = capsys.readouterr().out
    assert "minimum <T>/Tmax" in text and "at N_p =" in text
    fa, fb, fc = (d / "pure_pursuit_scan.csv" for d in (a, b, c))
    assert fa.read_bytes() == fb.read_bytes() != fc.read_bytes()
    df = pd.read_csv(fa)
    assert list(df.columns) == ["N_p", "episodes", "mean_T_over_Tmax", "sem", "capture_fraction"]
    assert df.N_p.tolist() == [1, 20, 400] and (df.episodes == 12).all()


def test_scan_statistics_are_those_of_the_games():
    """Each row is the mean and standard error of the same games played directly."""
    p = quick()
    scan = baseline.pure_pursuit_scan(p, (5, 50), 20, seed=1)
    for _, row in scan.iterrows():
        T, cap = play_episodes(p, pure_pursuit_policy(int(row.N_p)), random_policy(), 20, seed=1)
        x = T / p.max_decisions
        assert row.mean_T_over_Tmax == pytest.approx(x.mean(), rel=1e-15)
        assert row["sem"] == pytest.approx(np.std(x, ddof=1) / math.sqrt(20), rel=1e-12)
        assert row.capture_fraction == pytest.approx(cap.mean())
        assert ((x < 1) == cap).all()                      # a game shorter than Tmax is a capture


def test_best_persistency_is_the_minimum():
    scan = pd.DataFrame({"N_p": [1, 2, 3], "episodes": 5, "mean_T_over_Tmax": [0.5, 0.3, 0.4],
                         "sem": 0.01, "capture_fraction": 0.5})
    assert int(baseline.best_persistency(scan).N_p) == 2


def test_persistency_matters_against_the_random_evader():
    """Full-length games: N_p = 1 (the target flips every decision) loses to N_p = 400 (Fig. 4)."""
    p = Params()
    scan = baseline.pure_pursuit_scan(p, (1, 400), 60, seed=0)
    m1, m400 = scan.mean_T_over_Tmax
    s1, s400 = scan["sem"]
    assert m1 - m400 > 3 * math.hypot(s1, s400)


@pytest.mark.parametrize("args,match", [
    (["--np", "0,5"], "N_p"), (["--np", "5,x"], "--np"), (["--np", "5,5"], "distinct"),
    (["--episodes", "0"], "episodes"), (["--workers", "0"], "workers"),
    (["--set", "evader.v=-1"], "evader.v")])
def test_refusals_write_nothing(tmp_path, capsys, args, match):
    out = tmp_path / "scan"
    assert main(["baseline", "--out", str(out), "--episodes", "3", *args]) == 2
    assert match in capsys.readouterr().err
    assert not out.exists()


def test_refuses_an_output_path_that_is_a_file(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    assert main(["baseline", "--out", str(f), "--np", "1", "--episodes", "2", *QUICK]) == 2
    assert "not a folder" in capsys.readouterr().err
    assert f.read_text() == "x"


def test_library_refusals():
    with pytest.raises(HydrotheoryError):
        baseline.pure_pursuit_scan(quick(), [], 5)
    with pytest.raises(HydrotheoryError):
        baseline.pure_pursuit_scan(quick(), [3], 0)
    assert baseline.parse_np_list(" 1, 5,400") == (1, 5, 400)
    assert 400 in baseline.DEFAULT_NP and len(baseline.DEFAULT_NP) >= 10
    assert min(baseline.DEFAULT_NP) == 1 and max(baseline.DEFAULT_NP) == 5000
    assert baseline.DEFAULT_EPISODES >= 2000
