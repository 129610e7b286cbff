"""``hydrotheory simulate``: outputs, byte-identical reruns, refusal of bad input."""
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from hydrotheory.cli import main
from hydrotheory.sim.game import TRAJECTORY_COLUMNS
from hydrotheory.sim.recognisers import LABELS

QUICK = ["--set", "game.Tmax_over_T0=2"]


def run(args):
    return subprocess.run([sys.executable, "-m", "hydrotheory.cli", *args], capture_output=True, text=True,
                          timeout=300)


def test_many_games_csv_is_byte_identical_for_a_seed(tmp_path):
    a, b, c = tmp_path / "a.csv", tmp_path / "b.csv", tmp_path / "c.csv"
    for path, seed in ((a, 4), (b, 4), (c, 5)):
        assert main(["simulate", "--pursuer", "pure-pursuit:50", "--evader", "random", "--episodes", "30",
                     "--seed", str(seed), "--out", str(path), "--workers", "1", *QUICK]) == 0
    assert a.read_bytes() == b.read_bytes() != c.read_bytes()
    df = pd.read_csv(a)
    assert list(df.columns) == ["episode", "seed", "T", "T_over_Tmax", "captured", "labels", *LABELS]
    assert np.allclose(df.T_over_Tmax, df["T"] / 200)


def test_worker_count_does_not_change_the_file(tmp_path):
    one, two = tmp_path / "one.csv", tmp_path / "two.csv"
    for path, w in ((one, "1"), (two, "2")):
        main(["simulate", "--pursuer", "random", "--evader", "random", "--episodes", "120", "--seed", "1",
              "--out", str(path), "--workers", w, *QUICK])
    assert one.read_bytes() == two.read_bytes()


def test_one_game_with_trajectory(tmp_path, capsys):
    traj = tmp_path / "t.csv"
    assert main(["simulate", "--pursuer", "actions:+,0,-", "--evader", "straight", "--init",
                 "0,0,0,0.6,0.1,3.0", "--trajectory", str(traj), *QUICK]) == 0
    out = capsys.readouterr().out
    assert "T/Tmax" in out
    df = pd.read_csv(traj)
    assert tuple(df.columns) == TRAJECTORY_COLUMNS
    assert list(df.action_p[:4]) == [1, 0, 2, 2] and df.R.iloc[0] == pytest.approx(np.hypot(0.6, 0.1))


def test_saved_policy_file_is_accepted(tmp_path):
    from hydrotheory.agents.policies import save_policy

    pol = tmp_path / "xi.npz"
    save_policy(pol, np.zeros((3, 13)))
    assert main(["simulate", "--pursuer", str(pol), "--evader", "random", "--episodes", "3",
                 "--out", str(tmp_path / "x.csv"), *QUICK]) == 0


def _bad_files(tmp_path):
    pickled = tmp_path / "pickled.npz"
    np.savez(pickled, format=np.array("hydrotheory-policy-v1"), xi=np.array([{"a": 1}], dtype=object))
    foreign = tmp_path / "foreign.npz"
    np.savez(foreign, weights=np.zeros((3, 13)))
    garbage = tmp_path / "garbage.npz"
    garbage.write_bytes(b"not a zip file")
    wrong = tmp_path / "wrong.npz"
    np.savez(wrong, format=np.array("hydrotheory-policy-v1"), xi=np.zeros((2, 13)))
    return pickled, foreign, garbage, wrong


@pytest.mark.parametrize("extra,needle", [
    (["--set", "pursuer.v=-1"], "pursuer.v"),
    (["--set", "game.Rc_over_R0=1.5"], "game.Rc_over_R0"),
    (["--set", "game.tau_over_T0=60"], "game.tau_over_T0"),
    (["--set", "game.substeps=0"], "game.substeps"),
    (["--set", "evader.D=nan"], "evader.D"),
    (["--set", "nosuch.key=1"], "nosuch"),
    (["--set", "game.nosuch=1"], "game.nosuch"),
    (["--episodes", "0"], "--episodes"),
])
def test_bad_values_are_refused_and_nothing_written(tmp_path, extra, needle):
    out = tmp_path / "out.csv"
    args = ["simulate", "--pursuer", "random", "--evader", "random", "--out", str(out)]
    if "--episodes" not in extra:
        args += ["--episodes", "5"]
    done = run(args + extra)
    assert done.returncode != 0
    lines = [ln for ln in done.stderr.strip().splitlines() if ln.strip()]
    assert len(lines) == 1 and needle in lines[0]
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_bad_policy_files_are_refused(tmp_path):
    files = _bad_files(tmp_path)
    for path in files:
        out = tmp_path / "out.csv"
        done = run(["simulate", "--pursuer", str(path), "--evader", "random", "--episodes", "2",
                    "--out", str(out)])
        assert done.returncode == 2, done.stderr
        assert len(done.stderr.strip().splitlines()) == 1 and path.name in done.stderr
        assert not out.exists()


@pytest.mark.parametrize("kind", ["actions:0,x", "pure-pursuit:0", "pure-pursuit:abc", "zigzag", "actions:"])
def test_bad_policy_kinds(kind, tmp_path):
    done = run(["simulate", "--pursuer", kind, "--evader", "random", "--episodes", "2",
                "--out", str(tmp_path / "o.csv")])
    assert done.returncode == 2 and len(done.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "o.csv").exists()


def test_bad_init_and_config(tmp_path):
    bad_cfg = tmp_path / "c.toml"
    bad_cfg.write_text("[game]\nRc_over_R0 = 3\n")
    for args in (["--init", "0,0,0,1"], ["--init", "0,0,0,0.01,0,0"], ["--init", "0,0,0,1,0,nan"],
                 ["--episodes", "2", "--config", str(bad_cfg)]):
        done = run(["simulate", "--pursuer", "random", "--evader", "random", *args,
                    "--trajectory" if "--init" in args else "--out", str(tmp_path / "o.csv")])
        assert done.returncode == 2, (args, done.stderr)
        assert len(done.stderr.strip().splitlines()) == 1
        assert not (tmp_path / "o.csv").exists()
