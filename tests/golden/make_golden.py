"""Regenerate the regression files of this folder: ``python tests/golden/make_golden.py OUTDIR``.

The files were first written by the two-swimmer code that preceded the N-swimmer
step kernel; ``tests/test_golden.py`` regenerates them and requires the same bytes.
Unequal speeds and dipoles (``UNEQUAL``) make a swap of the two roles visible.
"""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from hydrotheory.sim.envs.swimmers import SwimmerPair
from hydrotheory.sim.game import episode_rng
from hydrotheory.sim.kinematic import play_kinematic
from hydrotheory.core.params import Params
from hydrotheory.agents.policies import pure_pursuit_policy, random_policy

HERE = Path(__file__).resolve().parent
POLICIES = HERE / "policies"
UNEQUAL = ["--set", "pursuer.D=0.05", "--set", "evader.D=0.01", "--set", "evader.v=0.6"]
INIT = "0.1,-0.2,0.3,0.9,0.4,2.0"
# (name, pursuer, evader, extra options)
GAMES = [
    ("random_random", "random", "random", []),
    ("pursuit_random", "pure-pursuit:400", "random", UNEQUAL),
    ("softmax_softmax", "P", "E", UNEQUAL),
    ("softmax_turning_noise", "P", "actions:+,0,-", ["--set", "game.D_r=0.1"] + UNEQUAL),
]


#: The columns the golden files fix: the games and the learning.  The strategy labels added to
#: both tables later are checked against the trajectory recognisers in tests/test_online_labels.py.
GAME_COLUMNS = ("episode", "seed", "T", "T_over_Tmax", "captured")
TRAINING_COLUMNS = ("run", "phase", "learner", "episode", "T", "T_over_Tmax", "captured")


def _golden_columns(path: Path, columns) -> None:
    df = pd.read_csv(path)
    path.write_text(df[list(columns)].to_csv(index=False, float_format="%.17g"))


def _cli(*args: str) -> None:
    subprocess.run([sys.executable, "-m", "hydrotheory.cli", *args], check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)


def _kind(spec: str) -> str:
    return {"P": str(POLICIES / "pursuer.npz"), "E": str(POLICIES / "evader.npz")}.get(spec, spec)


def games(out: Path) -> None:
    for name, p, e, extra in GAMES:
        _cli("simulate", "--pursuer", _kind(p), "--evader", _kind(e), "--init", INIT, "--seed", "7",
             "--trajectory", str(out / f"{name}_trajectory.csv"), *extra)
        _cli("simulate", "--pursuer", _kind(p), "--evader", _kind(e), "--episodes", "40", "--seed", "11",
             "--workers", "1", "--out", str(out / f"{name}_episodes.csv"), *extra)
        _golden_columns(out / f"{name}_episodes.csv", GAME_COLUMNS)


def controllers(out: Path) -> None:
    """Full-information controllers (Appendix C) and the stepped pair behind the environments."""
    params = _unequal_params()
    for name, strategy in (("mirroring", "mirroring"), ("tailgating", "tailgating")):
        res = play_kinematic(params, strategy, random_policy(), seed=3, init=[float(v) for v in INIT.split(",")],
                             trajectory=True)
        np.savetxt(out / f"{name}_controller_trajectory.csv", res.trajectory, fmt="%.17g", delimiter=",")
    pair = SwimmerPair(params)
    pair.reset(episode_rng(9, 0))
    rows = []
    for k in range(300):
        a_p = pair.policy_action("pursuer", pure_pursuit_policy(50))
        captured, truncated = pair.step(a_p, (k // 7) % 3)
        rows.append(np.concatenate([pair.observation("pursuer"), pair.observation("evader"), pair.s]))
        if captured:
            break
    np.savetxt(out / "swimmer_pair_steps.csv", np.array(rows), fmt="%.17g", delimiter=",")


def _unequal_params():
    return Params().with_overrides(["pursuer.D=0.05", "evader.D=0.01", "evader.v=0.6"])


def training_log(out: Path, run_dir: Path) -> None:
    """A short two-phase run: its episode log and final weights as text."""
    _cli("train", "--runs", "1", "--phases", "2", "--episodes-per-phase", "30", "--seed", "5",
         "--workers", "1", "--out", str(run_dir), *UNEQUAL)
    log = pd.read_parquet(run_dir / "run0" / "episodes.parquet")[list(TRAINING_COLUMNS)]
    log["learner"] = log["learner"].astype(str)
    (out / "training_episodes.csv").write_text(log.to_csv(index=False, float_format="%.17g"))
    rows = []
    for f in sorted((run_dir / "run0" / "policies").glob("*.npz")):
        with np.load(f) as d:
            rows.append(f.name + "," + ",".join(f"{x:.17g}" for x in d["xi"].ravel()))
    (out / "training_policies.csv").write_text("\n".join(rows) + "\n")


if __name__ == "__main__":
    target = Path(sys.argv[1])
    target.mkdir(parents=True, exist_ok=True)
    games(target)
    controllers(target)
    training_log(target, target / "_run")
