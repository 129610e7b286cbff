"""Strategy census: categories by the documented precedence, and on games of designed controllers."""
import numpy as np
import pytest

from hydrotheory.agents.policies import parse_policy, random_policy, softmax_policy
from hydrotheory.analysis import census as cs
from hydrotheory.analysis import strategies as st
from hydrotheory.analysis import tournament as tour
from hydrotheory.core.params import Params
from hydrotheory.sim.game import play_episodes
from hydrotheory.sim.recognisers import label_bits


def _games(label_sets, captured):
    masks = np.array([label_bits(s) for s in label_sets], dtype=np.uint8)
    return tour.PairGames(np.full(len(masks), 10), np.array(captured, dtype=bool), masks)


def test_categories_follow_the_precedence():
    g = _games([{st.MIRRORING}, {st.TAILGATING}, {st.MIRRORING, st.TAILGATING}, {st.MIRRORING, st.SWITCHING},
                set(), {st.DEFENSE, st.LINEAR_ESCAPE}, {st.TWIRLING, st.LINEAR_ESCAPE}, {st.LINEAR_ESCAPE},
                {st.DEFENSE, st.TWIRLING}], [True] * 9)
    assert cs.categories(g, "pursuer").tolist() == ["mirroring", "tailgating", "switch", "switch", "other",
                                                    "other", "other", "other", "other"]
    assert cs.categories(g, "evader").tolist() == ["other"] * 5 + ["defense", "twirling", "linear escape",
                                                                   "defense"]


def test_shares_and_won_shares():
    g = _games([{st.TWIRLING}, {st.TWIRLING}, {st.LINEAR_ESCAPE}, set()], [False, True, True, False])
    ev = cs.census_of(g, "evader").set_index("category")
    assert ev.loc["twirling", "share"] == 0.5 and ev.loc["twirling", "won_share"] == 0.25
    assert ev.loc["linear escape", "won_share"] == 0.0 and ev["share"].sum() == 1.0
    pu = cs.census_of(g, "pursuer").set_index("category")
    assert pu.loc["other", "share"] == 1.0 and pu.loc["other", "won_share"] == 0.5


def test_census_of_designed_controllers():
    """A straight evader stalls the tailgater (defense, always won); an always-turning one twirls."""
    params = Params().with_overrides(["pursuer.D=0.04", "evader.D=0.02"])
    pop = tour.Population().add(*tour.baseline_members(params, ["tailgating", "mirroring", "straight",
                                                                "actions:+"]))
    res = tour.play_tournament(pop, params, 2, 1)
    table = cs.census_table(pop, res)
    assert table.empty                                   # baselines learned against nobody
    stall = cs.census_of(res[("tailgating", "straight")], "evader").set_index("category")
    assert stall.loc["defense", "share"] == 1.0 and stall.loc["defense", "won_share"] == 1.0
    loop = cs.census_of(res[("mirroring", "actions:+")], "evader").set_index("category")
    assert loop.loc["twirling", "share"] == 1.0
    assert cs.census_of(res[("mirroring", "actions:+")], "pursuer").set_index("category").loc["mirroring",
                                                                                            "share"] == 1.0


def test_census_table_uses_each_learners_own_opponent():
    params = Params()
    pop = tour.Population().add(*tour.baseline_members(params, ["random", "straight"]))
    pop = pop.add(tour.phase_member("run4", 1, "pursuer", parse_policy("pure-pursuit:50")),
                  tour.phase_member("run4", 2, "evader", parse_policy("actions:-")))
    pop = pop.add(tour.response_member(pop.member("pursuer", "straight"), parse_policy("actions:+")))
    res = tour.play_tournament(pop, params, 2, 3)
    table = cs.census_table(pop, res)
    got = table.groupby("member", sort=False).first()[["role", "group", "opponent"]]
    assert got.to_dict("index") == {
        "run4/phase01": {"role": "pursuer", "group": "run4", "opponent": "random"},
        "run4/phase02": {"role": "evader", "group": "run4", "opponent": "run4/phase01"},
        "br:straight": {"role": "evader", "group": "best response", "opponent": "straight"}}
    br = table[table.member == "br:straight"].set_index("category")
    assert br.loc["twirling", "share"] == 1.0            # actions:+ against a straight pursuer loops
    assert list(table.columns) == list(cs.CENSUS_COLUMNS) and len(table) == 3 * 4


def test_phase_one_uniform_evader_plays_like_the_random_baseline():
    """The phase-1 opponent (xi = 0) is stood in for by ``random`` in the census."""
    params = Params()
    uniform = softmax_policy(np.zeros((3, 13)))
    for pursuer in (parse_policy("pure-pursuit:400"), tour.kinematic.controller("tailgating")):
        a = play_episodes(params, pursuer, uniform, 6, seed=2)
        b = play_episodes(params, pursuer, random_policy(), 6, seed=2)
        assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
