"""The gallery picker puts each constructed strategy in its panel of Fig. 2(b)-(m).

Trajectories are built kinematically (Eqs. C5-C6: no hydrodynamics) by
controllers that do each thing by construction: the pursuer enforces the
mirroring or tailgating constraint theta_p + theta_e = 2 phi_e - Gamma (Eq. C4)
exactly; the evader swims straight (linear escape), turns at random, or twirls.
"""
import math

import numpy as np
import pytest

from hydrotheory.analysis.gallery_picker import (PANELS, EpisodeSummary, PanelRule, candidates, describe_episode,
                                                pick_gallery)
from hydrotheory.physics.dipole import dipole_velocity
from hydrotheory.core.params import Params

NO_FLOW = Params().with_overrides(["pursuer.D=0", "evader.D=0"])
FLOW = Params()
GAMMA = {"mirroring": math.pi, "tailgating": 0.0}


def kinematic(params, n, pursuit, evader, start, seed=0, capture=True):
    """Rows of TRAJECTORY_COLUMNS; pursuit(k) -> 'mirroring' | 'tailgating'; evader(k, rng) -> action.

    If ``capture`` is False, the evader escapes capture by construction: the game
    is cut at n rows regardless of R (we only label geometry and actions).  With
    dipoles on (D != 0) each agent is also advected by the other's flow (Eq. 1),
    which is what stalls a pursuer tailgating from behind (hydrodynamic defense).
    """
    rng = np.random.default_rng(seed)
    p, e, tau = params.pursuer, params.evader, params.tau
    xp, yp, xe, ye, te = start
    rows = []
    for k in range(n + 1):
        phi_e = math.atan2(ye - yp, xe - xp)
        tp = 2 * phi_e - GAMMA[pursuit(k)] - te
        R = math.hypot(xe - xp, ye - yp)
        a_e = evader(k, rng)
        wrap = lambda a: math.pi - (math.pi - a) % (2 * math.pi)  # noqa: E731
        rows.append([k * tau, xp, yp, wrap(tp), xe, ye, wrap(te), R, wrap(phi_e - tp),
                     wrap(phi_e + math.pi - te), 0, a_e])
        if capture and R <= params.Rc:
            break
        up = dipole_velocity(xp - xe, yp - ye, te, e.D)
        ue = dipole_velocity(xe - xp, ye - yp, tp, p.D)
        xp, yp = xp + tau * (p.v * math.cos(tp) + up[0]), yp + tau * (p.v * math.sin(tp) + up[1])
        xe, ye = xe + tau * (e.v * math.cos(te) + ue[0]), ye + tau * (e.v * math.sin(te) + ue[1])
        te += {0: 0.0, 1: e.varpi * tau, 2: -e.varpi * tau}[a_e]
    return np.array(rows)


def random_turns(k, rng):
    return int(rng.integers(3))


def straight(k, rng):
    return 0


def twirl(k, rng):
    return 1


def always(label):
    return lambda k: label


def build_cases():
    """(expected panel, params, summary) for every constructed strategy."""
    out = []

    def add(letter, params, traj, captured, run):
        out.append((letter, describe_episode(traj, params, run, 2, 0, captured)))   # phase 2: a trained evader

    # (b) mirroring vs a randomly turning evader: R' = -(v_p + v_e) cos Phi_e, caught.
    add("b", NO_FLOW, kinematic(NO_FLOW, 3000, always("mirroring"), random_turns, (0, 0, 0.2, 1.0, 0.0)),
        True, 0)
    # (c) tailgating from behind, no flow: closes at v_p - v_e.
    add("c", NO_FLOW, kinematic(NO_FLOW, 3000, always("tailgating"), random_turns, (0, 0, 1.0, 0.0, 0.0)),
        True, 1)
    # (d) mirroring against a straight escape: rendezvous.
    add("d", NO_FLOW, kinematic(NO_FLOW, 3000, always("mirroring"), straight, (0, 0, 1.0, 0.0, 1.0)), True, 2)
    # (e) tailgating from behind with the dipole flows on: the defense geometry (strategies' criterion).
    add("e", FLOW, kinematic(FLOW, 300, always("tailgating"), straight, (0, 0, 1.0, 0.0, 0.0)),
        True, 3)
    # (g) a twirling evader caught by mirroring.
    add("g", NO_FLOW, kinematic(NO_FLOW, 600, always("mirroring"), twirl, (0, 0, 1.0, 0.0, 0.0)), True, 4)
    # (h) the same defense geometry, the evader wins.
    add("h", FLOW, kinematic(FLOW, 300, always("tailgating"), straight, (0, 0, 1.0, 0.0, 0.0)),
        False, 5)
    # (j) linear escape far from a mirroring pursuer; the evader wins (game cut short).
    add("j", NO_FLOW, kinematic(NO_FLOW, 300, always("mirroring"), straight, (0, 0, 3.0, 0.0, 1.3),
                                capture=False), False, 6)
    # (i) linear escape, then a close pass within a few Rc, the evader still wins.
    traj = kinematic(NO_FLOW, 300, always("tailgating"), straight, (0, 0, 1.0, 0.0, 0.0), capture=False)
    traj[-1, 7] = 2 * NO_FLOW.Rc
    add("i", NO_FLOW, traj, False, 7)
    # (k) tailgating, then mirroring: a switch; the evader wins.
    traj = kinematic(NO_FLOW, 400, lambda k: "tailgating" if k < 200 else "mirroring", random_turns,
                     (0, 0, 3.0, 0.0, 0.0), capture=False)
    add("k", NO_FLOW, traj, False, 8)
    # (l) a twirling evader that wins.
    add("l", NO_FLOW, kinematic(NO_FLOW, 300, always("mirroring"), twirl, (0, 0, 3.0, 0.0, 0.0),
                                capture=False), False, 9)
    return out


@pytest.fixture(scope="module")
def cases():
    return build_cases()


def test_constructions_carry_their_labels(cases):
    """Precondition: the recogniser sees in each construction what it was built to do."""
    needed = {"b": {"mirroring"}, "c": {"tailgating"}, "d": {"mirroring", "linear_escape"},
              "e": {"tailgating", "hydrodynamic_defense"}, "g": {"twirling", "mirroring"},
              "h": {"hydrodynamic_defense"}, "i": {"linear_escape", "close_encounter"},
              "j": {"linear_escape", "mirroring"}, "k": {"switching"}, "l": {"twirling"}}
    for letter, s in cases:
        assert needed[letter] <= s.labels, (letter, s.labels)


def test_each_strategy_lands_in_its_panel(cases):
    picks = pick_gallery([s for _, s in cases])
    for letter, s in cases:
        assert picks[letter] is not None and picks[letter].key == s.key, (letter, picks[letter])


def test_panels_get_distinct_episodes_and_empty_when_nothing_fits(cases):
    picks = pick_gallery([s for _, s in cases])
    chosen = [p.key for p in picks.values() if p is not None]
    assert len(chosen) == len(set(chosen))
    # Only one twirling winner and one defense-vs-tailgating pursuer win: (m) and (f) stay empty.
    assert picks["m"] is None and picks["f"] is None
    assert set(picks) == {rule.letter for rule in PANELS} == set("bcdefghijklm")


def test_winner_decides_between_pursuit_and_evasion_panels():
    s = EpisodeSummary(0, 1, 7, True, 0.2, {"twirling": 0.5})
    assert pick_gallery([s])["g"] == s and pick_gallery([s])["l"] is None
    s_lost = EpisodeSummary(0, 1, 7, False, 1.0, {"twirling": 0.5})
    assert pick_gallery([s_lost])["l"] == s_lost and pick_gallery([s_lost])["g"] is None


def test_best_score_first_and_deterministic_ties():
    rule = PANELS[0]  # (b) mirroring
    weak = EpisodeSummary(0, 1, 3, True, 0.2, {"mirroring": 0.3})
    strong = EpisodeSummary(2, 1, 9, True, 0.2, {"mirroring": 0.9})
    tie_a = EpisodeSummary(1, 1, 5, True, 0.2, {"mirroring": 0.3})
    assert candidates(rule, [weak, strong, tie_a]) == [strong, weak, tie_a]
    assert pick_gallery([tie_a, weak])["b"] == weak


def test_evader_induced_switches_prefer_a_game_without_twirling():
    rule = next(r for r in PANELS if r.letter == "k")
    twirler = EpisodeSummary(0, 2, 1, False, 1.0, {"mirroring": 0.5, "tailgating": 0.4, "twirling": 0.9}, 9)
    plain = EpisodeSummary(1, 3, 8, False, 1.0, {"mirroring": 0.6, "tailgating": 0.3}, 2)
    assert candidates(rule, [twirler, plain]) == [plain, twirler]
    picks = pick_gallery([twirler, plain])
    assert picks["k"] == plain and picks["l"] == twirler   # the twirler still illustrates the trap


def test_games_of_other_sources_with_the_same_numbers_stay_distinct():
    """Two recorded games numbered alike (best response and designed, both run -1 episode 0) can
    fill two panels: a game's key carries its source."""
    a = EpisodeSummary(-1, 0, 0, True, 0.2, {"mirroring": 0.5}, 0, "best response to actions:+, game 0")
    b = EpisodeSummary(-1, 0, 0, True, 0.2, {"mirroring": 0.4}, 0, "designed: mirroring vs straight, game 0")
    assert a.key != b.key and pick_gallery([a, b], PANELS[:1])["b"] == a
    both = pick_gallery([a, b], [PANELS[0], PanelRule("x", "mirroring again", True, ("mirroring",))])
    assert {both["b"].key, both["x"].key} == {a.key, b.key}


def test_panel_k_takes_only_games_of_a_trained_evader():
    """Fig. 2(k), switches induced by the evader: phase 1's evader is the uniform policy, so its games
    do not count; later phases and an evader's best response do, a pursuer's best response does not."""
    rule = next(r for r in PANELS if r.letter == "k")
    cov = {"mirroring": 0.4, "tailgating": 0.4}
    phase1 = EpisodeSummary(0, 1, 7, False, 1.0, cov, 1)
    phase2 = EpisodeSummary(0, 2, 7, False, 1.0, cov, 1)
    phase3 = EpisodeSummary(0, 3, 7, False, 1.0, cov, 1)
    br_e = EpisodeSummary(-1, 0, 0, False, 1.0, cov, 1, "evader's best response to mirroring, game 0")
    br_p = EpisodeSummary(-1, 0, 0, False, 1.0, cov, 1, "pursuer's best response to straight, game 0")
    designed = EpisodeSummary(-1, 0, 0, False, 1.0, cov, 1, "designed: mirroring vs straight, game 0")
    assert [rule.accepts(s) for s in (phase1, phase2, phase3, br_e, br_p, designed)] == [
        False, True, True, True, False, False]
    assert pick_gallery([phase1])["k"] is None and pick_gallery([phase1, phase2])["k"] == phase2
