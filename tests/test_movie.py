"""Movies (``hydrotheory movie``; data :mod:`hydrotheory.analysis.movie_frames`, drawing
:mod:`hydrotheory.figures.movie`, files :mod:`hydrotheory.reproduce.movies`): frames of reference as rigid
motions, the number of frames written, the evader fixed at the origin heading up in its own frame,
refusal of bad input with nothing written."""
import json
import math

import numpy as np
import pandas as pd
import pytest
from PIL import Image

from hydrotheory.cli import main
from hydrotheory.agents.policies import save_policy
from hydrotheory.core.params import Params
from hydrotheory.analysis import movie_frames as frames
from hydrotheory.core import media
from hydrotheory.figures import movie, style
from hydrotheory.physics.geometry import body_frame
from hydrotheory.reproduce.movies import paper_movies
from hydrotheory.learning import runs
from hydrotheory.sim.game import TRAJECTORY_COLUMNS

#: Drawing and the gallery's sources, not physics: the slow tier (make test-all).
pytestmark = pytest.mark.slow


def tiny_trajectory(n=40, seed=3):
    """A made-up game of ``n`` rows in the trajectory's columns: the evader swims on an arc, the
    pursuer heads at it from behind; R and the bearings are computed here, independently of the sim."""
    rng = np.random.default_rng(seed)
    t = 0.1 * np.arange(n)
    th_e = 0.4 + 0.3 * t + 0.05 * rng.standard_normal(n)
    x_e, y_e = 0.6 + np.cumsum(0.01 * np.cos(th_e)), 0.2 + np.cumsum(0.01 * np.sin(th_e))
    x_p, y_p = 0.5 * x_e * (1 - t / t[-1] / 2), 0.4 * y_e
    th_p = np.arctan2(y_e - y_p, x_e - x_p)
    R = np.hypot(x_e - x_p, y_e - y_p)
    phi_e = np.arctan2(y_e - y_p, x_e - x_p) - th_p
    phi_p = np.arctan2(y_p - y_e, x_p - x_e) - th_e
    return np.column_stack([t, x_p, y_p, th_p, x_e, y_e, th_e, R, phi_e, phi_p,
                            rng.integers(0, 3, n), rng.integers(0, 3, n)]).astype(float)


def write_csv(path, traj):
    df = pd.DataFrame(traj, columns=list(TRAJECTORY_COLUMNS))
    df.to_csv(path, index=False)
    return path


def wrap(a):
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


# -- frames of reference ------------------------------------------------------------------------------
def test_body_frame_of_a_worked_example():
    # evader at (1, 2) heading east; a pursuer one unit north of it, heading north: in the evader's
    # frame (heading up) the pursuer is one unit to its left, heading left
    x, y, th = body_frame(1.0, 3.0, math.pi / 2, 1.0, 2.0, 0.0)
    assert (x, y) == pytest.approx((-1.0, 0.0), abs=1e-12)
    assert wrap(th - math.pi) == pytest.approx(0.0, abs=1e-12)


def test_evader_frame_keeps_the_evader_at_the_origin_heading_up():
    traj = tiny_trajectory()
    c = frames.frame_coordinates(traj, "evader")
    assert np.allclose(c["evader"][:, :2], 0.0, atol=1e-12)
    assert np.allclose(wrap(c["evader"][:, 2] - np.pi / 2), 0.0, atol=1e-12)
    p = c["pursuer"]
    # a rigid motion: the distance is R; the pursuer sits at bearing Phi_p from the evader's heading (up)
    assert np.allclose(np.hypot(p[:, 0], p[:, 1]), traj[:, 7], rtol=1e-12)
    assert np.allclose(wrap(np.arctan2(p[:, 1], p[:, 0]) - (np.pi / 2 + traj[:, 9])), 0.0, atol=1e-9)
    # relative heading Theta = theta_p - theta_e survives the turn
    assert np.allclose(wrap(p[:, 2] - np.pi / 2 - (traj[:, 3] - traj[:, 6])), 0.0, atol=1e-12)


def test_pursuer_frame_and_lab_frame():
    traj = tiny_trajectory()
    c = frames.frame_coordinates(traj, "pursuer")
    assert np.allclose(c["pursuer"][:, :2], 0.0, atol=1e-12)
    e = c["evader"]
    assert np.allclose(wrap(np.arctan2(e[:, 1], e[:, 0]) - (np.pi / 2 + traj[:, 8])), 0.0, atol=1e-9)
    lab = frames.frame_coordinates(traj, "lab")
    assert np.array_equal(lab["pursuer"], traj[:, 1:4]) and np.array_equal(lab["evader"], traj[:, 4:7])


def test_frame_indices_subsample_evenly_with_both_ends():
    assert list(frames.frame_indices(5, 10)) == [0, 1, 2, 3, 4]
    idx = frames.frame_indices(5001, 200)
    assert len(idx) == 200 and idx[0] == 0 and idx[-1] == 5000 and np.all(np.diff(idx) > 0)


# -- the command ----------------------------------------------------------------------------------------
def gif_frames(path):
    with Image.open(path) as im:
        return im.n_frames, im.size


@pytest.mark.parametrize("frame", ["lab", "evader"])
def test_movie_of_a_stored_trajectory_has_the_expected_frames(tmp_path, capsys, frame):
    src = write_csv(tmp_path / "t.csv", tiny_trajectory(40))
    out = tmp_path / f"m_{frame}.gif"
    assert main(["movie", str(src), "--frame", frame, "--frames", "12", "--out", str(out)]) == 0
    assert gif_frames(out) == (12, (400, 400))
    assert "12 frames" in capsys.readouterr().out
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["t.csv", out.name])   # no temporary left


def test_short_trajectory_gives_one_frame_per_row_without_background(tmp_path):
    src = write_csv(tmp_path / "t.csv", tiny_trajectory(7))
    out = tmp_path / "m.gif"
    assert main(["movie", str(src), "--frame", "pursuer", "--field", "none", "--out", str(out)]) == 0
    assert gif_frames(out)[0] == 7


def test_mp4_without_ffmpeg_becomes_a_gif_and_says_so(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(media.animation.FFMpegWriter, "isAvailable", classmethod(lambda cls: False))
    src = write_csv(tmp_path / "t.csv", tiny_trajectory(6))
    assert main(["movie", str(src), "--field", "none", "--out", str(tmp_path / "m.mp4")]) == 0
    err = capsys.readouterr().err
    assert err.strip().count("\n") == 0 and "ffmpeg is not on the path" in err and "m.gif" in err
    assert gif_frames(tmp_path / "m.gif")[0] == 6 and not (tmp_path / "m.mp4").exists()


@pytest.mark.skipif(not media.animation.FFMpegWriter.isAvailable(), reason="ffmpeg not on the path")
def test_mp4_with_ffmpeg(tmp_path):
    src = write_csv(tmp_path / "t.csv", tiny_trajectory(10))
    out = tmp_path / "m.mp4"
    assert main(["movie", str(src), "--field", "none", "--out", str(out)]) == 0
    assert out.read_bytes()[4:8] == b"ftyp"


def test_bad_input_is_one_line_and_writes_nothing(tmp_path, capsys):
    src = write_csv(tmp_path / "t.csv", tiny_trajectory(5))
    teams = tmp_path / "teams.csv"
    teams.write_text("t,x_p0,y_p0\n0,0,0\n")
    out = tmp_path / "m.gif"
    cases = [
        ([str(tmp_path / "missing.csv"), "--out", str(out)], "does not exist"),
        ([str(src), "--episode", "1", "--out", str(out)], "out of range"),
        ([str(src), "--frame", "sideways", "--out", str(out)], "--frame must be one of"),
        ([str(src), "--out", str(tmp_path / "m.avi")], ".mp4 or .gif"),
        ([str(src), "--frames", "1", "--out", str(out)], "--frames"),
        ([str(src), "--out", str(src / "m.gif")], "is not a folder"),
        ([str(teams), "--out", str(out)], "one pursuer and one evader"),
        ([str(tmp_path), "--out", str(out)], "no manifest"),
    ]
    for args, words in cases:
        assert main(["movie", *args]) == 2, args
        err = capsys.readouterr().err.strip()
        assert err.count("\n") == 0 and words in err, (args, err)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.csv", "teams.csv"]


# -- a training run directory ------------------------------------------------------------------------------
def fake_run(tmp_path, episodes=(0, 4)):
    """A run directory holding only what the movie reads: the manifest (short games), stored
    trajectories, and phase 1's policies."""
    d = tmp_path / "run0"
    plan = runs.RunPlan(run=0, seed=1, phases=2, episodes_per_phase=5, trajectory_every=4, trajectory_last=1)
    (d / "trajectories").mkdir(parents=True)
    manifest = runs.new_manifest(Params().with_overrides(["game.Tmax_over_T0=0.3"]), plan)
    for role in runs.ROLES:
        save_policy(runs.policy_path(d, 1, role), np.zeros((3, 13)), role=np.array(role))
    (d / "manifest.json").write_text(json.dumps(manifest))
    traj = tiny_trajectory(9)
    for phase in (1, 2):
        for ep in episodes:
            runs.write_trajectories(d, phase, [(ep, len(traj) - 1, True, traj)])
    return d


def test_stored_episode_of_a_run(tmp_path, capsys):
    d = fake_run(tmp_path)
    out = tmp_path / "m.gif"
    assert main(["movie", str(d), "--episode", "4", "--phase", "2", "--field", "none", "--out", str(out)]) == 0
    assert gif_frames(out)[0] == 9
    for args, words in ((["--episode", "4"], "choose one with --phase"), (["--episode", "2", "--phase", "1"],
                        "was not stored"), (["--episode", "7"], "--episode must be"), ([], "--episode N"),
                        (["--episode", "0", "--phase", "3"], "--phase must be")):
        assert main(["movie", str(d), *args, "--out", str(tmp_path / "x.gif")]) == 2
        assert words in capsys.readouterr().err
    assert not (tmp_path / "x.gif").exists()


def test_replay_of_a_run_phase_is_a_fresh_game_of_its_policies(tmp_path, capsys):
    d = fake_run(tmp_path)
    out = tmp_path / "r.gif"
    assert main(["movie", str(d), "--phase", "1", "--episode", "0", "--replay", "7", "--field", "none",
                 "--out", str(out)]) == 0
    assert gif_frames(out)[0] == 31          # 30 decisions of tau = 0.01 T0, start included
    assert main(["movie", str(d), "--phase", "2", "--episode", "0", "--replay", "7", "--out", str(out)]) == 2
    assert "no pursuer policy for phase 2" in capsys.readouterr().err


# -- the paper's movies 1-3 ----------------------------------------------------------------------------------
class Summary:
    def caption(self):
        return "run1 ph2 ep4"


def test_paper_movies_write_each_movie_and_a_still(tmp_path):
    traj = tiny_trajectory(30)
    picks = {"h": (Summary(), traj), "e": None, "f": (Summary(), traj), "k": None}
    done = paper_movies(tmp_path, picks, Params(), suffix=".gif", max_frames=5)
    assert done["movie3_evader_induced_switch"] is None
    for stem in ("movie1_defense", "movie2_answer_to_defense"):
        assert done[stem]["frames"] == 5 and gif_frames(done[stem]["path"])[0] == 5
        with Image.open(done[stem]["still"]) as im:
            assert im.size == (4 * style.DPI, 4 * style.DPI)


def test_saved_figures_are_at_the_style_resolution(tmp_path):
    fig = style.figure("one")
    fig.add_subplot().plot([0, 1], [0, 1])
    png = [p for p in style.save(fig, tmp_path / "f") if p.endswith(".png")][0]
    with Image.open(png) as im:
        assert im.info["dpi"] == pytest.approx((style.DPI, style.DPI), abs=0.01)


def test_evader_frame_trail_of_a_turning_evader_is_a_continuous_arc():
    """The evader turns in place by 0.6 rad per decision, the pursuer sits still at distance R: in the
    evader's frame the pursuer goes round a circle of radius R.  The trail follows the circle in small
    steps (a drawing through the stored rows alone would be chords of 0.6 rad)."""
    n, R, turn = 12, 0.8, 0.6
    traj = np.zeros((n, 12))
    traj[:, 0] = 0.01 * np.arange(n)
    traj[:, 1], traj[:, 3] = R, math.pi
    traj[:, 6] = (turn * np.arange(n) + math.pi) % (2 * math.pi) - math.pi       # stored wrapped
    traj[:, 7] = R
    scene = movie._Scene(frames.movie_data(traj, Params(), "evader", None), Params(),
                         movie.MovieSpec(frame="evader", field="none"))
    try:
        scene.show(n - 1)
        trail = next(a for a in scene.ax.lines if a.get_gid() == "trail:pursuer")
        x, y = map(np.asarray, trail.get_data())
    finally:
        scene.close()
    assert len(x) == (n - 1) * frames.TRAIL_SUBSTEPS + 1
    np.testing.assert_allclose(np.hypot(x, y), R, rtol=1e-12)
    steps = np.abs(np.diff(np.unwrap(np.arctan2(y, x))))
    np.testing.assert_allclose(steps, turn / frames.TRAIL_SUBSTEPS, rtol=1e-9)
    np.testing.assert_allclose(frames.between_decisions(traj)[:: frames.TRAIL_SUBSTEPS, :6][:, [0, 1, 2, 4, 5]],
                               traj[:, [0, 1, 2, 4, 5]])
