"""Figure functions: Fig. 4 (pure-pursuit scan) and the reduced-model comparison."""
import numpy as np
import pandas as pd
import pytest
from matplotlib.figure import Figure

from hydrotheory.analysis import reduced_model as producer
from hydrotheory.analysis.baseline import best_persistency
from hydrotheory.figures.fig4_pure_pursuit import fig4_pure_pursuit_scan
from hydrotheory.figures import reduced_model as rm

SCAN = pd.DataFrame({"N_p": [400, 1, 50, 5000], "episodes": 10, "mean_T_over_Tmax": [0.39, 0.8, 0.6, 0.5],
                     "sem": [0.01, 0.02, 0.015, 0.012], "capture_fraction": [0.7, 0.3, 0.4, 0.5]})


def horizontal_levels(ax):
    return sorted(float(l.get_ydata()[0]) for l in ax.get_lines() if len(set(l.get_ydata())) == 1
                  and len(l.get_ydata()) == 2)


def test_fig4_points_error_bars_minimum_and_learned_line():
    fig = fig4_pure_pursuit_scan(SCAN, learned=(0.16, 0.01), best=best_persistency(SCAN))
    assert isinstance(fig, Figure)
    ax = fig.axes[0]
    pts = [l for l in ax.get_lines() if len(l.get_xdata()) == 4][0]
    assert list(pts.get_xdata()) == [1, 50, 400, 5000]                 # sorted by N_p
    assert np.allclose(pts.get_ydata(), [0.8, 0.6, 0.39, 0.5])
    caps = ax.containers[0].lines[2][0].get_segments()                   # error bars: y +- sem
    assert np.allclose(sorted(s[1, 1] - s[0, 1] for s in caps), sorted(2 * SCAN["sem"]))
    assert horizontal_levels(ax) == pytest.approx([0.16, 0.39])
    assert ax.get_xscale() == "log"
    assert "400" in " ".join(t.get_text() for t in ax.get_legend().get_texts())


def test_fig4_without_learned_and_bad_input():
    ax = fig4_pure_pursuit_scan(SCAN, best=best_persistency(SCAN)).axes[0]
    assert horizontal_levels(ax) == pytest.approx([0.39])
    with pytest.raises(ValueError, match="sem"):
        fig4_pure_pursuit_scan(SCAN.drop(columns="sem"), best=best_persistency(SCAN))


def test_reduced_model_figure_draws_its_data(params):
    data = producer.reduced_comparison_data(params, seed=1)
    assert set(data["no_flow"].columns) >= {"t", "R_full", "R_paper", "R_dipole", "Phi_full"}
    # without flows Eqs. (6)-(7) are the full dynamics; with them they are not
    nf, fl = data["no_flow"], data["flow"]
    assert np.max(np.abs(nf.R_full - nf.R_paper)) < 1e-6
    assert np.max(np.abs(fl.R_full - fl.R_dipole)) < 1e-6 < np.max(np.abs(fl.R_full - fl.R_paper))
    fig = rm.fig_reduced_model(data)
    assert len(fig.axes) == 4
    top_right = fig.axes[1]
    ys = [l.get_ydata() for l in top_right.get_lines()]
    assert np.allclose(ys[0], fl.R_full) and np.allclose(ys[1], fl.R_paper)


def test_first_passage_figure(params):
    p = params.with_overrides(["game.Tmax_over_T0=5"])
    data = producer.first_passage_data(p, n=20, seed=0)
    for case in ("v_p = v_e", "paper speeds"):
        for S in data[case].values():
            assert len(S) == p.max_decisions + 1 and S[0] == 1.0 and np.all(np.diff(S) <= 1e-12)
    # the reduced MC and the full simulation without flows are the same games
    c = data["v_p = v_e"]
    assert np.array_equal(c["reduced Eqs. (6)-(7), MC"], c["full simulation, $D=0$"])
    fig = rm.fig_first_passage(data)
    assert len(fig.axes) == 2 and len(fig.axes[0].get_lines()) == 4 and len(fig.axes[1].get_lines()) == 3
