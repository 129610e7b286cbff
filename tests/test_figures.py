"""Figure functions render from small data and carry the right panels and data.

Angles drawn are checked against an independent atan2 computation, the flow
of Fig. 1(a) against the paper's Eq. (A5) typed here in its trigonometric form,
and Table I against the definitions of the paper's Table I.
"""
import math

import matplotlib
import numpy as np
import pytest
from matplotlib.collections import LineCollection, QuadMesh
from matplotlib.patches import Arc, Circle

from conftest import pair_rows
from hydrotheory.figures import style
from hydrotheory.analysis.designed_games import GALLERY_LAYOUT
from hydrotheory.analysis.model_games import arena_flow, model_flow, sketch_game
from hydrotheory.analysis.switching import tail_to_mirror_switch
from hydrotheory.figures.fig1_model import fig1_model
from hydrotheory.figures.fig2_gallery import fig2_gallery, panel_title, title_room
from hydrotheory.figures.fig3_switching import bearing_sum_shifted, fig3_switching
from hydrotheory.physics.fields import dipole_flow_grid
from hydrotheory.physics.geometry import angle_sketch, trajectory_sketch
from hydrotheory.figures.fig5_angles import fig5_angles
from hydrotheory.analysis.gallery_picker import EpisodeSummary
from hydrotheory.figures.tracks import bar_length, fading_cmap
from hydrotheory.core.params import Params
from hydrotheory.analysis.tables import REFERENCE_OBSERVATIONS, feature_rows, table1_latex, table1_markdown

#: Drawing and the gallery's sources, not physics: the slow tier (make test-all).
pytestmark = pytest.mark.slow

SHORT = Params().with_overrides(["game.Tmax_over_T0=2"])


def wrap(a):
    return math.pi - (math.pi - a) % (2 * math.pi)


def arcs(ax):
    return {p.get_gid()[len("angle:"):]: p for p in ax.patches if isinstance(p, Arc)
            and (p.get_gid() or "").startswith("angle:")}


def span_deg(arc):
    return arc.theta2 - arc.theta1


def panel(fig, letter):
    every = list(fig.axes) + [child for ax in fig.axes for child in ax.child_axes]  # insets too
    found = [ax for ax in every if ax.get_gid() == f"panel:{letter}"]
    assert len(found) == 1, letter
    return found[0]


@pytest.fixture(scope="module")
def game():
    return sketch_game(SHORT, seed=0, candidates=3)


# -- Fig. 1 -------------------------------------------------------------------------------------
@pytest.mark.parametrize("D", [0.03, -0.03])
def test_flow_grid_is_eq_A5_and_pusher_pushes_out_along_axis(D):
    X, Y, U, V, W = dipole_flow_grid(D, theta=0.3, n=21)
    r, phi = np.hypot(X, Y), np.arctan2(Y, X)
    r[r == 0] = np.nan
    amp = D / r * np.cos(2 * phi - 2 * 0.3)
    ok = ~np.isnan(U)
    np.testing.assert_allclose(U[ok], (amp * np.cos(phi))[ok], rtol=1e-10, atol=1e-13)
    np.testing.assert_allclose(V[ok], (amp * np.sin(phi))[ok], rtol=1e-10, atol=1e-13)
    np.testing.assert_allclose(W[ok], (2 * D / r**2 * np.sin(2 * phi - 0.6))[ok], rtol=1e-10, atol=1e-13)
    # Along the swimming axis a pusher (D > 0) pushes fluid out, a puller draws it in.
    radial = dipole_flow_grid(D, theta=0.0, n=21)
    i = 10
    assert np.all(np.sign(radial[2][i, 12:] * radial[0][i, 12:]) == np.sign(D))


def test_fig1_panels_and_data(game):
    k, res = game
    fig = fig1_model(SHORT, res.trajectory, model_flow(SHORT), trajectory_sketch(res.trajectory))
    a, b, c, d = (panel(fig, x) for x in "abcd")
    assert any(isinstance(m, QuadMesh) and m.get_gid() == "vorticity" for m in a.collections)
    tracks = {lc.get_gid(): lc for lc in b.collections if isinstance(lc, LineCollection)}
    traj = res.trajectory
    seg = tracks["track:pursuer"].get_segments()
    np.testing.assert_allclose(np.vstack([seg[0][:1], [s[1] for s in seg]]), traj[:, 1:3])
    # R0 marked between the starting positions; Rc a circle of the capture radius.
    r0 = [ln for ln in b.lines if ln.get_gid() == "R0"][0]
    xs, ys = r0.get_data()
    assert math.hypot(xs[1] - xs[0], ys[1] - ys[0]) == pytest.approx(SHORT.game.R0)
    rc = [p for p in b.patches if isinstance(p, Circle) and p.get_gid() == "Rc"][0]
    assert rc.get_radius() == pytest.approx(SHORT.Rc)
    # (c) heading angles from the x axis, (d) bearings: spans equal atan2 on the drawn state.
    drawn = {p.get_gid(): p.center for ax in (c, d) for p in ax.patches if isinstance(p, Circle)}
    (xp, yp), (xe, ye) = drawn["swimmer:p"], drawn["swimmer:e"]
    ang_c, ang_d = arcs(c), arcs(d)
    assert set(ang_c) == {"theta_p", "theta_e"} and set(ang_d) == {"Phi_e", "Phi_p"}
    for name in ("theta_p", "theta_e"):
        arc = ang_c[name]
        assert min(abs(arc.theta1), abs(arc.theta2)) == pytest.approx(0.0, abs=1e-9)  # from the x axis
    theta_p = math.radians(ang_c["theta_p"].theta1 + ang_c["theta_p"].theta2)  # one of them is 0
    theta_e = math.radians(ang_c["theta_e"].theta1 + ang_c["theta_e"].theta2)
    assert span_deg(ang_d["Phi_e"]) == pytest.approx(abs(math.degrees(wrap(math.atan2(ye - yp, xe - xp) - theta_p))))
    assert span_deg(ang_d["Phi_p"]) == pytest.approx(abs(math.degrees(wrap(math.atan2(yp - ye, xp - xe) - theta_e))))
    matplotlib.pyplot.close(fig)


def test_fig5_angles_match_independent_geometry():
    state = (0.3, -0.2, 2.0, 1.1, 0.4, -1.2)
    fig = fig5_angles(angle_sketch(state))
    a, b = panel(fig, "a"), panel(fig, "b")
    xp, yp, tp, xe, ye, te = state
    phi_e = math.atan2(ye - yp, xe - xp)
    want = {"phi_e": wrap(phi_e), "phi_p": wrap(phi_e + math.pi), "Theta_e": wrap(te - tp),
            "Theta_p": wrap(tp - te)}
    got = {**arcs(a), **arcs(b)}
    assert set(got) == set(want)
    for name, value in want.items():
        assert span_deg(got[name]) == pytest.approx(abs(math.degrees(value))), name
    # Theta_e is measured at the evader from the pursuer's heading.
    assert math.radians(got["Theta_e"].theta1) in (pytest.approx(tp), pytest.approx(tp + wrap(te - tp)))
    matplotlib.pyplot.close(fig)


def test_tracks_fade_from_light_to_dark():
    cmap = fading_cmap(style.PURSUER)
    early, late = np.array(cmap(0.0)[:3]), np.array(cmap(1.0)[:3])
    assert early.sum() > late.sum()


def _vorticity_bar(ax):
    bars = [c for c in ax.child_axes if c.get_gid() == "colorbar:vorticity"]
    assert len(bars) == 1, ax.get_gid()
    return bars[0]


def _flow_panels_have_their_colour_bar(fig, ax):
    """The flow panel's colour bar shows its own vorticity mesh, inside the figure, clear of other panels."""
    mesh = next(c for c in ax.collections if c.get_gid() == "vorticity")
    cax = _vorticity_bar(ax)
    bar = cax._colorbar
    assert bar.mappable is mesh and bar.norm is mesh.norm
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    box = cax.get_window_extent(renderer)
    assert fig.bbox.x0 <= box.x0 and box.x1 <= fig.bbox.x1
    for other in fig.axes:
        if other is not ax and other.get_visible():
            o = other.get_window_extent(renderer)
            assert box.x1 <= o.x0 or box.x0 >= o.x1 or box.y1 <= o.y0 or box.y0 >= o.y1, other.get_gid()


def test_fig1a_flow_has_a_vorticity_colour_bar(game):
    k, res = game
    fig = fig1_model(SHORT, res.trajectory, model_flow(SHORT), trajectory_sketch(res.trajectory))
    _flow_panels_have_their_colour_bar(fig, panel(fig, "a"))
    matplotlib.pyplot.close(fig)


def test_arena_flow_panel_has_a_vorticity_colour_bar():
    import pandas as pd

    from hydrotheory.agents.policies import random_policy
    from hydrotheory.figures.arena import arena_figure
    from hydrotheory.sim.game import play_episode

    p = Params().with_overrides(["pursuer.D=0.05", "evader.D=-0.02", "arena.radius=2", "game.Tmax_over_T0=1"])
    traj = play_episode(p, random_policy(), random_policy(), seed=1, trajectory=True).trajectory
    rows = pd.DataFrame([{"task": "random_pursuer_phase", "replicate": 0, "game.wall": "none", "T_over_Tmax": 0.5,
                          "arena.radius": 2.0}])
    fig = arena_figure(rows, p, arena_flow(p), traj)
    _flow_panels_have_their_colour_bar(fig, panel(fig, "b"))
    matplotlib.pyplot.close(fig)


# -- Fig. 2(b)-(m) ------------------------------------------------------------------------------
def test_gallery_panels(game):
    k, res = game
    s = EpisodeSummary(1, 2, 42, True, 0.1, {"mirroring": 1.0})
    fig = fig2_gallery({"b": (s, res.trajectory), "k": (s, res.trajectory)}, GALLERY_LAYOUT)
    for letter in "bcdefghijklm":
        ax = panel(fig, letter)
        texts = {t.get_gid(): t.get_text() for t in ax.texts}
        if letter in "bk":
            gids = {c.get_gid() for c in ax.collections}
            assert {"track:pursuer", "track:evader"} <= gids
            assert texts["caption"] == "run1 ph2 ep42"   # run index 1 is the folder run1
            assert any(getattr(art, "get_gid", lambda: None)() == "unit-bar" for art in ax.artists)
            lc = [c for c in ax.collections if c.get_gid() == "track:evader"][0]
            assert np.all(np.diff(lc.get_array()) > 0)  # colour follows time
        else:
            assert "empty" in texts
    matplotlib.pyplot.close(fig)


def test_gallery_panels_keep_their_shape_titles_and_unit_bar_inside(game):
    """A long title wraps instead of narrowing its panel; a short track still leaves room for the bar."""
    k, res = game
    s = EpisodeSummary(1, 2, 42, True, 0.1, {"mirroring": 1.0})
    small = res.trajectory.copy()
    small[:, [1, 2, 4, 5]] = 0.05 * small[:, [1, 2, 4, 5]]          # a track far shorter than the bar
    long = EpisodeSummary(1, 2, 42, True, 0.1, {"mirroring": 1.0}, source="evader's best response to "
                          "pure-pursuit:400, game 7")
    fig = fig2_gallery({"b": (s, small), "i": (long, res.trajectory)}, GALLERY_LAYOUT)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    visible = [ax for ax in fig.axes if ax.get_visible()]
    rows = sorted({round(ax.get_window_extent(renderer).y0) for ax in visible})
    for ax in visible:
        box = ax.get_window_extent(renderer)
        assert 0.6 < box.height / box.width < 1.7, ax.get_gid()
        title = panel_title(ax).get_window_extent(renderer)
        assert title.x1 <= title_room(ax, fig, renderer) <= fig.bbox.x1, ax.get_gid()
        above = [o.get_window_extent(renderer) for o in visible if o.get_window_extent(renderer).y0 > box.y1]
        assert all(title.y1 <= o.y0 for o in above) and title.y1 <= fig.bbox.y1, ax.get_gid()
    assert len(rows) == 2 and "\n" in panel_title(panel(fig, "i")).get_text()      # the long one wrapped
    for letter in "bi":
        ax = panel(fig, letter)
        bar = next(a for a in ax.artists if a.get_gid() == "unit-bar").get_window_extent(renderer)
        box = ax.get_window_extent(renderer)
        assert box.x0 <= bar.x0 and bar.x1 <= box.x1 and box.y0 <= bar.y0 and bar.y1 <= box.y1, letter
    matplotlib.pyplot.close(fig)


def test_bar_length_is_a_round_number_of_a_tenth_to_a_quarter_of_the_view():
    for span in np.geomspace(1e-3, 1e4, 97):
        L = bar_length(span)
        mantissa = L / 10.0 ** math.floor(math.log10(L) + 1e-12)
        assert round(mantissa, 9) in (1.0, 2.0, 5.0), (span, L)
        assert span / 10 < L <= span / 4 * (1 + 1e-9), (span, L)
    with pytest.raises(ValueError):
        bar_length(0.0)


def _bar_width(bar) -> float:
    """Length in data units of an AnchoredSizeBar (its rectangle)."""
    return bar.size_bar.get_children()[0].get_width()


def test_gallery_scale_bar_is_sized_to_its_view(game):
    k, res = game
    s = EpisodeSummary(1, 2, 42, True, 0.1, {"mirroring": 1.0})
    big = res.trajectory.copy()
    big[:, [1, 2, 4, 5]] = 20.0 * big[:, [1, 2, 4, 5]]          # a track 20 times longer: the bar follows
    fig = fig2_gallery({"b": (s, res.trajectory), "c": (s, big)}, GALLERY_LAYOUT)
    fig.canvas.draw()
    widths = {}
    for letter in "bc":
        ax = panel(fig, letter)
        bar = next(a for a in ax.artists if a.get_gid() == "unit-bar")
        (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
        view = min(x1 - x0, y1 - y0)
        widths[letter] = _bar_width(bar)
        assert view / 10 < widths[letter] <= view / 2, (letter, widths[letter], view)   # never a few pixels
    assert widths["c"] >= 5 * widths["b"]
    matplotlib.pyplot.close(fig)


def test_twirling_panel_zooms_on_the_trap(game):
    k, res = game
    traj = res.trajectory
    a, b = len(traj) // 3, len(traj) // 3 + 10
    s = EpisodeSummary(0, 2, 4, False, 1.0, {"twirling": 0.5}, spans={"twirling": (a, b)})
    fig = fig2_gallery({"l": (s, traj), "b": (s, traj)}, GALLERY_LAYOUT)
    fig.canvas.draw()
    zoomed, whole = panel(fig, "l"), panel(fig, "b")
    rows = traj[max(0, a - 5):b + 6]
    (x0, x1), (y0, y1) = zoomed.get_xlim(), zoomed.get_ylim()
    for xc, yc in ((1, 2), (4, 5)):
        assert np.all((x0 <= rows[:, xc]) & (rows[:, xc] <= x1) & (y0 <= rows[:, yc]) & (rows[:, yc] <= y1))
    span = lambda ax: min(np.ptp(ax.get_xlim()), np.ptp(ax.get_ylim()))
    assert span(zoomed) < span(whole)
    caption = next(t for t in zoomed.texts if (t.get_gid() or "").startswith("caption")).get_text()
    assert f"decisions {max(0, a - 5)}-{b + 5}" in caption.replace("\n", " ")
    matplotlib.pyplot.close(fig)


def test_twirling_zoom_stays_within_the_game(game):
    """A trap that runs to the game's end zooms to its last row, not past it; one that spans the
    whole game is no zoom (the whole game is drawn and no zoom is claimed)."""
    k, res = game
    traj = res.trajectory
    last = len(traj) - 1
    to_end = EpisodeSummary(0, 2, 4, False, 1.0, {"twirling": 0.5}, spans={"twirling": (last - 20, last)})
    whole = EpisodeSummary(0, 2, 4, False, 1.0, {"twirling": 0.5}, spans={"twirling": (0, last)})
    fig = fig2_gallery({"l": (to_end, traj), "m": (whole, traj)}, GALLERY_LAYOUT)
    fig.canvas.draw()
    caption = lambda letter: next(t for t in panel(fig, letter).texts  # noqa: E731
                                  if (t.get_gid() or "").startswith("caption")).get_text().replace("\n", " ")
    assert f"decisions {last - 25}-{last})" in caption("l")
    assert "zoom" not in caption("m")
    matplotlib.pyplot.close(fig)


def test_gallery_captions_stay_inside_their_panels(game):
    k, res = game
    long = EpisodeSummary(0, 2, 4, False, 1.0, {"linear_escape": 1.0},
                          source="evader's best response to pure-pursuit:400 against the phase-3 pursuer, game 12")
    fig = fig2_gallery({letter: (long, res.trajectory) for letter in "bcdefghijklm"}, GALLERY_LAYOUT)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    for ax in fig.axes:
        if not ax.get_visible():
            continue
        box = ax.get_window_extent(renderer)
        for t in ax.texts:
            if (t.get_gid() or "").startswith("caption"):
                ext = t.get_window_extent(renderer)
                assert box.x0 <= ext.x0 and ext.x1 <= box.x1 and ext.y1 <= box.y1, ax.get_gid()
    matplotlib.pyplot.close(fig)


# -- Fig. 3 -------------------------------------------------------------------------------------
def switching_trajectory(params, n=400):
    """Bearings held at tailgating (sum pi) then mirroring (sum 0), the pursuer placed to match."""
    k = np.arange(n + 1)
    zero = np.zeros(n + 1)
    x_e = np.linspace(1.0, 0.5, n + 1)
    Phi_p = np.vectorize(wrap)(np.where(k < n // 2, math.pi - 0.3, -0.3))
    return pair_rows(k * params.tau, (x_e, zero, zero), x_e, zero + 0.3, Phi_p, (zero, zero))


def test_fig3_bearing_sum_and_switch():
    params = Params()
    traj = switching_trajectory(params)
    sw = tail_to_mirror_switch(traj, params)
    assert sw is not None and sw.before == "tailgating" and sw.after == "mirroring"
    fig = fig3_switching(traj, params, sw)
    a = panel(fig, "a")
    line = [ln for ln in a.lines if ln.get_gid() == "bearing-sum"][0]
    x, y = line.get_data()
    np.testing.assert_allclose(x, traj[:, 0] / params.Tmax)
    np.testing.assert_allclose(y[:10], math.pi)
    np.testing.assert_allclose(y[-10:], 0.0, atol=1e-12)
    vline = [ln for ln in a.lines if ln.get_gid() == "switch"][0]
    assert vline.get_xdata()[0] == pytest.approx(sw.t / params.Tmax)
    assert bearing_sum_shifted(traj).min() > -math.pi / 2
    assert panel(fig, "b") is not None
    matplotlib.pyplot.close(fig)


# -- Table I ------------------------------------------------------------------------------------
def table1_reference(mu):
    """Table I of the paper applied to REFERENCE_OBSERVATIONS (memory starts at the first value)."""
    F = None
    for omega, rhat, gamma in REFERENCE_OBSERVATIONS:
        inst = [rhat, math.sin(gamma), math.cos(gamma), math.sin(2 * gamma), math.cos(2 * gamma), omega]
        mem = inst if F is None else [(1 - mu) * F[6 + i] + mu * F[i] for i in range(6)]
        F = inst + mem + [1.0]
    return F


@pytest.mark.parametrize("mu", [0.3, 0.0, 1.0])
def test_table1_rows_follow_the_paper(mu):
    rows = feature_rows(mu)
    assert [r["i"] for r in rows] == list(range(1, 14))
    np.testing.assert_allclose([r["value"] for r in rows], table1_reference(mu), rtol=1e-12)
    md = table1_markdown(mu)
    assert md.count("\n| ") == 14  # header + 13 rows
    assert r"\cos 2\gamma" in md and r"\mathcal{F}_{13}(o_t) = 1" in md
    tex = table1_latex(mu)
    assert tex.count(r"\\") >= 14 and tex.count("{") == tex.count("}")
    assert tex.count(r"\begin{tabular}") == tex.count(r"\end{tabular}") == 1


def test_table1_refuses_bad_mu():
    from hydrotheory.core.errors import HydrotheoryError

    with pytest.raises(HydrotheoryError, match="features.mu"):
        table1_markdown(1.5)


def test_save_is_deterministic(tmp_path, game):
    k, res = game
    fig = fig1_model(SHORT, res.trajectory, model_flow(SHORT), trajectory_sketch(res.trajectory))
    style.save(fig, tmp_path / "a")
    style.save(fig, tmp_path / "b")
    assert (tmp_path / "a.png").read_bytes() == (tmp_path / "b.png").read_bytes()
    assert (tmp_path / "a.pdf").read_bytes() == (tmp_path / "b.pdf").read_bytes()
    matplotlib.pyplot.close(fig)


def test_a_small_size_figure_states_its_size_on_the_figure():
    fig = style.figure("one")
    fig.add_subplot(1, 1, 1).plot([0, 1], [0, 1])
    style.state_size(fig, "size: 2 runs x 2 phases x 40 episodes")
    found = [t for t in fig.texts if t.get_text() == "size: 2 runs x 2 phases x 40 episodes"]
    assert len(found) == 1
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    text, axes = found[0].get_window_extent(renderer), fig.axes[0].get_window_extent(renderer)
    assert text.y1 <= axes.y0                       # under the panel, not over the data
    matplotlib.pyplot.close(fig)
