"""Census bars and the cross-play heat map draw what they are given."""
import numpy as np
import pandas as pd
import pytest

from hydrotheory.analysis.census import CENSUS_COLUMNS, EVADER_CATEGORIES, PURSUER_CATEGORIES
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
