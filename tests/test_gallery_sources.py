"""Sources of the Fig. 2 gallery beyond the training runs.

The tournament's targeted best responses (a fresh learner against a frozen target, Sec. III.B)
are kept on disk with a few of their games; the gallery takes its panels from the training
runs first, then from those games, then from the designed controllers.

The learner is replaced here by a seeded stand-in (:func:`stand_in_learner`: softmax weights
drawn from the training seed), as what is tested is how a response is kept and replayed; the
natural actor-critic behind :func:`hydrotheory.learning.exploitability.best_response` has its own tests.
"""
import json

import numpy as np
import pytest

from hydrotheory.agents.policies import load_policy, softmax_policy
from hydrotheory.analysis.designed_games import DESIGNED
from hydrotheory.analysis.gallery_picker import EpisodeSummary, pick_in_order
from hydrotheory.analysis.tournament import Population, baseline_members
from hydrotheory.core.params import Params
from hydrotheory.learning import population as pop_module
from hydrotheory.learning.population import (ResponseGames, ResponseStore, kept_best_responses, response_game_seed,
                                             response_stem, stored_response_games)
from hydrotheory.reproduce.runs import gallery_from_runs
from hydrotheory.sim.game import play_episode
from hydrotheory.sim.kinematic import controller
from hydrotheory.agents.policies import straight_policy

#: Drawing and the gallery's sources, not physics: the slow tier (make test-all).
pytestmark = pytest.mark.slow

SHORT = Params().with_overrides(["game.Tmax_over_T0=5"])
TARGETS = (("pursuer", "mirroring"), ("evader", "actions:+"))
BUDGET, GAMES, SEED = 3, 3, 5


def _population():
    return Population().add(*baseline_members(SHORT, ("random", "mirroring", "actions:+")))


def _keep(folder):
    return kept_best_responses(SHORT, _population(), TARGETS, BUDGET, SEED, ResponseStore(folder, GAMES))


def stand_in_learner(params, policy, role, episodes, seed):
    """A 'trained' response: weights drawn from (seed, episodes), so a budget or seed changes it."""
    return softmax_policy(np.random.default_rng([seed, episodes]).normal(0.0, 3.0, (3, 13)))


@pytest.fixture(scope="module")
def kept(tmp_path_factory):
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(pop_module, "train_response", stand_in_learner)
        folder = tmp_path_factory.mktemp("best_responses")
        yield folder, _keep(folder)


def _other(role):
    return "evader" if role == "pursuer" else "pursuer"


def test_every_target_gets_a_policy_file_with_what_made_it(kept):
    folder, population = kept
    for role, target in TARGETS:
        path = folder / f"{response_stem(_other(role), target)}.npz"
        with np.load(path, allow_pickle=False) as z:
            assert str(z["target"]) == target and str(z["role"]) == _other(role)
            assert str(z["target_role"]) == role and int(z["episodes"]) == BUDGET
            assert json.loads(str(z["identity"]))["seed"] == int(z["seed"])
        policy = load_policy(path, seat=_other(role))
        np.testing.assert_array_equal(policy.xi, population.member(_other(role), f"br:{target}").policy.xi)


def test_the_reloaded_policy_replays_exactly_the_recorded_games(kept):
    """Same seed, same game: the stored response against its frozen target gives the recorded T."""
    folder, population = kept
    games = stored_response_games(folder)
    assert sorted(g.target for g in games) == sorted(t for _, t in TARGETS)
    for g in games:
        policy = load_policy(g.policy_path, seat=g.role)
        target = population.member(_other(g.role), g.target).policy
        with np.load(g.policy_path, allow_pickle=False) as z:
            assert g.seed == response_game_seed(int(z["seed"]))
        assert len(g.T) == GAMES
        for k in range(GAMES):
            pair = (target, policy) if g.role == "evader" else (policy, target)
            res = play_episode(SHORT, *pair, seed=g.seed, episode=k, trajectory=True)
            assert res.T == g.T[k] and res.captured == g.captured[k]
            np.testing.assert_array_equal(res.trajectory, g.trajectories[k])


def test_same_seed_same_responses_and_games(kept, tmp_path):
    folder, _ = kept
    _keep(tmp_path)
    for a, b in zip(stored_response_games(folder), stored_response_games(tmp_path)):
        assert (a.target, a.role, a.seed) == (b.target, b.role, b.seed)
        np.testing.assert_array_equal(a.T, b.T)
        for x, y in zip(a.trajectories, b.trajectories):
            np.testing.assert_array_equal(x, y)


def test_a_rerun_reuses_what_is_on_disk_and_retrains_what_is_damaged(kept, tmp_path, monkeypatch):
    folder, first = kept
    calls = []
    real = pop_module.train_response

    def counting(*args):
        calls.append(args[2])
        return real(*args)

    monkeypatch.setattr(pop_module, "train_response", counting)
    _keep(folder)
    assert calls == []                                   # both stored responses reused
    (tmp_path / "x").mkdir()
    for f in folder.iterdir():
        (tmp_path / "x" / f.name).write_bytes(f.read_bytes())
    damaged = tmp_path / "x" / f"{response_stem('pursuer', 'actions:+')}.npz"
    damaged.write_bytes(b"not a policy")
    again = _keep(tmp_path / "x")
    assert calls == ["evader"]                           # only the damaged one (target role evader) trains
    np.testing.assert_array_equal(again.member("pursuer", "br:actions:+").policy.xi,
                                  first.member("pursuer", "br:actions:+").policy.xi)
    more = kept_best_responses(SHORT, _population(), TARGETS, BUDGET + 1, SEED, ResponseStore(tmp_path / "x", GAMES))
    assert calls == ["evader", "pursuer", "evader"]      # another budget: both train again
    assert more.member("evader", "br:mirroring").policy.xi.shape == (3, 13)


def test_file_names_keep_targets_apart_and_games_must_be_positive():
    assert response_stem("pursuer", "actions:+") != response_stem("pursuer", "actions:-")
    assert response_stem("evader", "run1/phase02") == "evader_run1_phase02"
    with pytest.raises(Exception, match="best-response games"):
        ResponseStore("x", 0)


# -- the tiers of the picker ------------------------------------------------------------------
def _summary(run, episode, captured, coverage, source=""):
    return EpisodeSummary(run, 1, episode, captured, 0.3, coverage, 0, source)


def test_an_earlier_tier_wins_a_panel_however_a_later_one_scores():
    learned = _summary(0, 7, True, {"mirroring": 0.3})
    br_b = _summary(-1, 0, True, {"mirroring": 0.9}, "best response to actions:+, game 0")
    br_h = _summary(-1, 1, False, {"hydrodynamic_defense": 0.2}, "best response to tailgating, game 1")
    designed_h = _summary(-1, 0, False, {"hydrodynamic_defense": 0.9, "tailgating": 0.9},
                          f"{DESIGNED} tailgating vs straight, game 0")
    designed_l = _summary(-4, 0, False, {"twirling": 0.5}, f"{DESIGNED} mirroring vs always turning, game 0")
    chosen = pick_in_order([learned], [br_b, br_h], [designed_h, designed_l])
    assert chosen["b"] == learned and chosen["h"] == br_h and chosen["l"] == designed_l
    assert pick_in_order([], [], [designed_h])["h"] == designed_h
    assert br_b not in chosen.values()                   # a panel filled is never taken back


def test_gallery_takes_a_best_response_game_before_a_designed_one():
    """A recorded game of a mirroring pursuer intercepting a straight evader (Fig. 2d) fills a
    panel as a best-response game, where without it a designed game is drawn."""
    params = Params()
    res = play_episode(params, controller("mirroring"), straight_policy(), seed=3, episode=3, trajectory=True)
    games = ResponseGames("actions:+", "pursuer", 3, np.array([res.T]), np.array([res.captured]),
                          (res.trajectory,), None)
    picks, n = gallery_from_runs([], params, seed=3, responses=[games])
    ours = [k for k, v in picks.items() if v and v[0].caption() == "pursuer's best response to actions:+, game 0"]
    assert n == 0 and len(ours) == 1 and ours[0] in "bd"
    np.testing.assert_array_equal(picks[ours[0]][1], res.trajectory)
    without, _ = gallery_from_runs([], params, seed=3)
    assert without[ours[0]][0].caption().startswith(DESIGNED)


def test_responses_and_their_games_are_the_same_on_two_threads(tmp_path):
    """The targeted best responses (really trained, a tiny budget) and their recorded games, on one
    thread and on two: the same files, byte for byte."""
    folders = {}
    for workers in (1, 2):
        folders[workers] = tmp_path / f"w{workers}"
        kept_best_responses(SHORT, _population(), TARGETS, 4, SEED, ResponseStore(folders[workers], GAMES),
                            workers=workers)
    names = sorted(p.name for p in folders[1].iterdir())
    assert names == sorted(p.name for p in folders[2].iterdir()) and len(names) == 2 * len(TARGETS)
    for name in names:
        assert (folders[1] / name).read_bytes() == (folders[2] / name).read_bytes(), name
