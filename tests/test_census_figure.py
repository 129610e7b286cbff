"""Census bars and the cross-play heat map draw what they are given."""
import numpy as np
import pandas as pd
import pytest

from hydrotheory.analysis.census import CENSUS_COLUMNS, EVADER_CATEGORIES, PURSUER_CATEGORIES, training_census
from hydrotheory.learning.runs import EPISODE_COLUMNS
from hydrotheory.sim.recognisers import LABELS
from hydrotheory.figures import census as fc


def _census():
    rows = []
    for member, role, cats, shares, won in (
            ("run0/phase01", "pursuer", PURSUER_CATEGORIES, (0.5, 0.2, 0.1, 0.2), (0.4, 0.2, 0.0, 0.0)),
            ("run0/phase02", "evader", EVADER_CATEGORIES, (0.0, 0.3, 0.6, 0.1), (0.0, 0.1, 0.6, 0.0)),
            ("br:mirroring", "evader", EVADER_CATEGORIES, (0.0, 1.0, 0.0, 0.0), (0.0, 0.7, 0.0, 0.0))):
        for c, s, w in zip(cats, shares, won):
            rows.append({"member": member, "role": role, "group": "g", "opponent": "x", "episodes": 10,
                         "category": c, "share": s, "won_share": w})
    return pd.DataFrame(rows, columns=list(CENSUS_COLUMNS))


def test_bars_stack_to_the_shares_with_won_parts_solid():
    fig = fc.census_bars(_census())
    pursuer_ax, evader_ax = fig.axes[:2]
    bars = [(b.get_x() + b.get_width() / 2, b.get_y(), b.get_height(), b.get_alpha()) for b in evader_ax.patches]
    top = {}
    for x, y, h, _ in bars:
        top[round(x)] = max(top.get(round(x), 0.0), y + h)
    assert top == {0: pytest.approx(1.0), 1: pytest.approx(1.0)}
    # br:mirroring (second bar): linear escape 0.7 won (solid) then 0.3 lost (light)
    lin = [(y, h, a) for x, y, h, a in bars if round(x) == 1 and h > 0]
    assert lin == [(0.0, pytest.approx(0.7), None), (pytest.approx(0.7), pytest.approx(0.3), fc._LOST_ALPHA)]
    assert [t.get_text() for t in evader_ax.get_xticklabels()] == ["run0/phase02", "br:mirroring"]
    assert len(pursuer_ax.patches) == 2 * len(PURSUER_CATEGORIES)


def test_heatmap_shows_the_matrix_and_both_mixtures():
    matrix = pd.DataFrame([[0.1, 0.9], [0.5, 0.6], [0.7, 0.2]], index=["a", "b", "c"], columns=["x", "y"])
    fig = fc.crossplay_heatmap(matrix, {"a": 0.25, "c": 0.75}, {"x": 1.0}, value=0.4)
    heat, side, below = fig.axes[:3]
    assert np.array_equal(heat.images[0].get_array(), matrix.to_numpy())
    assert [b.get_width() for b in side.patches] == [0.25, 0.0, 0.75]
    assert [b.get_height() for b in below.patches] == [1.0, 0.0]
    assert "0.400" in heat.get_title()


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="census needs"):
        fc.census_bars(pd.DataFrame())
    matrix = pd.DataFrame([[0.1, 0.9]], index=["a"], columns=["x", "y"])
    with pytest.raises(ValueError, match="do not fit"):
        fc.crossplay_heatmap(matrix, [1.0, 0.0], [1.0, 0.0])


def _log():
    """Two runs, two phases, labels set by hand: run 0 phase 1 has 3 mirroring games (2 captured)
    and 1 other; phase 2 (evader) has 2 twirling wins and 2 linear escapes (1 won)."""
    rows = []
    spec = {(1, 1): [("mirroring", True), ("mirroring", True), ("mirroring", False), (None, False)],
            (1, 2): [("twirling", False), ("twirling", False), ("linear_escape", True), ("linear_escape", False)]}
    for run in (0, 1):
        for (_, phase), games in spec.items():
            for k, (label, cap) in enumerate(games):
                bits = 0 if label is None else 1 << LABELS.index(label)
                row = dict(run=run, phase=phase, learner="pursuer" if phase == 1 else "evader", episode=k,
                           T=10, T_over_Tmax=0.1, captured=cap, labels=bits)
                row.update({name: bool(bits >> b & 1) for b, name in enumerate(LABELS)})
                rows.append(row)
    return pd.DataFrame(rows, columns=list(EPISODE_COLUMNS))


def test_training_census_counts_the_learner_categories_of_every_game():
    table = training_census(_log())
    one = table[(table.run == 0) & (table.phase == 1)].set_index("category")
    assert one.loc["mirroring", "share"] == 0.75 and one.loc["mirroring", "won_share"] == 0.5
    assert one.loc["other", "share"] == 0.25 and one.loc["other", "won_share"] == 0.0
    two = table[(table.run == 1) & (table.phase == 2)].set_index("category")
    assert two.loc["twirling", "won_share"] == 0.5 and two.loc["linear escape", "share"] == 0.5
    assert two.loc["linear escape", "won_share"] == 0.25
    last = training_census(_log(), last=1)
    assert last[(last.run == 0) & (last.phase == 1)].set_index("category").loc["other", "share"] == 1.0


def test_unlabelled_phases_are_left_out_of_the_training_census():
    log = _log()
    log.loc[(log.run == 1) & (log.phase == 2), "labels"] = -1
    table = training_census(log)
    assert set(zip(table.run, table.phase)) == {(0, 1), (0, 2), (1, 1)}


def test_training_census_bars_stack_each_phase_to_one():
    fig = fc.training_census_bars(training_census(_log()))
    assert len(fig.axes) == 2
    tops = {}
    for b in fig.axes[0].patches:
        x = round(b.get_x() + b.get_width() / 2)
        tops[x] = max(tops.get(x, 0.0), b.get_y() + b.get_height())
    assert tops == {1: pytest.approx(1.0), 2: pytest.approx(1.0)}
    with pytest.raises(ValueError, match="training census"):
        fc.training_census_bars(pd.DataFrame())
