r"""The meta-game of a population: a two-player zero-sum matrix game solved by linear programming.

The pursuit-evasion game of Sec. II.A is zero sum: the pursuer's return is -T, the evader's +T.
Restricted to a finite population of policies it becomes a *meta-game* (the empirical game of
PSRO, Lanctot et al. 2017): the matrix :math:`A_{ij} = \langle T\rangle/T_{max}` of pursuer i
against evader j (a cross-play table, :mod:`hydrotheory.analysis.tournament`).  The pursuer
(row player) mixes its rows with :math:`p` to *minimise*, the evader (column player) mixes its
columns with :math:`q` to *maximise*; by von Neumann's minimax theorem

.. math::

    v = \min_p \max_q p^\top A q = \max_q \min_p p^\top A q ,

and a pair (p*, q*) reaching it is a Nash equilibrium of the meta-game.  Each side is one linear
program (Shoham & Leyton-Brown, *Multiagent Systems*, Sec. 4.1), here solved with
:func:`scipy.optimize.linprog` (HiGHS)::

    pursuer:  min_{p, u} u   s.t.  A^T p <= u 1,  1^T p = 1,  p >= 0
    evader:   max_{q, w} w   s.t.  A q   >= w 1,  1^T q = 1,  q >= 0

Two programs rather than one program and its duals, so that each mixture is an optimal vertex of
its own program and the test of the answer, u = w, is independent of the solver's duals.

**Regret** of a pure policy against the other side's Nash mixture (zero on the support of a
Nash mixture, positive off it; in units of Tmax, so in [0, 1])::

    pursuer i:  (A q*)_i - v        (how much longer its games last than the value)
    evader j:   v - (p*^T A)_j      (how much shorter)

**NashConv** of any profile (p, q) (OpenSpiel's ``nash_conv``; exploitability is half of it)
is the sum of both players' gains from deviating to a best response,
:math:`\max_j (p^\top A)_j - \min_i (A q)_i \ge 0`, zero exactly at a Nash equilibrium.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linprog

from hydrotheory.core.errors import HydrotheoryError

__all__ = ["MetaGameSolution", "solve_zero_sum", "nash_conv", "best_response_values"]

#: The two programs' optima must agree to this (they are equal in exact arithmetic).
VALUE_TOLERANCE = 1e-7


@dataclass(frozen=True)
class MetaGameSolution:
    """Value, Nash mixtures and regrets of a zero-sum matrix game (row player minimises)."""

    value: float                # v = min_p max_q p^T A q
    row_mixture: np.ndarray     # p*, shape (rows,): the pursuer's Nash mixture
    col_mixture: np.ndarray     # q*, shape (cols,): the evader's Nash mixture
    row_regret: np.ndarray      # (A q*)_i - v >= 0
    col_regret: np.ndarray      # v - (p*^T A)_j >= 0

    @property
    def support(self) -> tuple[np.ndarray, np.ndarray]:
        """Indices of the rows and columns played with positive weight."""
        return np.flatnonzero(self.row_mixture > 0), np.flatnonzero(self.col_mixture > 0)


def _check(matrix) -> np.ndarray:
    A = np.asarray(matrix, dtype=np.float64)
    if A.ndim != 2 or A.shape[0] < 1 or A.shape[1] < 1:
        raise HydrotheoryError(f"a matrix game needs a 2-d payoff matrix with at least one entry, got shape {A.shape}")
    if not np.all(np.isfinite(A)):
        raise HydrotheoryError("the payoff matrix has NaN or infinite entries")
    return A


def _minimiser(A: np.ndarray) -> tuple[np.ndarray, float]:
    """Row player's program: variables (p_1..p_m, u), minimise u with A^T p <= u."""
    m, n = A.shape
    c = np.r_[np.zeros(m), 1.0]
    A_ub = np.hstack([A.T, -np.ones((n, 1))])
    A_eq = np.r_[np.ones(m), 0.0].reshape(1, -1)
    res = linprog(c, A_ub=A_ub, b_ub=np.zeros(n), A_eq=A_eq, b_eq=[1.0],
                  bounds=[(0, None)] * m + [(None, None)], method="highs")
    if res.status != 0:
        raise HydrotheoryError(f"the meta-game linear program failed: {res.message}")
    return _clean(res.x[:m]), float(res.x[m])


def _clean(mixture: np.ndarray) -> np.ndarray:
    """Remove the solver's round-off: no negative weights, sum exactly one."""
    p = np.where(mixture > 1e-12, mixture, 0.0)
    return p / p.sum()


def solve_zero_sum(matrix) -> MetaGameSolution:
    """Solve the zero-sum game with payoff ``matrix`` (rows minimise, columns maximise) exactly.

    ``matrix[i, j]`` is what row i pays column j, e.g. <T>/Tmax of pursuer i against evader j.
    A game with several equilibria gets one of them (an optimal vertex of each program).
    """
    A = _check(matrix)
    p, u = _minimiser(A)
    q, neg_w = _minimiser(-A.T)     # the column player minimises -w over q with -A q <= -w
    w = -neg_w
    if abs(u - w) > VALUE_TOLERANCE * max(1.0, np.abs(A).max()):
        raise HydrotheoryError(f"the two meta-game programs disagree (min-max {u:.12g}, max-min {w:.12g})")
    value = 0.5 * (u + w)
    by_col, by_row = best_response_values(A, p, q)
    return MetaGameSolution(value, p, q, np.maximum(by_row - value, 0.0), np.maximum(value - by_col, 0.0))


def best_response_values(matrix, row_mixture, col_mixture) -> tuple[np.ndarray, np.ndarray]:
    """(p^T A per column, A q per row): each pure policy's payoff against the other side's mixture."""
    A = _check(matrix)
    p, q = np.asarray(row_mixture, dtype=np.float64), np.asarray(col_mixture, dtype=np.float64)
    if p.shape != (A.shape[0],) or q.shape != (A.shape[1],):
        raise HydrotheoryError(f"mixtures of shapes {p.shape}, {q.shape} do not fit a {A.shape} matrix")
    return p @ A, A @ q


def nash_conv(matrix, row_mixture, col_mixture) -> float:
    """max_j (p^T A)_j - min_i (A q)_i: both players' total gain from a best response (0 at a Nash)."""
    by_col, by_row = best_response_values(matrix, row_mixture, col_mixture)
    return float(by_col.max() - by_row.min())
