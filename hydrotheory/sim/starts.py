"""Checks of a game's start and of its end, outside the compiled kernels.

A start is a place in the fluid: every swimmer inside it (above a plane wall, inside the arena,
by the hard-wall margin Rc/2 that :mod:`hydrotheory.sim.step` keeps) and no two swimmers closer
than the capture radius Rc -- a pursuer and an evader within Rc would be a capture before the
game, and two teammates within Rc overlap the hard core (at one point the core's push and every
flow are 0/0, and the game is NaN from the first step).

A random start of teams is drawn again from the same stream until it is such a place
(:func:`clear_start`): an evader's random direction may land it within Rc of another swimmer.
The paper's pair, R0 > Rc apart and inside the fluid by the parameters' own checks, keeps its
first draw and its bits.

An end is a result only if it is finite: a state that became non-finite is refused, not
reported as "not captured" (a NaN distance is never <= Rc).
"""
from __future__ import annotations

import numpy as np

from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.params import Params

__all__ = ["swimmer_names", "start_problem", "check_start", "clear_start", "START_TRIES", "check_finite_end"]

#: Draws of a random team start before :func:`clear_start` gives up.
START_TRIES = 1000


def swimmer_names(n_pursuers: int, n_evaders: int) -> list[str]:
    """Names as in the trajectory columns: ``pursuer``/``evader`` for the pair, ``p0, p1, ..., e0``."""
    if n_pursuers == 1 and n_evaders == 1:
        return ["pursuer", "evader"]
    return [f"p{i}" for i in range(n_pursuers)] + [f"e{j}" for j in range(n_evaders)]


def start_problem(params: Params, start, n_pursuers: int | None = None) -> str | None:
    """What is wrong with ``start`` ((N, 3) or flat x, y, theta per swimmer, pursuers first), in
    words, or None.  The first fault found is named: a non-finite number, a swimmer outside the
    fluid, then the closest pair of swimmers nearer than Rc (opponents at Rc count as captured).
    ``n_pursuers``: how many of the (N, 3) start's swimmers are pursuers, for a start of other team
    sizes than ``params.game``'s (default: the game's teams, N = ``n_pursuers + n_evaders``)."""
    g = params.game
    st = np.asarray(start, dtype=np.float64)
    n_p = g.n_pursuers if n_pursuers is None else n_pursuers
    n = len(st) if n_pursuers is not None else g.n_pursuers + g.n_evaders
    st = st.reshape(n, 3)
    names = swimmer_names(n_p, n - n_p)
    Rc = params.Rc
    for i in range(n):
        if not np.isfinite(st[i]).all():
            return f"{names[i]} starts at a non-finite state {tuple(st[i].tolist())}"
    if g.wall == "plane":
        low = int(np.argmin(st[:, 1]))
        if st[low, 1] < 0.5 * Rc:
            return (f"{names[low]} starts at y = {st[low, 1]:g}, outside the fluid: with game.wall = plane every "
                    f"swimmer starts at least Rc/2 = {0.5 * Rc:g} above the wall")
    if params.arena.enabled:
        r = np.hypot(st[:, 0], st[:, 1])
        far, r_max = int(np.argmax(r)), params.arena.radius - 0.5 * Rc
        if r[far] > r_max:
            return (f"{names[far]} starts at distance {r[far]:g} from the centre, outside the fluid: with "
                    f"arena.radius = {params.arena.radius:g} every swimmer starts within {r_max:g} (Rc/2 inside)")
    d = np.hypot(st[:, None, 0] - st[None, :, 0], st[:, None, 1] - st[None, :, 1])
    team = np.arange(n) < n_p
    opponents = team[:, None] != team[None, :]
    bad = np.triu(np.where(opponents, d <= Rc, d < Rc), 1)
    if not bad.any():
        return None
    i, j = np.unravel_index(np.argmin(np.where(bad, d, np.inf)), d.shape)
    kind = "are opponents within the capture radius" if opponents[i, j] else "are teammates inside the hard core"
    rule = "more than" if opponents[i, j] else "at least"
    return (f"{names[i]} and {names[j]} start {d[i, j]:g} apart and {kind}: every two swimmers start {rule} "
            f"Rc = {Rc:g} apart")


def check_start(params: Params, start, where: str = "--init") -> None:
    """Refuse a start that :func:`start_problem` finds fault with, in one line beginning ``where``."""
    problem = start_problem(params, start)
    if problem is not None:
        raise HydrotheoryError(f"{where}: {problem}")


def clear_start(params: Params, draw, n_pursuers: int, tries: int = START_TRIES) -> np.ndarray:
    """The first of ``draw()``, ``draw()``, ... ((N, 3) random starts, pursuers first, each drawn
    from the caller's stream) that :func:`start_problem` accepts; after ``tries`` draws, a one-line
    refusal naming the team sizes, Rc and the last fault.  A pair (N = 2) is returned at its first
    draw unchecked: its swimmers stand R0 > Rc apart, inside the fluid (the parameters' checks)."""
    st = draw()
    if len(st) == 2:
        return st
    for _ in range(tries - 1):
        problem = start_problem(params, st, n_pursuers)
        if problem is None:
            return st
        st = draw()
    problem = start_problem(params, st, n_pursuers)
    if problem is None:
        return st
    n_e = len(st) - n_pursuers
    raise HydrotheoryError(f"no random start of {n_pursuers} pursuer(s) and {n_e} evader(s) in {tries} draws keeps "
                           f"every two swimmers Rc = {params.Rc:g} apart (the last: {problem}); choose fewer "
                           "swimmers or a smaller game.Rc_over_R0")


def check_finite_end(final_state, n_pursuers: int = 1, n_evaders: int = 1, T=None, trajectory=None,
                     what: str = "the game") -> None:
    """Refuse the end of a game (flat or (N, 3) final state, its duration T and, when recorded, its
    trajectory rows ``t, x, y, theta per swimmer, ...``) unless finite, naming the first swimmer whose
    state is not and the decision: the first non-finite row of the trajectory, else T."""
    n = n_pursuers + n_evaders
    st = np.asarray(final_state, dtype=np.float64).reshape(n, 3)
    bad = ~np.isfinite(st).all(axis=1)
    if not bad.any():
        return
    who, when = int(np.argmax(bad)), f" by decision {int(T)}" if T is not None else ""
    if trajectory is not None and len(trajectory):
        rows = ~np.isfinite(np.asarray(trajectory)[:, 1:1 + 3 * n].reshape(len(trajectory), n, 3)).all(axis=2)
        if rows.any():
            k = int(np.argmax(rows.any(axis=1)))
            who, when = int(np.argmax(rows[k])), f" at decision {k}"
    name = swimmer_names(n_pursuers, n_evaders)[who]
    raise HydrotheoryError(f"{what} produced a non-finite state of {name}{when}; nothing is reported or written "
                           "(a start or parameters the checks missed: please report the command line)")
