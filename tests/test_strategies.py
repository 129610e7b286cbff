"""Strategy recognition on trajectories that do each thing by construction."""
import math

import numpy as np
import pytest

from hydrotheory.analysis import strategies as st
from hydrotheory.sim.game import TRAJECTORY_COLUMNS, play_episode
from hydrotheory.core.params import Params
from hydrotheory.agents.policies import random_policy


def make_traj(xp, yp, thp, xe, ye, the, ap=None, ae=None, tau=0.1):
    """Rows of TRAJECTORY_COLUMNS from positions and headings, angles by plain numpy."""
    xp, yp, thp, xe, ye, the = (np.asarray(a, float) for a in (xp, yp, thp, xe, ye, the))
    n = len(xp)
    wrap = lambda a: np.angle(np.exp(1j * a))  # noqa: E731
    phi_e = np.arctan2(ye - yp, xe - xp)
    out = np.column_stack([
        np.arange(n) * tau, xp, yp, thp, xe, ye, the, np.hypot(xe - xp, ye - yp),
        wrap(phi_e - thp), wrap(phi_e + np.pi - the),
        np.zeros(n) if ap is None else ap, np.zeros(n) if ae is None else ae])
    assert out.shape[1] == len(TRAJECTORY_COLUMNS)
    return out


def wandering_evader(n, seed, v=0.1, tau=0.1, turn=0.3):
    """An evader path with random turns of +-turn (its actions returned too)."""
    rng = np.random.default_rng(seed)
    act = rng.integers(0, 3, n)
    dth = np.select([act == 1, act == 2], [turn, -turn], 0.0)
    th = 0.3 + np.concatenate(([0.0], np.cumsum(dth[:-1])))
    x = 0.5 + np.cumsum(v * tau * np.cos(th))
    y = 2.0 + np.cumsum(v * tau * np.sin(th))
    return x, y, th, act


def mirrored(n, seed):
    """Pursuer at the mirror image of the evader across the x axis: Phi_p = -Phi_e exactly."""
    x, y, th, act = wandering_evader(n, seed)
    return make_traj(x, -y, -th, x, y, th, ap=act, ae=act)


def tailgated(n, d=0.8):
    """Pursuer on the evader's track, both heading along it: Phi_e = 0, Phi_p = pi."""
    x = 0.01 * np.arange(n)
    z = np.zeros(n)
    return make_traj(x - d, z, z, x, z, z)


def test_mirror_image_is_mirroring(params):
    tr = mirrored(600, seed=1)
    assert np.allclose(st.bearing_sum(tr), 0.0, atol=1e-12)
    segs = st.label_segments(tr, params)
    assert [s.label for s in segs if s.label in st.PURSUER_LABELS] == [st.MIRRORING]
    assert segs[0].start == 0 and segs[0].end == 600
    assert st.MIRRORING in st.episode_strategies(tr, params)
    assert st.find_switch(tr, params) == []


def test_on_track_is_tailgating(params):
    tr = tailgated(400)
    assert np.allclose(np.abs(st.bearing_sum(tr)), np.pi)
    assert st.pursuit_relation(tr).tolist() == [-1] * 400
    assert [s for s in st.label_segments(tr, params) if s.label == st.TAILGATING] == [
        st.Segment(0, 400, st.TAILGATING)]


def test_switch_from_tailgating_to_mirroring(params):
    tr = np.vstack([tailgated(300), mirrored(500, seed=2)])
    tr[:, 0] = np.arange(len(tr)) * params.tau
    (sw,) = st.find_switch(tr, params)
    assert (sw.before, sw.after) == (st.TAILGATING, st.MIRRORING)
    assert sw.index == 300 and sw.t == pytest.approx(30.0)
    assert {st.TAILGATING, st.MIRRORING, st.SWITCHING} <= st.episode_strategies(tr, params)


def test_dataframe_input_and_frame(params):
    import pandas as pd

    tr = mirrored(300, seed=3)
    df = pd.DataFrame(tr, columns=list(TRAJECTORY_COLUMNS))
    assert st.label_segments(df, params) == st.label_segments(tr, params)
    frame = st.segments_frame(st.label_segments(tr, params), tr)
    assert list(frame.columns) == ["start", "end", "label", "t_start", "t_end"]


def test_tail_stall_is_defense_and_its_absence_is_not(params):
    # On the tail axis the flows open the gap at (D_p + D_e)/R, equal to v_p - v_e at R = 1.2.
    R_star = (params.pursuer.D + params.evader.D) / (params.pursuer.v - params.evader.v)
    tr = tailgated(300, d=R_star)
    assert {s.label for s in st.label_segments(tr, params)} == {st.TAILGATING, st.DEFENSE, st.LINEAR_ESCAPE}
    # Same geometry but the pursuer really closes in: no stall, no defense.
    closing = tailgated(300, d=R_star)
    closing[:, 1] += 0.005 * np.arange(300)
    closing[:, 7] = closing[:, 4] - closing[:, 1]
    assert st.DEFENSE not in {s.label for s in st.label_segments(closing, params)}
    # Without hydrodynamics nothing cancels the pursuer's advantage.
    assert st.DEFENSE not in st.episode_strategies(tr, params.with_overrides(["pursuer.D=0", "evader.D=0"]))


def test_twirling_and_linear_escape(params):
    n = 200
    th = np.concatenate([np.zeros(120), 0.3 * np.arange(1, 81)])   # straight, then loops at varpi_e
    ae = np.concatenate([np.zeros(120), np.ones(80)])
    x = 5 + np.cumsum(0.01 * np.cos(th))
    y = np.cumsum(0.01 * np.sin(th))
    tr = make_traj(np.zeros(n), np.zeros(n), np.zeros(n), x, y, th, ae=ae)
    segs = st.label_segments(tr, params)
    # a 50-row window stays straighter than 0.98 for a few rows into the loop: 3 turns of 0.3 rad
    (escape,) = [s for s in segs if s.label == st.LINEAR_ESCAPE]
    assert escape.start == 0 and 120 <= escape.end <= 125
    assert [(s.start, s.end) for s in segs if s.label == st.TWIRLING] == [(120, 200)]
    # Turning by less than a full loop is not twirling.
    assert st.TWIRLING not in st.episode_strategies(tr[:135], params)


def test_random_agents_hold_no_strategy():
    p = Params()
    for k in range(6):
        tr = play_episode(p, random_policy(), random_policy(), seed=11, episode=k, trajectory=True).trajectory
        assert st.episode_strategies(tr, p) == set(), k


def test_bad_shape_is_refused(params):
    with pytest.raises(ValueError, match="shape"):
        st.label_segments(np.zeros((10, 3)), params)


# --- trajectories of controllers that do each thing by construction (hydrotheory.sim.kinematic) ---

from hydrotheory.sim import kinematic as kin  # noqa: E402
from hydrotheory.agents.policies import parse_policy, sequence_policy, straight_policy  # noqa: E402


@pytest.mark.parametrize("strategy", [st.MIRRORING, st.TAILGATING])
def test_kinematic_controller_is_recognised(strategy, params):
    for k in range(3):
        tr = kin.play_kinematic(params, strategy, random_policy(), seed=0, episode=k, trajectory=True).trajectory
        pursuit = [s for s in st.label_segments(tr, params) if s.label in st.PURSUER_LABELS]
        assert [s.label for s in pursuit] == [strategy]
        assert pursuit[0].start == 0 and pursuit[0].end >= len(tr) - 1


def test_controller_switch_is_found(params):
    switch_at = 200
    gammas = np.r_[np.zeros(switch_at), np.pi]       # tailgating, then mirroring (Fig. 3)
    for k in range(20):
        res = kin.play_kinematic(params, gammas, random_policy(), seed=0, episode=k, trajectory=True)
        if res.T > switch_at + 150:
            break
    switches = st.find_switch(res.trajectory, params)
    assert [(s.before, s.after) for s in switches] == [(st.TAILGATING, st.MIRRORING)]
    assert switches[0].index == switch_at


def test_pure_pursuit_of_a_straight_evader_stalls_in_the_defense(params):
    init = [0.0, 0.0, 0.0, 0.8, 0.3, 0.5]
    res = kin.play_kinematic(params, np.zeros(1), straight_policy(), init=init, trajectory=True,
                             law=kin.LAW_PURSUIT)
    assert not res.captured
    labels = st.episode_strategies(res.trajectory, params)
    assert {st.DEFENSE, st.LINEAR_ESCAPE} <= labels and st.TWIRLING not in labels


def test_looping_evader_is_twirling(params):
    res = kin.play_kinematic(params, st.MIRRORING, sequence_policy([1]), seed=0, episode=1, trajectory=True)
    assert st.TWIRLING in st.episode_strategies(res.trajectory, params)
    assert st.LINEAR_ESCAPE not in st.episode_strategies(res.trajectory, params)


def test_straight_stall_from_behind_in_the_simulator_is_defense(params):
    """Straight swimmers on the axis, pursuer behind: the flows hold it at R* = 1.2 (hydrotheory.theory.defense)."""
    from hydrotheory.theory import defense

    tr = defense.play_straight(params, defense.configuration_state(params, 2.0, 0.0, math.pi), 1500)
    segs = [s for s in st.label_segments(tr, params) if s.label == st.DEFENSE]
    # flows cancel >= 3/4 of the closing speed once R <= 1.2 / 0.75 = 1.6, and keep doing so to the end
    assert len(segs) == 1 and segs[0].end == len(tr) and 1.2 < tr[segs[0].start, 7] <= 1.6 + 1e-3
    assert st.TAILGATING in st.episode_strategies(tr, params)


def test_cue_pursuer_is_recognised_as_mirroring_or_tailgating(params):
    from hydrotheory.analysis.cue_control import cue_policy

    found = set()
    for k in range(6):
        tr = play_episode(params, cue_policy(params), random_policy(), seed=0, episode=k, trajectory=True).trajectory
        labels = st.episode_strategies(tr, params)
        assert labels & {st.MIRRORING, st.TAILGATING}, k
        found |= labels
    assert {st.MIRRORING, st.TAILGATING} <= found        # the cue cannot tell them apart: both occur


# --- validation on games of designed controllers: each recogniser, positive and negative cases ---

def _games(params, pursuer, evader, n, seed=0, min_T=0):
    """Trajectories of the first n games (from episode 0 on) lasting at least min_T decisions."""
    out = []
    for k in range(400):
        res = play_episode(params, pursuer, evader, seed=seed, episode=k, trajectory=True)
        if res.T >= min_T:
            out.append(res)
        if len(out) == n:
            return out
    raise AssertionError("too few games long enough")


def _zigzag(params, period):
    """Alternating turns, ``period`` decisions each way: a straight path with wiggles of period * 0.3 rad."""
    n = params.max_decisions + 2 * period
    return sequence_policy(np.tile(np.r_[np.ones(period), 2 * np.ones(period)].astype(int), n // (2 * period)))


@pytest.mark.parametrize("sets, R_star", [([], 1.2), (["pursuer.D=0.05", "evader.D=0.025"], 1.5)])
def test_tailgater_behind_a_straight_evader_stalls_at_R_star_and_is_defense(sets, R_star):
    params = Params().with_overrides(sets)
    assert (params.pursuer.D + params.evader.D) / (params.pursuer.v - params.evader.v) == pytest.approx(R_star)
    for res in _games(params, kin.controller("tailgating"), straight_policy(), 3):
        assert not res.captured and res.trajectory[-1, 7] == pytest.approx(R_star, rel=0.01)
        labels = st.episode_strategies(res.trajectory, params)
        assert {st.DEFENSE, st.TAILGATING, st.LINEAR_ESCAPE} <= labels
        assert not labels & {st.TWIRLING, st.MIRRORING}


def test_without_flows_the_tailgater_catches_and_there_is_no_defense():
    params = Params().with_overrides(["pursuer.D=0", "evader.D=0"])
    for res in _games(params, kin.controller("tailgating"), straight_policy(), 3):
        assert res.captured
        assert st.DEFENSE not in st.episode_strategies(res.trajectory, params)


@pytest.mark.parametrize("period", [0, 1, 2])
def test_evader_fleeing_along_a_line_against_mirroring_is_linear_escape(params, period):
    """Straight, and zig-zags of 0.3 and 0.6 rad (no decision straight: the old action-share test missed them)."""
    evader = straight_policy() if period == 0 else _zigzag(params, period)
    one_T0 = round(params.T0 / params.tau)
    for res in _games(params, kin.controller("mirroring"), evader, 4, min_T=one_T0):
        labels = st.episode_strategies(res.trajectory, params)
        assert st.LINEAR_ESCAPE in labels and st.MIRRORING in labels
        assert not labels & {st.TWIRLING, st.DEFENSE}


@pytest.mark.parametrize("pursuer", ["mirroring", "tailgating"])
@pytest.mark.parametrize("spec", ["actions:+", "actions:-"])
def test_always_turning_evader_is_twirling_only(params, pursuer, spec):
    for res in _games(params, kin.controller(pursuer), parse_policy(spec), 2):
        labels = st.episode_strategies(res.trajectory, params)
        assert st.TWIRLING in labels and not labels & {st.LINEAR_ESCAPE, st.DEFENSE}


@pytest.mark.parametrize("pursuer", ["mirroring", "tailgating", "pure-pursuit:400", "random"])
def test_random_evader_holds_no_evader_strategy(params, pursuer):
    policy = kin.controller(pursuer) if pursuer in ("mirroring", "tailgating") else parse_policy(pursuer)
    for res in _games(params, policy, random_policy(), 8, seed=4):
        assert not st.episode_strategies(res.trajectory, params) & set(st.EVADER_LABELS)


def test_straightness_of_an_arc():
    """chord / arc = sin(a/2) / (a/2) for an arc turning by a."""
    a, n = 0.8, 50
    th = np.linspace(0, a, n + 1)
    tr = make_traj(np.zeros(n + 1), np.zeros(n + 1), np.zeros(n + 1), np.sin(th), 1 - np.cos(th), th)
    assert st.path_straightness(tr, n) == pytest.approx([np.sin(a / 2) / (a / 2)], rel=1e-3)


def test_a_line_drawn_by_the_flow_alone_is_no_linear_escape(params):
    """Carried along a line (as by the pursuer's dipole) while its heading wanders: not an escape."""
    n = 300
    x, z = 2.0 + 0.01 * np.arange(n), np.zeros(n)
    wander = np.cumsum(np.random.default_rng(0).choice([-0.3, 0.0, 0.3], n))
    carried = make_traj(z, z, z, x, z, wander)
    assert st.path_straightness(carried, 50).min() == pytest.approx(1.0)
    assert st.swim_straightness(carried, 50).min() < 0.9
    assert st.LINEAR_ESCAPE not in st.episode_strategies(carried, params)
    assert st.LINEAR_ESCAPE in st.episode_strategies(make_traj(z, z, z, x, z, z), params)
