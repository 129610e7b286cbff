"""Strategy labels computed as the games are played equal the labels of their stored trajectories.

The reference is the numpy implementation of the recognisers (``tests/strategies_reference.py``),
written independently of the compiled kernels of :mod:`hydrotheory.sim.recognisers`.  Unequal
speeds and dipoles make a swap of the two swimmers' parameters change the defense test.
"""
import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as hs

import strategies_reference as ref
from conftest import pair_rows
from hydrotheory.agents.policies import parse_policy, straight_policy
from hydrotheory.analysis import strategies as st
from hydrotheory.core.params import Params
from hydrotheory.learning import runs
from hydrotheory.analysis.gallery_picker import logged_candidates
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.learning.phases import replay_games, train_run
from hydrotheory.learning.training import LearnerState, feature_scale, train_episodes
from hydrotheory.sim.game import play_episode, play_episodes
from hydrotheory.sim.kinematic import play_kinematic
from hydrotheory.sim.recognisers import LABELS, UNLABELLED, label_bits, label_names, run_spans

UNEQUAL = Params().with_overrides(["pursuer.D=0.05", "evader.D=0.01", "evader.v=0.6", "game.Tmax_over_T0=20"])
SHORT = Params().with_overrides(["pursuer.D=0.05", "evader.D=0.01", "evader.v=0.6", "game.Tmax_over_T0=6"])


def _reference_bits(traj, params) -> int:
    return label_bits(ref.episode_strategies(traj, params))


PAIRS = [("random", "random"), ("pure-pursuit:400", "straight"), ("random", "actions:+"),
         ("pure-pursuit:400", "random"), ("random", "straight"), ("pure-pursuit:50", "actions:-,0")]


@pytest.mark.parametrize("pursuer, evader", PAIRS)
def test_labels_while_playing_equal_the_labels_of_the_stored_trajectory(pursuer, evader):
    P, E = parse_policy(pursuer), parse_policy(evader)
    for k in range(6):
        online = play_episode(UNEQUAL, P, E, seed=5, episode=k, labels=True)
        stored = play_episode(UNEQUAL, P, E, seed=5, episode=k, trajectory=True)
        assert online.T == stored.T and online.labels >= 0
        assert online.labels == _reference_bits(stored.trajectory, UNEQUAL)


@pytest.mark.parametrize("strategy, evader", [("tailgating", "straight"), ("mirroring", "straight"),
                                              ("mirroring", "actions:+"), ("tailgating", "random")])
def test_designed_controllers_show_every_evader_label_and_online_equals_stored(strategy, evader):
    params = Params().with_overrides(["game.Tmax_over_T0=20"])
    seen = set()
    for k in range(10):
        online = play_kinematic(params, strategy, parse_policy(evader), seed=2, episode=k, labels=True)
        stored = play_kinematic(params, strategy, parse_policy(evader), seed=2, episode=k, trajectory=True)
        assert online.labels == _reference_bits(stored.trajectory, params)
        seen |= label_names(online.labels)
    expected = {("tailgating", "straight"): st.DEFENSE, ("mirroring", "straight"): st.LINEAR_ESCAPE,
                ("mirroring", "actions:+"): st.TWIRLING, ("tailgating", "random"): st.TAILGATING}
    assert expected[(strategy, evader)] in seen


def test_the_defense_reads_each_dipole_in_its_own_seat():
    """Phi_e = 0, Phi_p = pi/2, R held: the flows open the gap at (D_p - D_e)/R, which cancels the
    closing speed v_p for D_p = 0.05, D_e = 0.01 at R = 0.05 and does not when the dipoles swap."""
    n = 400
    zero, one = np.zeros(n), np.ones(n)
    traj = pair_rows(SHORT.tau * np.arange(n), (zero, zero, one * np.pi / 2), 0.05 * one, zero, one * np.pi / 2,
                      (zero, zero))
    assert np.allclose(traj[:, 7:10], [0.05, 0.0, np.pi / 2])
    swapped = SHORT.with_overrides(["pursuer.D=0.01", "evader.D=0.05"])
    assert st.DEFENSE in st.episode_strategies(traj, SHORT) and st.DEFENSE in ref.episode_strategies(traj, SHORT)
    assert st.DEFENSE not in st.episode_strategies(traj, swapped)
    assert st.DEFENSE not in ref.episode_strategies(traj, swapped)


@settings(max_examples=60, deadline=None)
@given(n=hs.integers(1, 400), seed=hs.integers(0, 2**31), turn=hs.sampled_from([0.0, 0.05, 0.45]),
       sigma=hs.sampled_from([0.0, 0.3, 3.0]))
def test_compiled_segments_equal_the_reference_on_drawn_trajectories(n, seed, turn, sigma):
    """Random paths with bearings that hold or wander, of any length (windows clipped at both ends).
    The reference reads the R and bearing columns, the compiled kernels the state columns."""
    rng = np.random.default_rng(seed)
    act = rng.integers(0, 3, n)
    theta = np.cumsum(np.select([act == 1, act == 2], [turn, -turn], 0.0))
    x, y = np.cumsum(0.01 * np.cos(theta)), np.cumsum(0.01 * np.sin(theta))
    base = rng.choice([0.0, np.pi])
    Phi_e = base + sigma * rng.standard_normal(n).cumsum() / 10
    Phi_p = np.where(rng.random(n) < 0.8, -Phi_e + base, rng.uniform(-np.pi, np.pi, n))
    traj = pair_rows(0.01 * np.arange(n), (x, y, theta), 0.3 + rng.random(n), Phi_e, Phi_p,
                      (rng.integers(0, 3, n), act))
    params = SHORT
    assert st.label_segments(traj, params) == ref.label_segments(traj, params)
    assert st.find_switch(traj, params) == ref.find_switch(traj, params)
    assert st.episode_strategies(traj, params) == ref.episode_strategies(traj, params)


def test_evaluation_games_carry_labels_and_the_same_T():
    P, E = parse_policy("pure-pursuit:400"), parse_policy("random")
    T, cap = play_episodes(UNEQUAL, P, E, 8, seed=3)
    T2, cap2, bits = play_episodes(UNEQUAL, P, E, 8, seed=3, labels=True)
    assert np.array_equal(T, T2) and np.array_equal(cap, cap2)
    for k in range(8):
        stored = play_episode(UNEQUAL, P, E, seed=3, episode=k, trajectory=True)
        assert bits[k] == _reference_bits(stored.trajectory, UNEQUAL)


def test_training_games_are_labelled_as_their_stored_trajectories():
    params = SHORT
    state = LearnerState.uniform(feature_scale(params).shape[0])
    played = train_episodes(params, "pursuer", state, parse_policy("straight"), range(12), seed=4, key=(0, 1),
                            record=lambda k: True)
    assert len(played.trajectories) == 12 and np.all(played.labels >= 0)
    for (k, T, _, rows), bits in zip(played.trajectories, played.labels):
        assert bits == _reference_bits(rows, params)
    assert np.any(played.labels > 0)


def test_episode_log_of_a_run_carries_the_labels_of_its_stored_games(tmp_path):
    params = SHORT
    d = train_run(params, tmp_path, run=0, seed=3, phases=2, episodes_per_phase=6, progress=False,
                  checkpoint_every=3, trajectory_every=2, trajectory_last=0)
    log = pd.read_parquet(runs.episodes_path(d))
    assert list(log.columns) == list(runs.EPISODE_COLUMNS)
    assert (log["labels"] >= 0).all()
    for b, name in enumerate(LABELS):
        assert (log[name].to_numpy(bool) == ((log["labels"].to_numpy() >> b) & 1 == 1)).all()
    data = runs.load_run(d)
    assert data.trajectories
    for tr in data.trajectories:
        row = log[(log.phase == tr.phase) & (log.episode == tr.episode)].iloc[0]
        assert row["labels"] == _reference_bits(tr.data, params)


def test_teams_are_not_labelled():
    params = SHORT.with_overrides(["game.n_pursuers=2"])
    res = play_episode(params, parse_policy("random"), parse_policy("random"), seed=0, labels=True)
    assert res.labels == UNLABELLED
    state = LearnerState.uniform(feature_scale(params).shape[0])
    played = train_episodes(params, "pursuer", state, parse_policy("random"), range(2), seed=0)
    assert np.all(played.labels == UNLABELLED)
    table = runs.episode_table(0, 2, runs.Checkpoint(2, {}, played.T, played.captured, played.labels), 100)
    assert table.column("mirroring").null_count == 2


def test_a_checkpoint_written_before_labels_reads_as_unlabelled(tmp_path):
    params = SHORT
    plan = runs.RunPlan(run=0, seed=3, phases=1, episodes_per_phase=3, checkpoint_every=3, trajectory_every=3,
                        trajectory_last=0)
    d = runs.run_dir(tmp_path, 0)
    zero = {"xi": np.zeros((3, 13)), "v": np.zeros(13), "w": np.zeros((3, 13))}
    ckpt = runs.Checkpoint(3, {r: dict(zero) for r in runs.ROLES}, np.array([5, 6, 7]), np.array([1, 0, 1], bool),
                           np.array([1, 0, 3]))
    runs.write_checkpoint(d, ckpt, params, plan)
    assert np.array_equal(runs.read_checkpoint(d, params, plan).labels, [1, 0, 3])
    with np.load(runs.checkpoint_path(d)) as z:
        arrays = {k: z[k] for k in z.files if k not in ("labels", "checksum", "format")}
    np.savez(runs.checkpoint_path(d), format=np.array(runs.CHECKPOINT_FORMAT),
             checksum=np.array(runs.array_checksum(arrays)), **arrays)
    old = runs.read_checkpoint(d, params, plan)
    assert np.array_equal(old.T, [5, 6, 7]) and np.array_equal(old.labels, [UNLABELLED] * 3)


def test_replayed_training_games_are_the_games_of_the_run(tmp_path):
    """A run that kept every trajectory and one that kept few: replaying the second gives the first's
    rows (to the float32 of a stored trajectory) and the logged T, captured and labels."""
    params = SHORT
    every = train_run(params, tmp_path / "every", run=0, seed=6, phases=2, episodes_per_phase=5, progress=False,
                      checkpoint_every=2, trajectory_every=1, trajectory_last=0)
    few = train_run(params, tmp_path / "few", run=0, seed=6, phases=2, episodes_per_phase=5, progress=False,
                    checkpoint_every=2, trajectory_every=5, trajectory_last=0)
    kept = {(t.phase, t.episode): t.data for t in runs.load_run(every).trajectories}
    log = pd.read_parquet(runs.episodes_path(few)).set_index(["phase", "episode"])
    for phase in (1, 2):
        for k, T, cap, rows in replay_games(few, phase, [1, 3]):
            assert np.array_equal(rows.astype(np.float32), kept[(phase, k)].astype(np.float32))  # stored as float32
            assert T == log.loc[(phase, k), "T"] and cap == log.loc[(phase, k), "captured"]
            assert label_bits(st.episode_strategies(rows, params)) == log.loc[(phase, k), "labels"]
    with pytest.raises(HydrotheoryError, match="episodes in 0..4"):
        replay_games(few, 1, [5])


def test_logged_candidates_follow_the_panel_rules():
    bit = {name: 1 << b for b, name in enumerate(LABELS)}
    rows = [(0, 2, 7, bit[st.DEFENSE], False), (0, 2, 3, bit[st.DEFENSE] | bit[st.TWIRLING], False),
            (1, 4, 9, bit[st.DEFENSE], True), (0, 1, 2, bit[st.TAILGATING] | bit[st.DEFENSE], True),
            (0, 2, 1200, bit[st.DEFENSE], False), (1, 2, 5, -1, False)]
    log = pd.DataFrame(rows, columns=["run", "phase", "episode", "labels", "captured"])
    # (h): the evader wins with the defense and does not twirl; (e): the pursuer wins tailgating a defense
    assert logged_candidates(log, {"h"}, limit=1000) == {(0, 2): [7]}
    assert logged_candidates(log, {"e"}, limit=1000) == {(0, 1): [2]}
    assert logged_candidates(log, {"h"}, limit=5) == {}
    assert logged_candidates(log, {"h", "e"}, limit=2000, per_panel=3) == {(0, 1): [2], (0, 2): [7, 1200]}


@settings(max_examples=300, deadline=None)
@given(hs.lists(hs.booleans(), max_size=200), hs.integers(1, 12), hs.integers(0, 6))
def test_run_spans_equal_the_reference_runs(mask, min_len, max_gap):
    """The kernel's single pass against the oracle's steps-then-merge-then-drop."""
    got = run_spans(np.array(mask, dtype=np.bool_), min_len, max_gap)
    assert [tuple(map(int, r)) for r in got] == ref._runs(np.array(mask, dtype=bool), min_len, max_gap)


def test_the_label_row_cos_sigma_is_the_cosine_of_the_bearing_sum_in_sympy():
    """cos(Phi_e + Phi_p) from the bearings' definition (Fig. 1d) equals the dot-product form of
    :func:`hydrotheory.sim.step.label_row`, for any separation and headings."""
    import sympy as sp
    r, alpha, th_p, th_e = sp.symbols("r alpha theta_p theta_e", real=True)
    dx, dy = r * sp.cos(alpha), r * sp.sin(alpha)
    Phi_e = alpha - th_p                        # atan2(dy, dx) - theta_p
    Phi_p = alpha + sp.pi - th_e                # atan2(-dy, -dx) - theta_e, up to 2 pi
    cp, s_p, ce, se = sp.cos(th_p), sp.sin(th_p), sp.cos(th_e), sp.sin(th_e)
    row = -((dx**2 - dy**2) * (cp * ce - s_p * se) + 2 * dx * dy * (cp * se + s_p * ce)) / r**2
    assert sp.simplify(sp.expand_trig(row - sp.cos(Phi_e + Phi_p))) == 0
    assert sp.simplify(sp.expand_trig((dx * cp + dy * s_p) / r - sp.cos(Phi_e))) == 0
    assert sp.simplify(sp.expand_trig(-(dx * ce + dy * se) / r - sp.cos(Phi_p))) == 0


@settings(max_examples=200, deadline=None)
@given(xy=hs.lists(hs.floats(-5, 5), min_size=4, max_size=4), th=hs.lists(hs.floats(-40, 40), min_size=2, max_size=2),
       a=hs.integers(-1, 2))
def test_label_rows_agree_with_the_bearings_and_with_the_trajectory(xy, th, a):
    from hydrotheory.physics.geometry import bearing_angle
    from hydrotheory.sim.step import LABEL_COLUMNS, label_row, label_rows_of
    x_p, y_p, x_e, y_e = xy
    if np.hypot(x_e - x_p, y_e - y_p) < 1e-3:
        return
    out = np.empty(len(LABEL_COLUMNS))
    label_row(out, 0.7, x_p, y_p, th[0], x_e, y_e, th[1], float(a))
    Phi_e = bearing_angle(x_p, y_p, th[0], x_e, y_e)
    Phi_p = bearing_angle(x_e, y_e, th[1], x_p, y_p)
    col = dict(zip(LABEL_COLUMNS, out))
    assert np.isclose(col["cos_Phi_e"], np.cos(Phi_e), atol=1e-12)
    assert np.isclose(col["cos_Phi_p"], np.cos(Phi_p), atol=1e-12)
    assert np.isclose(col["cos_Sigma"], np.cos(Phi_e + Phi_p), atol=1e-12)
    assert np.isclose(col["R"], np.hypot(x_e - x_p, y_e - y_p), rtol=1e-14)
    assert (col["t"], col["x_e"], col["y_e"], col["theta_e"], col["action_e"]) == (0.7, x_e, y_e, th[1], float(a))
    traj = np.array([[0.7, x_p, y_p, th[0], x_e, y_e, th[1], 0.0, 0.0, 0.0, 2.0, float(a)]])
    assert np.array_equal(label_rows_of(traj, 1)[0], out)      # a stored trajectory: the same bits
