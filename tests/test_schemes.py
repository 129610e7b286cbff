"""Training schemes of ``hydrotheory train --scheme``: MMD's update (fixed point, bounded without the
box), its simultaneous kernel against the alternating one, refusals, alternating unchanged, MMD
resume identical, PSRO's run directory."""
import json
import sys

import numpy as np
import pytest

from kill9 import kill_after_checkpoint

from hydrotheory.agents.mixtures import load_mixture
from hydrotheory.agents.policies import load_policy, softmax_policy
from hydrotheory.cli import main
from hydrotheory.core.errors import ParameterError
from hydrotheory.core.params import Params
from hydrotheory.learning.mmd import MmdConfig, MmdState, mmd_actor_step, mmd_episodes
from hydrotheory.learning.schemes.mmd import train_mmd_run
from hydrotheory.learning.training import LearnerState, train_episodes

QUICK = ["--set", "game.Tmax_over_T0=2"]                    # 200 decisions per game
QUICK_PARAMS = Params().with_overrides(["game.Tmax_over_T0=2"])


def _files(out):
    return {str(p.relative_to(out)): p.read_bytes() for p in sorted(out.rglob("*"))
            if p.is_file() and p.name not in ("manifest.json", "run.lock")}


# -- the update itself -----------------------------------------------------------------------------
def _softmax(x):
    e = np.exp(x - x.max())
    return e / e.sum()


def test_mmd_step_converges_to_the_logit_qre_of_a_zero_sum_matrix_game():
    """Simultaneous MMD with exact action values q = A y, -A^T x on a biased rock-paper-scissors:
    the last iterate reaches the fixed point theta = magnet + q / alpha (the QRE relative to the
    magnet; Sokota et al. 2023), from any start."""
    A = np.array([[0.0, -1.0, 2.0], [1.0, 0.0, -1.0], [-1.0, 1.0, 0.0]])
    eta, alpha = 0.1, 0.5
    magnet = np.array([[0.3, -0.2, 0.0]])
    x, y = np.array([[2.0, -1.0, 0.5]]), np.array([[-3.0, 0.0, 1.0]])
    for _ in range(4000):
        qx, qy = A @ _softmax(y[0]), -A.T @ _softmax(x[0])
        mmd_actor_step(x, qx[None, :], magnet, eta, alpha)
        mmd_actor_step(y, qy[None, :], magnet, eta, alpha)
    qx, qy = A @ _softmax(y[0]), -A.T @ _softmax(x[0])
    np.testing.assert_allclose(x[0], magnet[0] + qx / alpha, atol=1e-10)
    np.testing.assert_allclose(y[0], magnet[0] + qy / alpha, atol=1e-10)


def test_magnet_pull_keeps_xi_bounded_without_the_box():
    """|w| <= W at every step gives |xi| <= max(|xi_0|, W / alpha + max|magnet|) (module docstring)."""
    rng = np.random.default_rng(5)
    eta, alpha, W = 0.05, 0.2, 3.0
    magnet = rng.uniform(-1, 1, (3, 13))
    xi = rng.uniform(-2, 2, (3, 13))
    plain = xi.copy()
    bound = max(np.abs(xi).max(), W / alpha + np.abs(magnet).max())
    for _ in range(5000):
        w = np.full((3, 13), W) * np.sign(rng.standard_normal((3, 13)) + 0.9)   # mostly one way: a drift
        mmd_actor_step(xi, w, magnet, eta, alpha)
        plain += eta * w                                    # the actor step without box or magnet
        assert np.abs(xi).max() <= bound + 1e-12
    assert np.abs(xi).max() > 0.5 * (W / alpha)            # it does reach the scale: the bound is not vacuous
    assert np.abs(plain).max() > 10 * bound                 # and without the pull the drift runs away


@pytest.mark.parametrize("field, value", [("eta", 0.0), ("eta", float("nan")), ("alpha", -1.0),
                                          ("magnet_rate", 1.5), ("alpha", True)])
def test_bad_hyperparameters_are_refused_naming_the_field(field, value):
    with pytest.raises(ParameterError, match=f"mmd.{field} "):
        MmdConfig(**{field: value})


@pytest.mark.parametrize("args, says", [(["--scheme", "mmd", "--mmd-alpha", "-1"], "mmd.alpha"),
                                        (["--scheme", "mmd", "--mmd-eta", "2"], "mmd.eta"),
                                        (["--mmd-eta", "0.001"], "only to --scheme mmd"),
                                        (["--scheme", "psro", "--psro-episodes", "0"], "psro.episodes")])
def test_cli_refuses_bad_scheme_options_in_one_line_before_writing(tmp_path, capsys, args, says):
    out = tmp_path / "out"
    assert main(["train", "--out", str(out), *args]) == 2
    err = capsys.readouterr().err.strip()
    assert says in err and len(err.splitlines()) == 1
    assert not out.exists()


# -- the simultaneous kernel -----------------------------------------------------------------------
def test_simultaneous_kernel_gives_the_pursuer_the_alternating_critic_when_actors_stand_still():
    """Actors frozen (alternating: alpha_actor = 0; MMD: eta so small that xi stays 0 to the last
    bit of every probability): both kernels play the same games from the same streams, and the
    pursuer's critic and advantage weights come out bit-identical."""
    params = QUICK_PARAMS.with_overrides(["learner.alpha_actor=0"])
    ref = LearnerState.uniform()
    T_ref = train_episodes(params, "pursuer", ref, softmax_policy(np.zeros((3, 13))), range(4), seed=7,
                           key=(0,)).T
    st = MmdState.uniform()
    T, _ = mmd_episodes(params, MmdConfig(eta=1e-300), st, range(4), seed=7, key=(0,))
    np.testing.assert_array_equal(T, T_ref)
    assert np.array_equal(st.v[0], ref.v) and np.array_equal(st.w[0], ref.w)
    assert np.abs(st.v[1]).max() > 0                       # and the evader learned in the same games


# -- the command -----------------------------------------------------------------------------------
def test_scheme_alternating_is_the_default_byte_for_byte(tmp_path):
    common = ["--runs", "1", "--phases", "2", "--episodes-per-phase", "3", "--checkpoint-every", "2",
              "--workers", "1", *QUICK]
    assert main(["train", "--out", str(tmp_path / "a"), *common]) == 0
    assert main(["train", "--out", str(tmp_path / "b"), "--scheme", "alternating", *common]) == 0
    a, b = _files(tmp_path / "a"), _files(tmp_path / "b")
    assert sorted(a) == sorted(b) and all(a[k] == b[k] for k in a)
    for d in ("a", "b"):
        assert json.loads((tmp_path / d / "run0" / "manifest.json").read_text())["scheme"] == "alternating"


def test_mmd_run_interrupted_then_resumed_is_identical(tmp_path):
    cfg = MmdConfig(eta=1e-3, alpha=0.5, magnet_rate=0.05)
    ref = train_mmd_run(QUICK_PARAMS, tmp_path / "ref", cfg, seed=2, phases=2, episodes_per_phase=3,
                        checkpoint_every=2)

    class Killed(Exception):
        pass

    def die(k, T, cap):
        if k == 3:                                          # mid-chunk: game 3 done, checkpoint at 2
            raise Killed

    with pytest.raises(Killed):
        train_mmd_run(QUICK_PARAMS, tmp_path / "hit", cfg, seed=2, phases=2, episodes_per_phase=3,
                      checkpoint_every=2, on_episode=die)
    with np.load(tmp_path / "hit" / "checkpoint.npz") as z:
        assert int(z["done"]) == 2
    train_mmd_run(QUICK_PARAMS, tmp_path / "hit", cfg, seed=2, phases=2, episodes_per_phase=3, checkpoint_every=2,
                  resume=True)
    a, b = _files(ref), _files(tmp_path / "hit")
    assert sorted(a) == sorted(b) and all(a[k] == b[k] for k in a)
    manifest = json.loads((ref / "manifest.json").read_text())
    assert manifest["scheme"] == "mmd" and manifest["mmd"] == cfg.as_dict()
    pol = load_policy(ref / "policies" / "evader.npz")
    assert pol.xi.shape == (3, 13)


def test_cli_mmd_and_psro_write_their_outputs(tmp_path, capsys):
    out = tmp_path / "mmd"
    assert main(["train", "--scheme", "mmd", "--out", str(out), "--runs", "1", "--phases", "1",
                 "--episodes-per-phase", "2", "--mmd-alpha", "0.3", *QUICK]) == 0
    names = {p.relative_to(out / "run0").as_posix() for p in (out / "run0").rglob("*") if p.is_file()}
    assert {"manifest.json", "episodes.parquet", "checkpoint.npz", "policies/pursuer.npz",
            "policies/evader.npz"} <= names
    assert json.loads((out / "run0" / "manifest.json").read_text())["mmd"]["alpha"] == 0.3
    assert main(["train", "--scheme", "mmd", "--out", str(out), "--resume", "--phases", "2"]) == 0
    assert int(np.load(out / "run0" / "checkpoint.npz")["done"]) == 4

    out = tmp_path / "psro"
    assert main(["train", "--scheme", "psro", "--out", str(out), "--runs", "1", "--psro-iterations", "1",
                 "--psro-episodes", "1", "--psro-eval-episodes", "2", *QUICK]) == 0
    run = out / "run0"
    for role in ("pursuer", "evader"):
        mix = load_mixture(run / f"{role}s.json", role)
        assert len(mix.policies) == 2 and (run / "policies" / f"{role}_01.npz").is_file()
    assert json.loads((run / "manifest.json").read_text())["scheme"] == "psro"


@pytest.mark.slow
def test_cli_mmd_killed_with_sigkill_then_resumed_gives_identical_files(tmp_path):
    common = ["--scheme", "mmd", "--runs", "1", "--phases", "1", "--episodes-per-phase", "60", "--seed", "4",
              "--checkpoint-every", "7", "--set", "game.Tmax_over_T0=20"]
    ref, hit = tmp_path / "ref", tmp_path / "hit"
    assert main(["train", "--out", str(ref), *common]) == 0
    cmd = [sys.executable, "-m", "hydrotheory.cli", "train", "--out", str(hit), *common]
    killed = kill_after_checkpoint(cmd, hit / "run0" / "checkpoint.npz", lambda z: 7 <= int(z["done"]) < 40)
    assert killed, "the run finished or never checkpointed before it could be killed"
    assert main(["train", "--out", str(hit), "--resume"]) == 0         # plan, params, MMD config from disk
    a, b = _files(ref), _files(hit)
    assert sorted(a) == sorted(b) and all(a[k] == b[k] for k in a)


def test_mmd_with_teams_shares_one_actor_per_team():
    params = QUICK_PARAMS.with_overrides(["game.n_pursuers=2", "game.n_evaders=2"])
    st = MmdState.uniform()
    T, cap = mmd_episodes(params, MmdConfig(eta=1e-2, alpha=1.0), st, range(2), seed=3, key=(0,))
    assert T.shape == (2,) and np.all(np.isfinite(st.xi)) and np.abs(st.xi).max() > 0
    assert np.abs(st.v[0]).max() > 0 and np.abs(st.v[1]).max() > 0


@pytest.mark.slow
def test_cli_psro_killed_with_sigkill_then_resumed_gives_identical_files(tmp_path):
    common = ["--scheme", "psro", "--runs", "1", "--seed", "6", "--psro-iterations", "3", "--psro-episodes", "6",
              "--psro-eval-episodes", "4", *QUICK]
    ref, hit = tmp_path / "ref", tmp_path / "hit"
    assert main(["train", "--out", str(ref), *common]) == 0
    cmd = [sys.executable, "-m", "hydrotheory.cli", "train", "--out", str(hit), *common]
    killed = kill_after_checkpoint(cmd, hit / "run0" / "checkpoint.npz",
                                    lambda z: 1 <= len(json.loads(str(z["history"]))) - 1 < 3)
    assert killed, "the run finished or never checkpointed before it could be killed"
    assert not (hit / "run0" / "metagame.json").exists()
    assert main(["train", "--out", str(hit), "--resume"]) == 0        # plan, params, PSRO plan from disk
    a, b = _files(ref), _files(hit)
    assert sorted(a) == sorted(b) and all(a[k] == b[k] for k in a)
    manifest = json.loads((hit / "run0" / "manifest.json").read_text())
    assert manifest["scheme"] == "psro" and len(manifest["resumed"]) == 1 and manifest["finished"]
    # a damaged output of a finished run is rebuilt from the checkpoint by --resume
    (hit / "run0" / "metagame.json").write_text("{damaged")
    assert main(["train", "--out", str(hit), "--resume"]) == 0
    assert (hit / "run0" / "metagame.json").read_bytes() == a["run0/metagame.json"]


def test_psro_resume_refuses_another_plan(tmp_path, capsys):
    common = ["--scheme", "psro", "--runs", "1", "--psro-iterations", "1", "--psro-episodes", "2",
              "--psro-eval-episodes", "2", *QUICK]
    assert main(["train", "--out", str(tmp_path / "r"), *common]) == 0
    before = _files(tmp_path / "r")
    assert main(["train", "--out", str(tmp_path / "r"), "--resume", "--psro-episodes", "3"]) != 0
    assert "psro.episodes" in capsys.readouterr().err
    assert _files(tmp_path / "r") == before


def test_cli_mmd_resume_rebuilds_damaged_and_missing_files(tmp_path, capsys):
    out = tmp_path / "r"
    assert main(["train", "--scheme", "mmd", "--out", str(out), "--runs", "1", "--phases", "1",
                 "--episodes-per-phase", "9", "--checkpoint-every", "3", "--seed", "8", *QUICK]) == 0
    good = _files(out)
    run = out / "run0"
    (run / "episodes.parquet").unlink()
    (run / "policies" / "evader.npz").write_bytes(b"damaged")
    (run / "policies" / "0000003_pursuer.npz").write_bytes(good["run0/policies/0000003_pursuer.npz"][:-5])
    capsys.readouterr()
    assert main(["train", "--out", str(out), "--resume"]) == 0
    err = capsys.readouterr().err
    assert "rebuilt 3" in err and "replayed 3 games" in err
    assert _files(out) == good
