"""Cue-only mirroring/tailgating pursuer: the cue relation it rests on, and what it achieves."""
import math

import numpy as np
import pytest

from hydrotheory.analysis import cue_control as cc
from hydrotheory.analysis import strategies as st
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.params import Params
from hydrotheory.sim.game import play_episode, play_episodes
from hydrotheory.physics.geometry import bearing_angle
from hydrotheory.agents.policies import random_policy
from hydrotheory.physics.sensing import frame_cues, observables

N = 40


def gamma_at(s, D):
    w, L, S = frame_cues(s[0], s[1], s[2], s[3], s[4], s[5], D)
    return observables(w, L, S)[2]


def sigma_at(s):
    return bearing_angle(s[0], s[1], s[2], s[3], s[4]) + bearing_angle(s[3], s[4], s[5], s[0], s[1])


def wrap(a):
    return np.angle(np.exp(1j * a))


@pytest.mark.parametrize("D,shift", [(0.03, math.pi), (-0.03, 2 * math.pi)])
def test_cue_is_twice_the_bearing_sum(D, shift):
    """gamma = 2 Sigma - pi (pusher) or 2 Sigma - 2 pi (puller), from the sensed gradients."""
    rng = np.random.default_rng(1)
    for _ in range(200):
        s = np.array([*rng.normal(size=2), rng.uniform(-4, 4), *rng.normal(size=2), rng.uniform(-4, 4)])
        assert abs(wrap(gamma_at(s, D) - (2 * sigma_at(s) - shift))) < 1e-9


def test_own_turn_lowers_gamma_at_twice_the_rate():
    rng = np.random.default_rng(2)
    for _ in range(50):
        s = np.array([*rng.normal(size=2), rng.uniform(-4, 4), *rng.normal(size=2), rng.uniform(-4, 4)])
        h = 1e-6
        sp, sm = s.copy(), s.copy()
        sp[2] += h
        sm[2] -= h
        assert wrap(gamma_at(sp, 0.03) - gamma_at(sm, 0.03)) / (2 * h) == pytest.approx(-2.0, abs=1e-6)


def test_cue_pursuer_beats_random_pursuit_and_holds_the_relation(params):
    T_cue, _ = play_episodes(params, cc.cue_policy(params), random_policy(), N, seed=3)
    T_rnd, _ = play_episodes(params, random_policy(), random_policy(), N, seed=3)
    m = params.max_decisions
    assert T_cue.mean() / m < 0.35                     # the best pure pursuit is ~0.39 (Fig. 4)
    assert T_cue.mean() < 0.5 * T_rnd.mean()
    held = []
    for k in range(5):
        tr = play_episode(params, cc.cue_policy(params), random_policy(), seed=3, episode=k,
                          trajectory=True).trajectory
        held.append(np.mean(st.pursuit_relation(tr) != 0))
    assert np.mean(held) > 0.8                          # Sigma near 0 or pi most of the time


def test_gain_matters(params):
    """A soft law (beta = 0.1: nearly uniform actions) loses what the sharp law (beta = 50) gains."""
    T_ok, _ = play_episodes(params, cc.cue_policy(params, beta=50.0), random_policy(), N, seed=5)
    T_soft, _ = play_episodes(params, cc.cue_policy(params, beta=0.1), random_policy(), N, seed=5)
    assert T_soft.mean() > 2 * T_ok.mean()


def test_offset_moves_the_held_bearing_sum(params):
    """offset holds gamma at gamma* + offset, i.e. Sigma at offset/2 (mod pi)."""
    tr = play_episode(params, cc.cue_policy(params, offset=math.pi / 2), random_policy(), seed=3,
                      trajectory=True).trajectory
    dev = np.abs(wrap(2 * (st.bearing_sum(tr) - math.pi / 4)))     # Sigma - pi/4 mod pi
    dev0 = np.abs(wrap(2 * st.bearing_sum(tr)))                       # Sigma mod pi (mirroring/tailgating)
    assert np.median(dev) < 0.7 and np.median(dev0) > 1.2


def test_puller_evader_target(params):
    p = params.with_overrides(["pursuer.D=-0.03", "evader.D=-0.03"])
    assert cc.target_gamma(p) == 0.0 and cc.target_gamma(params) == math.pi
    T, _ = play_episodes(p, cc.cue_policy(p), random_policy(), N, seed=6)
    assert T.mean() / p.max_decisions < 0.4


def test_deterministic_under_seed(params):
    a = play_episodes(params, cc.cue_policy(params, 0.2, 20.0), random_policy(), 6, seed=9)
    b = play_episodes(params, cc.cue_policy(params, 0.2, 20.0), random_policy(), 6, seed=9, workers=2, chunk=2)
    assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])


def test_refusals(params):
    with pytest.raises(HydrotheoryError, match="evader.D"):
        cc.cue_policy(params.with_overrides(["evader.D=0"]))
    with pytest.raises(HydrotheoryError, match="band"):
        cc.cue_policy(params, band=1.5)
    with pytest.raises(HydrotheoryError, match="beta"):
        cc.cue_policy(params, beta=0.0)
    with pytest.raises(HydrotheoryError, match="offset"):
        cc.cue_policy(params, offset=float("nan"))


def test_cue_is_a_policy_kind_of_the_command_line(tmp_path, capsys):
    """``cue`` wherever a pursuer's policy is read: simulate plays the same games as cue_policy,
    and an evader seat or a call without the game's parameters is refused in one line."""
    from hydrotheory import cli
    from hydrotheory.agents.policies import parse_policy
    from hydrotheory.core.errors import PolicyFileError
    params = Params().with_overrides(["evader.D=-0.02"])            # a puller: gamma* = 0
    assert np.array_equal(parse_policy("cue", "pursuer", params=params).xi, cc.cue_policy(params).xi)
    assert not np.array_equal(parse_policy("cue", "pursuer", params=params).xi, cc.cue_policy(Params()).xi)
    for seat, p in (("evader", params), ("pursuer", None)):
        with pytest.raises(PolicyFileError):
            parse_policy("cue", seat, params=p)
    out = tmp_path / "games.csv"
    assert cli.main(["simulate", "--pursuer", "cue", "--evader", "random", "--episodes", "6", "--seed", "4",
                     "--set", "evader.D=-0.02", "--out", str(out), "--workers", "1"]) == 0
    T_cli = np.loadtxt(out, delimiter=",", skiprows=1, usecols=2)
    T_ref, _ = play_episodes(params, cc.cue_policy(params), random_policy(), 6, seed=4)
    np.testing.assert_array_equal(T_cli, T_ref)
    capsys.readouterr()
    assert cli.main(["simulate", "--pursuer", "random", "--evader", "cue", "--episodes", "2"]) != 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "pursuer" in err[0]
