"""Shared fixtures: the paper's parameters and an independent reference integrator."""
import contextlib
import io
import math

import matplotlib.pyplot as plt
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from hydrotheory import cli
from hydrotheory.core.params import Params


@pytest.fixture
def params():
    return Params()


@pytest.fixture(autouse=True)
def _close_figures():
    """Every test leaves no pyplot figure open behind it (they pile up across the suite)."""
    yield
    plt.close("all")


#: Pursuer and evader made different in every parameter a formula can mix up (speeds differ in the
#: paper already): exchanging their roles anywhere changes a result.
UNEQUAL = ["pursuer.D=0.05", "evader.D=0.02", "pursuer.varpi=2.5"]


@pytest.fixture(params=["paper", "unequal"])
def roles(request):
    """The paper's parameters, then unequal dipoles and turning rates."""
    return Params() if request.param == "paper" else Params().with_overrides(UNEQUAL)


def pair_rows(t, evader, R, Phi_e, Phi_p, actions):
    """A pair's trajectory with the evader's path ``evader`` (x, y, theta) and the pursuer placed
    and turned so that the separation is R and the bearings are Phi_e and Phi_p (Fig. 1d); the R
    and bearing columns computed from the state as the game loop records them."""
    x_e, y_e, th_e = evader
    a = th_e + Phi_p                                  # direction from the evader to the pursuer
    x_p, y_p = x_e + R * np.cos(a), y_e + R * np.sin(a)
    th_p = a + np.pi - Phi_e
    dx, dy = x_e - x_p, y_e - y_p
    wrap = lambda q: np.arctan2(np.sin(q), np.cos(q))   # noqa: E731
    return np.column_stack([t, x_p, y_p, th_p, x_e, y_e, th_e, np.hypot(dx, dy),
                            wrap(np.arctan2(dy, dx) - th_p), wrap(np.arctan2(-dy, -dx) - th_e), actions[0], actions[1]])


def run_cli(*argv):
    """``hydrotheory ARGV`` in this process: (exit code, what it wrote to stderr)."""
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        rc = cli.main(list(argv))
    return rc, err.getvalue()


def reference_rhs(y, Om_p, Om_e, p: Params):
    """Eqs. (1)-(2) in the paper's trigonometric form (A5, A7), independent of the kernels."""
    xp, yp, tp, xe, ye, te = y
    R = math.hypot(xe - xp, ye - yp)
    phi_p = math.atan2(yp - ye, xp - xe)   # direction of x_p - x_e
    phi_e = phi_p + math.pi
    Dp, De = p.pursuer.D, p.evader.D
    u_at_p = De / R * math.cos(2 * phi_p - 2 * te)
    u_at_e = Dp / R * math.cos(2 * phi_e - 2 * tp)
    w_at_p = 2 * De / R**2 * math.sin(2 * phi_p - 2 * te)
    w_at_e = 2 * Dp / R**2 * math.sin(2 * phi_e - 2 * tp)
    return [p.pursuer.v * math.cos(tp) + u_at_p * math.cos(phi_p),
            p.pursuer.v * math.sin(tp) + u_at_p * math.sin(phi_p),
            Om_p + 0.5 * w_at_p,
            p.evader.v * math.cos(te) + u_at_e * math.cos(phi_e),
            p.evader.v * math.sin(te) + u_at_e * math.sin(phi_e),
            Om_e + 0.5 * w_at_e]


def reference_trajectory(s0, actions_p, actions_e, p: Params, rtol=1e-11, atol=1e-12):
    """DOP853 decision by decision with an event at R = Rc; returns (states, captured)."""
    s = np.array(s0, dtype=float)
    rates_p = (0.0, p.pursuer.varpi, -p.pursuer.varpi)
    rates_e = (0.0, p.evader.varpi, -p.evader.varpi)
    out = [s.copy()]

    def contact(t, y, *args):
        return math.hypot(y[3] - y[0], y[4] - y[1]) - p.Rc
    contact.terminal = True

    for a_p, a_e in zip(actions_p, actions_e):
        sol = solve_ivp(lambda t, y: reference_rhs(y, rates_p[a_p], rates_e[a_e], p), (0.0, p.tau), s,
                        method="DOP853", rtol=rtol, atol=atol, events=contact)
        s = sol.y[:, -1]
        out.append(s.copy())
        if sol.status == 1:
            return np.array(out), True
    return np.array(out), False


def pair_stepper(p: Params):
    """``step(s, a_p, a_e, rng) -> captured``: the step kernel on the paper's flat state, in place."""
    from hydrotheory.agents.policies import random_policy
    from hydrotheory.physics.dynamics import new_work
    from hydrotheory.sim.game import game_of
    from hydrotheory.sim.step import advance

    game = game_of(p, [random_policy(), random_policy()])
    work, target = new_work(2), np.array([1, 0], dtype=np.int64)

    def step(s, a_p, a_e, rng):
        alive = np.ones(2, dtype=np.int64)
        actions = np.array([a_p, a_e], dtype=np.int64)
        return advance(s.reshape(2, 3), alive, actions, game.table, game.consts, game.seats, 0, target, work,
                       rng, np.zeros((0, 12))) > 0
    return step


def pair_rates(y, Om_p, Om_e, p: Params):
    """Eqs. (1)-(2) for the pair from the compiled N-swimmer rates (physics.dynamics.rates)."""
    from hydrotheory.physics.dynamics import rates, swimmer_table
    from hydrotheory.physics.flows import FREE

    y = np.asarray(y, dtype=float).reshape(2, 3)
    out = np.zeros((3, 2))
    rates(y[:, 0].copy(), y[:, 1].copy(), np.cos(y[:, 2]), np.sin(y[:, 2]), np.ones(2, dtype=np.int64),
          swimmer_table(p), np.array([Om_p, Om_e]), (float(FREE), 0.0), out, 0)
    return out.T.reshape(6)
