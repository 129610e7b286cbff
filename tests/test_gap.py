"""Mixtures, the duality gap and PSRO on small budgets (short games: Tmax = 2 T0)."""
import numpy as np
import pytest

from hydrotheory.agents.mixtures import Mixture, load_mixture, save_mixture
from hydrotheory.agents.policies import PolicyFileError, pure_pursuit_policy, random_policy, straight_policy
from hydrotheory.core.errors import ParameterError
from hydrotheory.core.params import Params
from hydrotheory.learning.exploitability import duality_gap, mixed_value
from hydrotheory.learning.psro import PsroPlan, psro_iterations
from hydrotheory.sim.game import play_episodes

SHORT = Params().with_overrides(["game.Tmax_over_T0=2"])


def test_member_draws_follow_the_weights_and_one_member_draws_nothing():
    m = Mixture((random_policy(), straight_policy()), np.array([0.25, 0.75]))
    picks = np.array([m.member(3, (k,)) for k in range(4000)])
    assert abs(picks.mean() - 0.75) < 4 * np.sqrt(0.75 * 0.25 / 4000)
    assert Mixture((random_policy(),), np.ones(1)).member(3, (0,)) == 0


def test_a_one_member_mixture_plays_like_its_member():
    T_mix = mixed_value(SHORT, Mixture((pure_pursuit_policy(50),), np.ones(1)), random_policy(), 30, 5)[2]
    T, _ = play_episodes(SHORT, pure_pursuit_policy(50), random_policy(), 30, seed=5)
    assert np.array_equal(T_mix, T)


def test_value_against_a_mixture_is_the_weighted_value():
    a, b = pure_pursuit_policy(50), random_policy()
    va = mixed_value(SHORT, a, random_policy(), 400, 1)
    vb = mixed_value(SHORT, b, random_policy(), 400, 2)
    vm = mixed_value(SHORT, Mixture((a, b), np.array([0.3, 0.7])), random_policy(), 400, 3)
    expected = 0.3 * va[0] + 0.7 * vb[0]
    assert abs(vm[0] - expected) < 4 * np.hypot(vm[1], np.hypot(0.3 * va[1], 0.7 * vb[1])) + 0.03


def test_bad_mixtures_are_refused(tmp_path):
    with pytest.raises(PolicyFileError, match="sum to 1"):
        Mixture((random_policy(),), np.array([0.5]))
    path = tmp_path / "m.json"
    save_mixture(path, ["random", "straight"], [0.5, 0.5])
    assert len(load_mixture(path).policies) == 2
    path.write_text('{"format": "other"}')
    with pytest.raises(PolicyFileError, match="not a hydrotheory mixture"):
        load_mixture(path)


@pytest.mark.slow
def test_an_evader_that_cannot_act_has_no_gap_on_its_side():
    """All evaders are the same when none can steer: max_e V(P, e) = V(P, E) within errors."""
    p = SHORT.with_overrides(["evader.varpi=0"])
    g = duality_gap(p, pure_pursuit_policy(50), random_policy(), episodes=60, eval_episodes=300, seed=2)
    assert abs(g.upper - g.value) < 4 * np.hypot(g.upper_sem, g.value_sem) + 0.02
    assert g.gap == pytest.approx(g.upper - g.lower)


def test_psro_plan_is_validated_naming_the_field():
    with pytest.raises(ParameterError, match="psro.episodes"):
        PsroPlan(episodes=0)
    with pytest.raises(ParameterError, match="psro.iterations"):
        PsroPlan(iterations=-1)


@pytest.mark.slow
def test_psro_grows_both_populations_and_solves_each_meta_game():
    st = psro_iterations(SHORT, PsroPlan(iterations=2, episodes=40, eval_episodes=20, seed=0))
    assert len(st.pursuers) == len(st.evaders) == 3 and st.matrix.shape == (3, 3)
    assert [h["training_episodes"] for h in st.history] == [0, 80, 160]
    for h in st.history:
        assert sum(h["pursuer_mixture"]) == pytest.approx(1) and sum(h["evader_mixture"]) == pytest.approx(1)


def test_gap_command_validates_before_training(tmp_path):
    import subprocess
    import sys

    out = tmp_path / "g.json"
    (tmp_path / "a_file").write_text("")        # a --json under a file cannot be written (missing parents are created)
    for args, word in ((["--episodes", "0"], "--episodes"), (["--seed", "-1"], "--seed"),
                       (["--json", str(tmp_path / "a_file" / "g.json")], "--json")):
        r = subprocess.run([sys.executable, "-m", "hydrotheory.cli", "gap", "random", "random", *args],
                           capture_output=True, text=True)
        assert r.returncode != 0 and word in r.stderr and "Traceback" not in r.stderr
        assert len(r.stderr.strip().splitlines()) == 1
    r = subprocess.run([sys.executable, "-m", "hydrotheory.cli", "gap", "pure-pursuit:50", "random", "--episodes",
                        "20", "--eval-episodes", "20", "--json", str(out), "--set", "game.Tmax_over_T0=1"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    import json
    data = json.loads(out.read_text())
    assert data["gap"] == pytest.approx(data["upper"] - data["lower"]) and data["episodes"] == 20
