"""Designed-controller games fill the panels of Fig. 2 that no learned game fills, and say so."""
import math

import numpy as np
import pytest

from hydrotheory.agents.controllers import LAW_CONSTRAINT
from hydrotheory.agents.policies import controller_policy, softmax_probs, straight_policy
from hydrotheory.analysis.designed_games import (COUNTER_GAMMA, DESIGNED, DESIGNED_PAIRS, GALLERY_LAYOUT, TURN_RADIUS, designed_games,
                                                 turn_when_close)
from hydrotheory.analysis.gallery_picker import (CLOSE_FACTOR, PANELS, EpisodeSummary, describe_episode, fill_gallery,
                                                 pick_gallery)
from hydrotheory.analysis.strategies import LINEAR_ESCAPE, TWIRLING, episode_strategies
from hydrotheory.core.params import Params
from hydrotheory.figures.fig2_gallery import fig2_gallery
from hydrotheory.reproduce.runs import gallery_from_runs
from hydrotheory.sim.game import TRAJECTORY_COLUMNS, play_episode

#: Drawing and the gallery's sources, not physics: the slow tier (make test-all).
pytestmark = pytest.mark.slow

R, ACTION_E = TRAJECTORY_COLUMNS.index("R"), TRAJECTORY_COLUMNS.index("action_e")
#: The seed of make figures (plan.seed), under which the designed games of panel (i) are drawn.
PLAN_SEED = 0

RULES = {r.letter: r for r in PANELS}


@pytest.fixture(scope="module")
def params():
    return Params()


@pytest.fixture(scope="module")
def games(params):
    return designed_games(params, 12, seed=3)


def _pair_games(games, name):
    return [s for s, _ in games if s.source.startswith(f"{DESIGNED} {name},")]


@pytest.mark.parametrize("name, letters", [("tailgating vs straight", "h"), ("mirroring vs straight", "dj"),
                                           ("mirroring vs always turning", "lm"),
                                           ("mirroring vs turning when close", "j")])
def test_each_designed_pair_shows_the_strategy_of_its_panels(games, name, letters):
    found = {k for s in _pair_games(games, name) for k in letters if RULES[k].accepts(s)}
    assert found == set(letters)


def test_the_countermove_breaks_the_defense_that_holding_the_tail_keeps(params, games):
    """Tailgating alone stalls behind a straight evader for good (R* = (D_p + D_e)/(v_p - v_e));
    leaving the swimming axis at Gamma = 2 rad after the stall captures it: panels (e) and (f)."""
    counter = [s for s, _ in games if "then Gamma" in s.source]
    assert counter and all(s.captured for s in counter)
    assert all(RULES["e"].accepts(s) and RULES["f"].accepts(s) for s in counter)
    hold = controller_policy(LAW_CONSTRAINT, np.zeros(1))
    for k in range(3):
        assert not play_episode(params, hold, straight_policy(), seed=3, episode=k).captured
    assert 0 < COUNTER_GAMMA < math.pi


def test_designed_games_are_seeded_and_keyed_apart_from_learned_ones(params, games):
    again = designed_games(params, 12, seed=3)
    assert [(s.key, s.T_over_Tmax) for s, _ in again] == [(s.key, s.T_over_Tmax) for s, _ in games]
    assert all(s.run < 0 for s, _ in games) and len({s.key for s, _ in games}) == len(games)
    assert len(games) == 12 * len(DESIGNED_PAIRS)
    with pytest.raises(ValueError, match="designed games"):
        designed_games(params, 0, seed=3)


def test_fill_gallery_fills_only_the_empty_panels_with_distinct_games(games):
    learned = EpisodeSummary(0, 1, 7, True, 0.2, {"mirroring": 0.5})
    chosen = pick_gallery([learned])
    assert chosen["b"] == learned
    filled = fill_gallery(chosen, [s for s, _ in games])
    assert filled["b"] == learned                      # a learned pick is never replaced
    others = [s for k, s in filled.items() if k != "b" and s is not None]
    assert others and all(s.source.startswith(DESIGNED) for s in others)
    assert len({s.key for s in others}) == len(others)
    assert filled["i"] is None or "turning when close" in filled["i"].source   # no blind evader shows it


def test_gallery_without_learned_games_is_designed_and_the_figure_says_so(params):
    picks, n = gallery_from_runs([], params, seed=PLAN_SEED)
    assert n == 0
    filled = {k for k, v in picks.items() if v is not None}
    assert set("dehijlm") <= filled and "turning when close" in picks["i"][0].source
    fig = fig2_gallery(picks, GALLERY_LAYOUT)
    gids = [t.get_gid() for ax in fig.axes for t in ax.texts]
    assert gids.count("caption designed") == len(filled) and "caption" not in gids
    assert gallery_from_runs([], params, designed=0)[0] == {r.letter: None for r in PANELS}


def test_every_caption_ends_inside_its_panel(params):
    """The long captions of the designed countermove (panels e, f) are wrapped to the panel's width."""
    picks, _ = gallery_from_runs([], params, seed=PLAN_SEED)
    fig = fig2_gallery(picks, GALLERY_LAYOUT)
    renderer = fig.canvas.get_renderer()
    captions = [(ax, t) for ax in fig.axes for t in ax.texts if (t.get_gid() or "").startswith("caption")]
    assert any("tailgate" in t.get_text() for _, t in captions)
    for ax, t in captions:
        assert t.get_window_extent(renderer).x1 <= ax.get_window_extent(renderer).x1, t.get_text()


# -- panel (i): a linear escape with a turn at the close encounter (Sec. IV.C) ----------------------
def _pair_of(name):
    return next(p for p in DESIGNED_PAIRS if p.name == name)


def _play(params, name, games, seed=PLAN_SEED):
    pair = _pair_of(name)
    out = []
    for k in range(games):
        res = play_episode(params, pair.pursuer(params), pair.evader(params), seed=seed, episode=k, trajectory=True)
        out.append((describe_episode(res.trajectory, params, -1, 0, k, res.captured), res.trajectory))
    return out


def test_the_distance_reacting_evader_swims_straight_far_and_turns_close(params):
    """Its two logits cross at R_turn: straight beyond, ``+`` within (Rhat = |D_p|/R^2 grows as R falls)."""
    xi = turn_when_close(params).xi
    probs = np.empty(3)
    for R_, action in ((1.2 * TURN_RADIUS, 0), (0.8 * TURN_RADIUS, 1)):
        F = np.zeros(xi.shape[1])
        F[0], F[12] = abs(params.pursuer.D) / R_ ** 2, 1.0
        softmax_probs(xi, F, probs)
        assert probs[action] > 0.99
    blind = turn_when_close(params.with_overrides(["pursuer.D=0"])).xi
    assert blind[1:].sum() == 0                          # no cue, no turn: it only swims straight


def test_panel_i_shows_a_linear_escape_with_a_turn_at_a_close_encounter(params):
    """The game drawn in (i) is won by the evader, labelled linear_escape by the recognisers, comes
    within CLOSE_FACTOR capture radii (the "hydrodynamic collision at rendez-vous" of Fig. 2i), and
    the evader turns only when the pursuer is near."""
    rule = next(r for r in PANELS if r.letter == "i")
    shown = [(s, t) for s, t in _play(params, "mirroring vs turning when close", 12) if rule.accepts(s)]
    assert shown
    for s, traj in shown:
        assert not s.captured and LINEAR_ESCAPE in episode_strategies(traj, params)
        assert params.Rc < traj[:, R].min() <= CLOSE_FACTOR * params.Rc
        turning = traj[:, ACTION_E] == 1
        assert turning.any() and traj[turning, R].max() < TURN_RADIUS * 1.05
        assert (traj[~turning, R] > TURN_RADIUS * 0.95).all()


def test_blind_evaders_never_fill_panel_i(params):
    """Negative case: the always-turning evader twirls (no linear escape), the straight one escapes
    only without a close encounter or is caught; neither is accepted for (i)."""
    rule = next(r for r in PANELS if r.letter == "i")
    twirls = _play(params, "mirroring vs always turning", 12)
    assert not any(rule.accepts(s) for s, _ in twirls)
    assert all(LINEAR_ESCAPE not in s.labels and TWIRLING in s.labels for s, _ in twirls if not s.captured)
    assert not any(rule.accepts(s) for s, _ in _play(params, "mirroring vs straight", 12))
