"""Learning tools of the command line: best responses kept as policy files (exploit / gap
--save-policy), one learner trained against a fixed opponent (train --opponent) and from a saved
policy (train --init-policy); every refusal is one line, a non-zero status and nothing written."""
import json

import numpy as np
import pandas as pd
import pytest

from hydrotheory.agents.mixtures import load_mixture, save_mixture
from hydrotheory.agents.policies import load_policy, pure_pursuit_policy, random_policy, save_policy
from hydrotheory.cli import main
from hydrotheory.core.params import Params
from hydrotheory.learning.exploitability import (exploit_response, gap_responses, init_state, read_games,
                                                 read_response)
from hydrotheory.learning.training import train_learner

QUICK = ["--set", "game.Tmax_over_T0=4"]                    # 400 decisions per game
PARAMS = Params().with_overrides(["game.Tmax_over_T0=4"])


def _policy_file(path, role, seed=0):
    """A softmax-linear policy of ``role`` with small random weights (a stand-in for a trained one)."""
    xi = np.random.default_rng(seed).uniform(-0.2, 0.2, (3, 13))  # inside the learner's box on scaled features
    save_policy(path, xi, role=np.array(role))
    return path


def _one_line_refusal(capsys, argv, message, *absent):
    capsys.readouterr()
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err, err
    for path in absent:
        assert not path.exists(), f"{path} was written by a refused command"


# -- exploit --save-policy ----------------------------------------------------------------------
def test_exploit_keeps_its_best_response_and_simulate_plays_it(tmp_path, capsys):
    saved = tmp_path / "a" / "b" / "br"
    assert main(["exploit", "random", "--role", "evader", "--episodes", "20", "--eval-episodes", "4", "--seed", "3",
                 *QUICK, "--save-policy", str(saved), "--json", str(tmp_path / "gap.json")]) == 0
    ref = exploit_response(PARAMS, random_policy(), "evader", episodes=20, eval_episodes=4, seed=3)
    pol = load_policy(saved / "pursuer.npz")
    assert pol.role == "pursuer" and np.any(pol.xi != 0)
    np.testing.assert_array_equal(pol.xi, ref.learner.xi)
    games = read_games(saved, "pursuer")
    np.testing.assert_array_equal(games[games.stage == "train"]["T"], ref.learner.T)
    np.testing.assert_array_equal(games[games.stage == "eval"]["T"], ref.eval_T)
    doc = read_response(saved, "pursuer")
    ident = doc["identity"]
    assert (ident["target"], ident["target_role"], ident["role"], ident["episodes"], ident["seed"]) == \
        ("random", "evader", "pursuer", 20, 3)
    assert ident["params"]["game"]["Tmax_over_T0"] == 4.0
    assert doc["summary"] == json.loads((tmp_path / "gap.json").read_text())
    capsys.readouterr()

    def simulate(out):
        assert main(["simulate", "--pursuer", str(saved / "pursuer.npz"), "--evader", "random", "--episodes", "6",
                     "--seed", "5", "--workers", "1", *QUICK, "--out", str(out)]) == 0
        return pd.read_csv(out)

    first, again = simulate(tmp_path / "s1.csv"), simulate(tmp_path / "s2.csv")
    pd.testing.assert_frame_equal(first, again)


def test_exploit_refuses_a_folder_holding_a_response_of_another_identity(tmp_path, capsys):
    saved = tmp_path / "br"
    common = ["exploit", "pure-pursuit:20", "--episodes", "5", "--eval-episodes", "2", *QUICK, "--save-policy",
              str(saved)]
    assert main(common) == 0
    before = {p.name: p.read_bytes() for p in saved.iterdir()}
    _one_line_refusal(capsys, [*common, "--seed", "1"], "holds a finished evader response of another identity")
    _one_line_refusal(capsys, [*common[:2], "--episodes", "6", *common[4:]], "episodes")
    assert {p.name: p.read_bytes() for p in saved.iterdir()} == before
    assert main(common) == 0                                 # the same identity: the same response again
    np.testing.assert_array_equal(load_policy(saved / "evader.npz").xi, np.load(saved / "evader.npz")["xi"])


# -- gap --save-policy --------------------------------------------------------------------------
def test_gap_keeps_both_best_responses(tmp_path):
    saved = tmp_path / "responses"
    assert main(["gap", "pure-pursuit:50", "random", "--episodes", "10", "--eval-episodes", "4", "--seed", "2",
                 *QUICK, "--save-policy", str(saved)]) == 0
    _, ref = gap_responses(PARAMS, pure_pursuit_policy(50), random_policy(), episodes=10, eval_episodes=4, seed=2)
    for role, target in (("evader", "pure-pursuit:50"), ("pursuer", "random")):
        learner, T = ref[role]
        np.testing.assert_array_equal(load_policy(saved / f"{role}.npz", seat=role).xi, learner.xi)
        games = read_games(saved, role)
        np.testing.assert_array_equal(games[games.stage == "eval"]["T"], T)
        assert read_response(saved, role)["identity"]["target"] == target


# -- train --opponent, --init-policy ---------------------------------------------------------------
def test_train_against_a_policy_file_is_its_best_response(tmp_path):
    opponent = _policy_file(tmp_path / "pursuer.npz", "pursuer")
    out = tmp_path / "runs"
    assert main(["train", "--opponent", str(opponent), "--runs", "2", "--episodes-per-phase", "15", "--seed", "4",
                 *QUICK, "--out", str(out)]) == 0
    for r in range(2):
        ident = read_response(out / f"run{r}", "evader")["identity"]       # the learner faces the file's role
        assert ident["target"] == str(opponent.resolve()) and ident["target_role"] == "pursuer"
        assert len(ident["target_sha256"]) == 64 and ident["run"] == r
        ref = train_learner(PARAMS, "evader", load_policy(opponent), 15, seed=4, key=(r,))
        np.testing.assert_array_equal(load_policy(out / f"run{r}" / "evader.npz").xi, ref.xi)
        np.testing.assert_array_equal(read_games(out / f"run{r}", "evader")["T"], ref.T)


def test_train_against_a_mixture_file(tmp_path):
    a, b = _policy_file(tmp_path / "a.npz", "evader", 1), _policy_file(tmp_path / "b.npz", "evader", 2)
    save_mixture(tmp_path / "mix.json", ["a.npz", "b.npz"], [0.5, 0.5])
    out = tmp_path / "runs"
    assert main(["train", "--opponent", str(tmp_path / "mix.json"), "--runs", "1", "--episodes-per-phase", "12",
                 *QUICK, "--out", str(out)]) == 0
    ref = train_learner(PARAMS, "pursuer", load_mixture(tmp_path / "mix.json", "evader"), 12, seed=0, key=(0,))
    np.testing.assert_array_equal(load_policy(out / "run0" / "pursuer.npz").xi, ref.xi)
    assert read_response(out / "run0", "pursuer")["identity"]["target"] == str((tmp_path / "mix.json").resolve())


def test_train_starts_from_the_init_policy(tmp_path):
    init = _policy_file(tmp_path / "init.npz", "pursuer", 3)
    frozen = [*QUICK, "--set", "learner.alpha_actor=0"]      # the actor does not move: it stays the init policy
    for name, extra in (("still", frozen), ("moving", QUICK)):
        assert main(["train", "--opponent", "random", "--init-policy", str(init), "--runs", "1",
                     "--episodes-per-phase", "3", *extra, "--out", str(tmp_path / name)]) == 0
    np.testing.assert_array_equal(load_policy(tmp_path / "still" / "run0" / "pursuer.npz").xi, load_policy(init).xi)
    moving = load_policy(tmp_path / "moving" / "run0" / "pursuer.npz").xi
    ref = train_learner(PARAMS, "pursuer", random_policy(), 3, seed=0, key=(0,), state=init_state(init, "pursuer", PARAMS))
    uniform = train_learner(PARAMS, "pursuer", random_policy(), 3, seed=0, key=(0,))
    np.testing.assert_array_equal(moving, ref.xi)
    assert not np.allclose(moving, uniform.xi)
    ident = read_response(tmp_path / "moving" / "run0", "pursuer")["identity"]
    assert ident["init_policy"]["target"] == str(init.resolve())


# -- bad input: one line, status 2, nothing written ---------------------------------------------
@pytest.fixture
def files(tmp_path):
    (tmp_path / "corrupt.npz").write_bytes(b"PK\x03\x04 not a zip")
    (tmp_path / "note.txt").write_text("x")
    (tmp_path / "foreign").mkdir()
    (tmp_path / "foreign" / "keep.txt").write_text("mine")
    save_policy(tmp_path / "big.npz", np.full((3, 13), 1.0), role=np.array("pursuer"))
    save_policy(tmp_path / "norole.npz", np.zeros((3, 13)))
    return {"norole": str(tmp_path / "norole.npz"), "big": str(tmp_path / "big.npz"), "E": str(_policy_file(tmp_path / "evader.npz", "evader")),
            "P": str(_policy_file(tmp_path / "pursuer.npz", "pursuer")), "corrupt": str(tmp_path / "corrupt.npz"),
            "missing": str(tmp_path / "missing.npz"), "file": str(tmp_path / "note.txt"),
            "foreign": str(tmp_path / "foreign")}


TRAIN = ["train", "--runs", "1", "--episodes-per-phase", "3", *QUICK]
BAD = [
    ([*TRAIN, "--opponent", "{missing}"], "no such policy file"),
    ([*TRAIN, "--opponent", "{corrupt}"], "unreadable policy file"),
    ([*TRAIN, "--opponent", "random", "--init-policy", "{corrupt}"], "unreadable policy file"),
    ([*TRAIN, "--opponent", "random", "--init-policy", "{missing}"], "no such policy file"),
    ([*TRAIN, "--opponent", "random", "--learner", "pursuer", "--init-policy", "{E}"], "holds an evader policy"),
    ([*TRAIN, "--opponent", "{P}", "--learner", "pursuer"], "must be the evader"),
    ([*TRAIN, "--opponent", "random", "--init-policy", "{big}"], "outside its box learner.xi_bound = 4"),
    ([*TRAIN, "--opponent", "nonsense"], "unknown policy 'nonsense'"),
    ([*TRAIN, "--opponent", "random", "--scheme", "psro"], "--opponent does not apply to --scheme psro"),
    ([*TRAIN, "--opponent", "random", "--resume"], "--resume does not apply with --opponent"),
    ([*TRAIN, "--opponent", "random", "--phases", "2"], "--phases does not apply with --opponent"),
    ([*TRAIN, "--init-policy", "{P}", "--scheme", "mmd"], "--init-policy applies to the alternating phases"),
    ([*TRAIN, "--learner", "evader"], "--learner needs --opponent or --init-policy"),
    ([*TRAIN, "--init-policy", "{big}"], "outside its box learner.xi_bound = 4"),
    ([*TRAIN, "--init-policy", "{E}", "--learner", "pursuer"], "holds an evader policy"),
    ([*TRAIN, "--init-policy", "{norole}"], "records no role; name the role it starts with --learner"),
    ([*TRAIN, "--init-policy", "{corrupt}"], "unreadable policy file"),
    ([*TRAIN, "--opponent", "random", "--episodes-per-phase", "0"], "--episodes-per-phase must be an integer in [1,"),
    (["exploit", "{missing}", "--episodes", "3", "--eval-episodes", "2", *QUICK], "no such policy file"),
    (["exploit", "{corrupt}", "--episodes", "3", "--eval-episodes", "2", *QUICK], "unreadable policy file"),
    (["gap", "random", "{corrupt}", "--episodes", "3", "--eval-episodes", "2", *QUICK], "unreadable policy file"),
]


@pytest.mark.parametrize("argv, message", BAD, ids=[" ".join(a[5:] if a[0] == "train" else a[:2]) for a, _ in BAD])
def test_bad_input_is_one_line_and_writes_nothing(files, tmp_path, capsys, argv, message):
    out = tmp_path / "out" / "here"
    where = ["--out", str(out)] if argv[0] == "train" else ["--save-policy", str(out)]
    _one_line_refusal(capsys, [a.format(**files) for a in argv] + where, message, out.parent)


@pytest.mark.parametrize("command", ["exploit", "gap", "train"])
def test_unusable_output_folders_are_refused(files, capsys, command):
    argv = {"exploit": ["exploit", "random", "--episodes", "3", "--eval-episodes", "2", *QUICK, "--save-policy"],
            "gap": ["gap", "random", "random", "--episodes", "3", "--eval-episodes", "2", *QUICK, "--save-policy"],
            "train": [*TRAIN, "--opponent", "random", "--out"]}[command]
    _one_line_refusal(capsys, [*argv, files["file"] + "/sub"], "is not a writable folder")
    _one_line_refusal(capsys, [*argv, files["foreign"]], "holds files that are no")


# -- the alternating phases from a saved policy -------------------------------------------------
ALTERNATING = ["train", "--runs", "1", "--episodes-per-phase", "3", "--workers", "1", *QUICK]


def test_alternating_runs_start_the_init_role_from_the_file(tmp_path):
    """An evader file: phase 1's pursuer learns against it (as train_learner against that evader does),
    it is the evader's policy at the end of phase 1, and phase 2 continues it; the run's manifest keeps
    the start, so a replay of phase 1 plays the games the log holds."""
    from hydrotheory.learning import runs
    from hydrotheory.learning.phases import replay_games

    E = _policy_file(tmp_path / "evader.npz", "evader", 5)
    assert main([*ALTERNATING, "--phases", "2", "--init-policy", str(E), "--out", str(tmp_path / "o")]) == 0
    d = tmp_path / "o" / "run0"
    np.testing.assert_array_equal(load_policy(d / "policies" / "phase01_evader.npz").xi, load_policy(E).xi)
    ref = train_learner(PARAMS, "pursuer", load_policy(E), 3, seed=0, key=(0, 1))
    np.testing.assert_array_equal(load_policy(d / "policies" / "phase01_pursuer.npz").xi, ref.xi)
    assert not np.array_equal(load_policy(d / "policies" / "phase02_evader.npz").xi, load_policy(E).xi)
    start = runs.read_manifest(d)["start"]
    assert start["role"] == "evader" and start["source"]["target"] == str(E.resolve())
    stored = {t.episode: t.data for t in runs.load_run(d).trajectories if t.phase == 1}
    assert sorted(stored) == [0, 1, 2]
    for k, T, _, rows in replay_games(d, 1, [0, 1, 2]):     # the same games, row for row
        np.testing.assert_array_equal(rows.astype(np.float32), stored[k].astype(np.float32))   # kept as float32


def test_an_init_pursuer_learns_on_from_its_weights(tmp_path):
    """A pursuer file with a frozen actor stays the file's policy through phase 1; the evader starts uniform."""
    P = _policy_file(tmp_path / "pursuer.npz", "pursuer", 7)
    assert main([*ALTERNATING, "--phases", "1", "--init-policy", str(P), "--set", "learner.alpha_actor=0",
                 "--out", str(tmp_path / "o")]) == 0
    pol = tmp_path / "o" / "run0" / "policies"
    np.testing.assert_array_equal(load_policy(pol / "phase01_pursuer.npz").xi, load_policy(P).xi)
    np.testing.assert_array_equal(load_policy(pol / "phase01_evader.npz").xi, np.zeros((3, 13)))


def test_resume_continues_from_the_stored_start_and_refuses_another(tmp_path, capsys):
    P, Q = _policy_file(tmp_path / "p.npz", "pursuer", 1), _policy_file(tmp_path / "q.npz", "pursuer", 2)
    straight, resumed = tmp_path / "straight", tmp_path / "resumed"
    assert main([*ALTERNATING, "--phases", "2", "--init-policy", str(P), "--out", str(straight)]) == 0
    assert main([*ALTERNATING, "--phases", "1", "--init-policy", str(P), "--out", str(resumed)]) == 0
    before = sorted(p.relative_to(resumed) for p in resumed.rglob("*") if p.is_file())
    _one_line_refusal(capsys, [*ALTERNATING, "--phases", "2", "--init-policy", str(Q), "--resume", "--out",
                               str(resumed)], "cannot resume from the pursuer policy")
    assert sorted(p.relative_to(resumed) for p in resumed.rglob("*") if p.is_file()) == before
    assert main([*ALTERNATING, "--phases", "2", "--resume", "--out", str(resumed)]) == 0   # the stored start
    for name in ("phase02_pursuer.npz", "phase02_evader.npz"):
        a, b = (x / "run0" / "policies" / name for x in (straight, resumed))
        assert a.read_bytes() == b.read_bytes(), name


def test_runs_of_another_start_are_named_when_refused(tmp_path, capsys):
    """train into runs that started from another policy file (or uniform) names the start, not 'this plan'."""
    P = _policy_file(tmp_path / "p.npz", "pursuer", 1)
    out = tmp_path / "o"
    assert main([*ALTERNATING, "--phases", "1", "--init-policy", str(P), "--out", str(out)]) == 0
    _one_line_refusal(capsys, [*ALTERNATING, "--phases", "1", "--out", str(out)],
                      f"start policy ({str(P.resolve())!r} there, 'uniform' here)")
    _one_line_refusal(capsys, [*ALTERNATING, "--phases", "1", "--init-policy", str(P), "--out", str(out)],
                      "holds runs of this plan")
