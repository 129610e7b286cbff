"""Random team starts keep every two swimmers Rc apart: a faulty draw is drawn again.

An evader's random direction may land it within Rc of another swimmer (several evaders per
pursuer, or a pursuer of the circle in its way).  :func:`hydrotheory.sim.starts.clear_start`
draws again from the same stream until :func:`start_problem` accepts the start, a bounded number
of times; the paper's pair keeps its single draw, bit for bit, and the stream's position.
"""
from __future__ import annotations

import numpy as np
import pytest

from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.params import Params
from hydrotheory.sim import game
from hydrotheory.sim.starts import clear_start, start_problem

TEAMS = [["game.n_pursuers=2", "game.n_evaders=4"], ["game.n_pursuers=1", "game.n_evaders=6"],
         ["game.n_pursuers=3", "game.n_evaders=3", "game.Rc_over_R0=0.2"],
         ["game.n_pursuers=2", "game.n_evaders=3", "game.wall=plane"],
         ["game.n_pursuers=2", "game.n_evaders=3", "arena.radius=2"]]


def _geometry(p: Params, rng) -> np.ndarray:
    """One draw of the team geometry as :func:`hydrotheory.sim.game.team_start` documents it: the
    evaders' directions, every heading, the circle's turn; pursuers on a circle of radius R0/2, evader
    j R0 from pursuer j mod n_p; raised over a plane wall until the lowest swimmer is R0 above it."""
    n_p, n_e, R0 = p.game.n_pursuers, p.game.n_evaders, p.game.R0
    u = 2 * np.pi * rng.random(n_e + n_p + n_e)
    turn = 2 * np.pi * rng.random() if n_p > 1 else 0.0
    a = turn + 2 * np.pi * np.arange(n_p) / n_p
    pursuers = 0.5 * R0 * np.stack([np.cos(a), np.sin(a)], axis=1) if n_p > 1 else np.zeros((1, 2))
    evaders = pursuers[np.arange(n_e) % n_p] + R0 * np.stack([np.cos(u[:n_e]), np.sin(u[:n_e])], axis=1)
    st = np.column_stack([np.vstack([pursuers, evaders]), u[n_e:]])
    if p.game.wall == "plane":
        st[:, 1] += R0 - st[:, 1].min()
    return st


def _raw(p: Params, rng):
    return lambda: _geometry(p, rng)


def _min_gap(st, n_p):
    """The smallest distance between two swimmers, computed pair by pair."""
    return min(np.hypot(*(st[i, :2] - st[j, :2])) for i in range(len(st)) for j in range(i))


@pytest.mark.parametrize("sets", TEAMS)
def test_the_reference_geometry_is_the_game_s_draw(sets):
    p = Params().with_overrides(sets)
    g = p.game
    """(On the games whose first draw is good, which no redraw rule may change.)"""
    clean = 0
    for k in range(20):
        ref = _geometry(p, game.episode_rng(5, k))
        if start_problem(p, ref) is None:
            st = game.team_start(p, g.n_pursuers, g.n_evaders, game.episode_rng(5, k))
            np.testing.assert_allclose(st, ref, rtol=0, atol=1e-15)
            clean += 1
    assert clean >= 5


@pytest.mark.parametrize("sets", TEAMS)
def test_a_random_team_start_is_redrawn_until_every_two_swimmers_are_rc_apart(sets):
    p = Params().with_overrides(sets)
    n_p, redrawn = p.game.n_pursuers, 0
    for k in range(150):
        rng, ref = game.episode_rng(3, k), game.episode_rng(3, k)
        st = clear_start(p, _raw(p, rng), n_p)
        assert _min_gap(st, n_p) >= p.Rc and start_problem(p, st) is None
        first = _raw(p, ref)()
        draws = 1
        while _min_gap(first, n_p) < p.Rc or start_problem(p, first) is not None:   # the reference: draw on
            first, draws = _raw(p, ref)(), draws + 1
        np.testing.assert_allclose(st, first, rtol=0, atol=1e-15)   # the first good draw of the stream
        assert rng.random() == ref.random()                          # and the stream where it left it
        redrawn += draws > 1
    assert redrawn > 0, "no faulty first draw among these games: the test would not see the rule"


@pytest.mark.parametrize("sets", [[], ["game.wall=plane"], ["arena.radius=1.5"]])
def test_the_pair_keeps_its_single_draw(sets):
    p = Params().with_overrides(sets)
    for k in range(50):
        rng, ref = game.episode_rng(0, k), game.episode_rng(0, k)
        st = clear_start(p, _raw(p, rng), 1)
        np.testing.assert_array_equal(st, game.team_start(p, 1, 1, ref))        # the paper's draw, bit for bit
        assert rng.bit_generator.state == ref.bit_generator.state


def test_a_start_no_draw_can_clear_is_refused_in_one_line():
    p = Params().with_overrides(["game.n_pursuers=1", "game.n_evaders=40", "game.Rc_over_R0=0.2"])
    with pytest.raises(HydrotheoryError) as exc:
        clear_start(p, _raw(p, np.random.default_rng(0)), 1, tries=20)
    msg = str(exc.value)
    assert "\n" not in msg and "1 pursuer(s) and 40 evader(s) in 20 draws" in msg and "Rc = 0.2" in msg
    assert "apart" in msg and "game.Rc_over_R0" in msg


def test_start_problem_reads_the_team_sizes_given():
    """A start of other team sizes than the parameters' (an environment's own teams)."""
    p = Params()
    st = np.array([[0, 0, 0], [0.03, 0, 0], [1, 0, 0]], float)
    assert "p0 and p1" in start_problem(p, st, 2) and "inside the hard core" in start_problem(p, st, 2)
    assert "capture radius" in start_problem(p, st, 1)


@pytest.mark.parametrize("argv", [
    ["simulate", "--pursuer", "random", "--evader", "straight", "--episodes", "2", "--workers", "1", "--out", "{out}/o.csv"],
    ["train", "--runs", "1", "--phases", "1", "--episodes-per-phase", "2", "--workers", "1", "--out", "{out}/t"],
    ["baseline", "--np", "1,5", "--episodes", "2", "--workers", "1", "--out", "{out}/scan"],
])
def test_teams_no_start_can_seat_are_refused_before_any_output(tmp_path, capfd, argv):
    """Too many swimmers for Rc: one line before the progress bar (it came from the first game, after
    the bar and, for train, after --out was made)."""
    from hydrotheory.cli import main

    out = tmp_path / "out"
    crowded = ["--set", "game.Tmax_over_T0=0.5", "--set", "game.n_evaders=17", "--set", "game.Rc_over_R0=0.9"]
    assert main([a.format(out=out) for a in argv] + crowded) == 2
    err = capfd.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "no random start of 1 pursuer(s) and 17 evader(s)" in err, err
    assert not out.exists()
