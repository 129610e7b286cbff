"""The zero-sum meta-game solver on matrix games whose answers are known by hand."""
import numpy as np
import pytest

from hydrotheory.analysis.metagame import best_response_values, nash_conv, solve_zero_sum
from hydrotheory.core.errors import HydrotheoryError


def test_rock_paper_scissors_is_uniform_with_value_zero():
    # row pays column: +1 when the row loses (rows minimise)
    A = np.array([[0, 1, -1], [-1, 0, 1], [1, -1, 0]], dtype=float)
    sol = solve_zero_sum(A)
    assert sol.value == pytest.approx(0.0, abs=1e-12)
    assert sol.row_mixture == pytest.approx(np.full(3, 1 / 3), abs=1e-9)
    assert sol.col_mixture == pytest.approx(np.full(3, 1 / 3), abs=1e-9)
    assert sol.row_regret == pytest.approx(np.zeros(3), abs=1e-9)
    assert sol.col_regret == pytest.approx(np.zeros(3), abs=1e-9)


def test_weighted_rock_paper_scissors():
    # a skew-symmetric game has value 0 and its Nash mixture spans the kernel of A: A p = 0 gives
    # 2 p1 = p2 and 2 p0 = p2, so p = q = (1, 1, 2) / 4
    A = np.array([[0, 2, -1], [-2, 0, 1], [1, -1, 0]], dtype=float)
    sol = solve_zero_sum(A)
    assert sol.value == pytest.approx(0.0, abs=1e-12)
    assert sol.row_mixture == pytest.approx([0.25, 0.25, 0.5], abs=1e-9)
    assert sol.col_mixture == pytest.approx([0.25, 0.25, 0.5], abs=1e-9)


def test_dominated_row_gets_no_weight():
    # matching pennies (value 1/2 in 0/1 payoffs) plus a row that pays more than row 0 everywhere
    A = np.array([[1.0, 0.0], [0.0, 1.0], [1.2, 0.3]])
    sol = solve_zero_sum(A)
    assert sol.value == pytest.approx(0.5)
    assert sol.row_mixture == pytest.approx([0.5, 0.5, 0.0], abs=1e-9)
    assert sol.col_mixture == pytest.approx([0.5, 0.5], abs=1e-9)
    # regret of the dominated row against q* = (1/2, 1/2): 0.75 - 0.5
    assert sol.row_regret == pytest.approx([0.0, 0.0, 0.25], abs=1e-9)


def test_pure_saddle_point():
    # entry (0, 1) = 6 is the largest of its row and the smallest of its column
    A = np.array([[1.0, 6.0, 3.0], [5.0, 8.0, 4.0], [2.0, 7.0, 0.0]])
    # row minimises its max: row maxima 6, 8, 7; column maximises its min: column minima 1, 6, 0
    sol = solve_zero_sum(A)
    assert sol.value == pytest.approx(6.0)
    assert sol.row_mixture == pytest.approx([1.0, 0.0, 0.0])
    assert sol.col_mixture == pytest.approx([0.0, 1.0, 0.0])
    assert sol.col_regret == pytest.approx([5.0, 0.0, 3.0])     # v - (p*^T A)_j = 6 - (1, 6, 3)
    assert sol.row_regret == pytest.approx([0.0, 2.0, 1.0])     # (A q*)_i - v = (6, 8, 7) - 6


def test_non_square_game_solved_by_hand():
    # p = (x, 1 - x) pays the columns 3 - 2x, 4x, 5 - 3x; max is 4x or 5 - 3x, equal at x = 5/7;
    # column 0 is dominated for the maximiser by column 2; (A q)_0 = (A q)_1 gives q = (0, 3/7, 4/7)
    A = np.array([[1.0, 4.0, 2.0], [3.0, 0.0, 5.0]])
    sol = solve_zero_sum(A)
    assert sol.value == pytest.approx(20 / 7)
    assert sol.row_mixture == pytest.approx([5 / 7, 2 / 7])
    assert sol.col_mixture == pytest.approx([0.0, 3 / 7, 4 / 7], abs=1e-9)
    assert sol.col_regret[0] == pytest.approx(20 / 7 - (5 / 7 + 6 / 7))


def test_single_row_or_column():
    sol = solve_zero_sum([[0.3, 0.9, 0.5]])
    assert sol.value == pytest.approx(0.9) and sol.col_mixture == pytest.approx([0, 1, 0])
    sol = solve_zero_sum([[0.3], [0.9], [0.5]])
    assert sol.value == pytest.approx(0.3) and sol.row_mixture == pytest.approx([1, 0, 0])


@pytest.mark.parametrize("seed", range(5))
def test_minimax_conditions_on_random_games(seed):
    """Neither side gains by a pure deviation: max_j p*A <= v <= min_i A q* (the definition of a Nash)."""
    rng = np.random.default_rng(seed)
    A = rng.random((rng.integers(2, 9), rng.integers(2, 9)))
    sol = solve_zero_sum(A)
    by_col, by_row = best_response_values(A, sol.row_mixture, sol.col_mixture)
    assert by_col.max() <= sol.value + 1e-9 and by_row.min() >= sol.value - 1e-9
    assert sol.row_mixture.sum() == pytest.approx(1.0) and (sol.row_mixture >= 0).all()
    assert nash_conv(A, sol.row_mixture, sol.col_mixture) == pytest.approx(0.0, abs=1e-9)
    # shifting and scaling the payoffs moves the value the same way and keeps the mixtures optimal
    shifted = solve_zero_sum(3.0 * A + 2.0)
    assert shifted.value == pytest.approx(3.0 * sol.value + 2.0)


def test_nash_conv_of_a_pure_profile():
    A = np.array([[0, 1, -1], [-1, 0, 1], [1, -1, 0]], dtype=float)
    # both play rock: the column gains 1 by paper, the row gains 1 by paper too
    assert nash_conv(A, [1, 0, 0], [1, 0, 0]) == pytest.approx(2.0)


@pytest.mark.parametrize("bad", [[], [[np.nan, 1.0]], np.zeros((2, 2, 2))])
def test_bad_matrices_are_refused(bad):
    with pytest.raises(HydrotheoryError):
        solve_zero_sum(bad)
