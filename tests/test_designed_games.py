"""Designed-controller games fill the panels of Fig. 2 that no learned game fills, and say so."""
import math

import numpy as np
import pytest

from hydrotheory.agents.controllers import LAW_CONSTRAINT
from hydrotheory.agents.policies import controller_policy, straight_policy
from hydrotheory.analysis.designed_games import COUNTER_GAMMA, DESIGNED, DESIGNED_PAIRS, designed_games
from hydrotheory.analysis.gallery_picker import PANELS, EpisodeSummary, fill_gallery, pick_gallery
from hydrotheory.core.params import Params
from hydrotheory.figures.fig2_gallery import fig2_gallery
from hydrotheory.reproduce.runs import gallery_from_runs
from hydrotheory.sim.game import play_episode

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
                                           ("mirroring vs always turning", "lm")])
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
    assert filled["i"] is None                         # no designed pair shows it


def test_gallery_without_learned_games_is_designed_and_the_figure_says_so(params):
    picks, n = gallery_from_runs([], params, seed=3)
    assert n == 0
    filled = {k for k, v in picks.items() if v is not None}
    assert set("dehjlm") <= filled and picks["i"] is None
    fig = fig2_gallery(picks)
    gids = [t.get_gid() for ax in fig.axes for t in ax.texts]
    assert gids.count("caption designed") == len(filled) and "caption" not in gids
    assert gallery_from_runs([], params, designed=0)[0] == {r.letter: None for r in PANELS}
