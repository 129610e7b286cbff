r"""Magnetic mirror descent (MMD): both learners in the same games, the actor pulled toward a magnet.

Sokota, D'Orazio, Kolter, Loizou, Lanctot, Mitliagkas, Brown & Kroer, "A unified approach to
reinforcement learning, quantal response equilibria, and two-player zero-sum games", ICLR 2023.
With the negative-entropy mirror map, MMD's step on a softmax policy pi = softmax(theta) with
action values q, step size eta, regularisation strength alpha and magnet rho is
``pi_{t+1} ∝ [pi_t rho^(eta alpha) exp(eta q)]^(1 / (1 + eta alpha))`` (the closed form of their
MMD step for the entropy regulariser); in logits,
``theta_{t+1} = (theta_t + eta q + eta alpha log rho) / (1 + eta alpha)``.  Its fixed point is
``theta* = log rho + q* / alpha``: the quantal response (logit QRE at temperature alpha)
relative to the magnet, to which simultaneous MMD converges in the last iterate in two-player
zero-sum games for small enough eta (their main convergence result).

Here the policy is the softmax-linear one of Sec. III.A with weights ``xi`` on the scaled features,
and ``q`` is the natural-gradient estimate ``w`` of :mod:`hydrotheory.learning.nac` (with
compatible features, ``psi . w`` is the least-squares advantage, so ``w`` plays the role of the
action values in the actor's coordinates; Kakade 2001, Peters & Schaal 2008).  After every
decision of a learner the traces, critic and advantage weights are updated exactly as in
:func:`hydrotheory.learning.nac.nac_update` (called with ``alpha_actor = 0`` and no box), then
the actor takes the MMD step **instead of the hard box on xi**::

    xi <- (xi + eta * w + eta * alpha * xi_magnet) / (1 + eta * alpha)

``xi_magnet`` is the magnet in logit coordinates (log rho up to a per-action constant).  The
default magnet is the uniform policy, ``xi_magnet = 0`` (the paper's start policy; with it the
fixed point is the plain logit QRE, ``xi* = w* / alpha``).  With ``magnet_rate = r > 0`` the magnet moves slowly
toward the current policy after every game, ``xi_magnet <- (1 - r) xi_magnet + r xi``, the
geometric mixture ``rho <- rho^(1 - r) pi^r``: Sokota et al. reach Nash equilibria rather than
the QRE of a fixed magnet by letting the magnet follow the policy; this exponential moving
average is our choice of how it follows.

Bounded without the box: if ``|w| <= W`` elementwise for all steps, each step is a convex
combination of ``xi`` and ``w / alpha + xi_magnet`` (weights ``1 / (1 + eta alpha)`` and
``eta alpha / (1 + eta alpha)``), so ``|xi| <= max(|xi_0|, W / alpha + max|xi_magnet|)``
(``tests/test_schemes.py`` checks it and the QRE fixed point on a matrix game).

Simultaneous learning: the learning loop of the alternating scheme,
:func:`hydrotheory.learning.training.learn_episode`, with learners on both teams (with teams:
every swimmer of a team shares its team's actor and critic, own traces) and the actor step of
:func:`hydrotheory.learning.nac.mmd_actor_step`; the random stream is consumed exactly as in
:func:`hydrotheory.sim.game.run_episode`.

Its run folder, checkpoints and resume: :mod:`hydrotheory.learning.schemes.mmd`.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from hydrotheory.agents.policies import N_ACTIONS, SOFTMAX, Policy
from hydrotheory.core.errors import ParameterError
from hydrotheory.core.params import Params
from hydrotheory.learning.defaults import MMD_ALPHA, MMD_ETA, MMD_MAGNET_RATE
from hydrotheory.learning.nac import ALPHA_ACTOR, XI_BOUND, hyper_array, mmd_actor_step
from hydrotheory.learning.training import Sides, episode_stream, feature_scale, learn_episode, learners_of
from hydrotheory.physics.sensing import N_FEATURES, feature_width
from hydrotheory.sim.game import game_of, team_start
from hydrotheory.sim.step import row_width

__all__ = ["MmdConfig", "MmdState", "mmd_actor_step", "mmd_episodes", "SIDES"]

SIDES = ("pursuer", "evader")                   # side 0, side 1 of the stacked arrays


@dataclass(frozen=True)
class MmdConfig:
    """MMD's hyperparameters (module docstring); critic and advantage steps are ``params.learner``'s.

    Each field is refused, by name, outside its range; eta * alpha <= 1 as well.

    Attributes
    ----------
    eta : float
        Actor step per decision (the role of ``learner.alpha_actor`` in the alternating scheme,
        and the same default).
    alpha : float
        Strength of the pull toward the magnet; the fixed point is xi = xi_magnet + w / alpha.
        The default is a guess at the scale that keeps w / alpha within the alternating scheme's
        box (``learner.xi_bound``); it is not tuned.
    magnet_rate : float
        Per-game move of the magnet toward the current policy (0: the uniform magnet stays).
    """

    eta: float = MMD_ETA
    alpha: float = MMD_ALPHA
    magnet_rate: float = MMD_MAGNET_RATE

    def __post_init__(self):
        for name, lo, hi, lo_open in (("eta", 0.0, 1.0, True), ("alpha", 0.0, 1e6, True),
                                      ("magnet_rate", 0.0, 1.0, False)):
            v = getattr(self, name)
            ok = (not isinstance(v, bool) and isinstance(v, (int, float, np.floating, np.integer))
                  and math.isfinite(v) and (v > lo if lo_open else v >= lo) and v <= hi)
            if not ok:
                raise ParameterError(f"mmd.{name} must be a finite number in {'(' if lo_open else '['}{lo:g}, "
                                     f"{hi:g}], got {v!r}")
        if self.eta * self.alpha > 1.0:
            raise ParameterError(f"mmd.alpha: eta * alpha = {self.eta * self.alpha:g} must be <= 1 (a step may "
                                 "pull at most halfway to the magnet)")

    def as_dict(self) -> dict:
        return {k: float(v) for k, v in asdict(self).items()}

    def array(self) -> np.ndarray:
        return np.array([self.eta, self.alpha])


# -- both learners' state ------------------------------------------------------------------------
@dataclass
class MmdState:
    """Stacked arrays, side 0 the pursuer team, side 1 the evader team, on the scaled features."""

    xi: np.ndarray          # (2, 3, n): n = 13, or 31 for features.set = "extended"
    v: np.ndarray           # (2, n)
    w: np.ndarray           # (2, 3, n)
    magnet: np.ndarray      # (2, 3, n)

    @classmethod
    def uniform(cls, width: int = N_FEATURES) -> "MmdState":
        """Both policies uniform (xi = 0, Sec. III.B), critics and advantages zero, the uniform magnet."""
        return cls(np.zeros((2, N_ACTIONS, width)), np.zeros((2, width)),
                   np.zeros((2, N_ACTIONS, width)), np.zeros((2, N_ACTIONS, width)))

    def arrays(self) -> dict:
        return {"xi": self.xi, "v": self.v, "w": self.w, "magnet": self.magnet}

    def copy(self) -> "MmdState":
        return MmdState(self.xi.copy(), self.v.copy(), self.w.copy(), self.magnet.copy())

    def policy(self, role: str, scale, name: str | None = None) -> Policy:
        """The softmax-linear policy of ``role`` on the foundation's raw features."""
        s = SIDES.index(role)
        return Policy(SOFTMAX, xi=np.ascontiguousarray(self.xi[s] * scale), name=name or f"mmd {role}")


def _mmd_hyper(params: Params) -> np.ndarray:
    hp = hyper_array(params.learner)
    hp[ALPHA_ACTOR] = 0.0          # the actor step is MMD's, not nac_update's
    hp[XI_BOUND] = 0.0             # and there is no box
    return hp


def mmd_episodes(params: Params, cfg: MmdConfig, state: MmdState, episodes, *, seed: int, key: tuple = (),
                 on_episode=None):
    """Simultaneous MMD learning over ``episodes`` (iterable of ints); ``state`` is updated in place.

    Game ``k`` draws from ``episode_stream(seed, key + (k,))``; after it the magnets move by
    ``cfg.magnet_rate``; ``on_episode(k, T, captured)`` follows.  Returns (T, captured) arrays.
    """
    n_p, n_e = params.game.n_pursuers, params.game.n_evaders
    seat = Policy(SOFTMAX, xi=np.zeros((N_ACTIONS, feature_width(params.features.set))), name="learner")
    game = game_of(params, [seat] * (n_p + n_e), n_p)
    learners = np.arange(n_p + n_e)
    side = np.array([0] * n_p + [1] * n_e, dtype=np.int64)
    needs = game.needs.copy()
    needs[:] = False                            # every swimmer learns and senses itself
    lr = learners_of(learners, side, feature_scale(params), _mmd_hyper(params), cfg.array())
    sides = Sides(state.xi, state.v, state.w, state.magnet)      # updated in place
    n_max = params.max_decisions
    none = np.zeros((0, row_width(n_p + n_e)))
    r = cfg.magnet_rate
    Ts, caps = [], []
    for k in episodes:
        rng = episode_stream(seed, tuple(key) + (k,))
        st = team_start(params, n_p, n_e, rng)
        T, cap = learn_episode(st, game.table, game.consts, game.seats, needs, game.mu, n_max, lr, sides, rng, none)
        if r > 0.0:
            state.magnet[:] = (1.0 - r) * state.magnet + r * state.xi
        Ts.append(T)
        caps.append(cap)
        if on_episode is not None:
            on_episode(k, T, cap)
    return np.array(Ts, dtype=np.int64), np.array(caps, dtype=bool)
