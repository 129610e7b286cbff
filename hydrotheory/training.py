r"""Online learning against a frozen opponent, and the alternating phases of Sec. III.B.

One learning episode (:func:`learn_episode`) is the game loop of
:func:`hydrotheory.game.run_episode` with the natural actor-critic update of
:mod:`hydrotheory.nac` after every decision, all in one compiled call.

Credit assignment and the end of a game
---------------------------------------
Rewards are -1 per decision for the pursuer and +1 for the evader (Sec. III),
so an undiscounted return is -T / +T.  The learner discounts with gamma < 1
(``learner.gamma``) and assigns credit with eligibility traces (``learner.lam``):
a game lasts up to 5000 decisions, and one-step TD errors alone would move the
critic's information back by one decision per update.

* **Capture is terminal**: V(terminal) = 0 in the last TD error.
* **The cap Tmax is a truncation, not a terminal state.**  The observation
  carries no clock, so a time-out state is indistinguishable from any other;
  treating it as terminal would make the critic's target depend on a time it
  cannot see (Pardo et al., "Time limits in reinforcement learning", ICML 2018).
  The last TD error therefore bootstraps from V(o_T).  The evader's win at
  Tmax is still its largest return, since every decision it survives pays +1.

Feature scales
--------------
The raw features of Table I span very different ranges (Rhat = |D|/R^2 from
0.03 to 12, omega up to +-24 near contact, the harmonics within [-1, 1]).  The
stochastic updates of v and w are stable only when alpha |X|^2 stays below about
one, so the learner works on X = c * F with fixed scales c (``feature_scale``)
that bring Rhat and omega, and their memories, to order one.  This is a linear
change of variables: the saved policy ``xi_raw = xi * c`` (per column) acts on
the foundation's raw features and is exactly the policy that was played.

The alternating phases of Sec. III.B and their run directories are in
:mod:`hydrotheory.phases`, which calls :func:`train_episodes`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hydrotheory._jit import jit
from hydrotheory.dynamics import TAU, W_E, W_P, advance, phys_array
from hydrotheory.errors import HydrotheoryError
from hydrotheory.game import TRAJECTORY_COLUMNS, random_start, record_row, sense_into
from hydrotheory.geometry import bearing_angle
from hydrotheory.nac import GAMMA, compatible_features, hyper_array, nac_update, td_error
from hydrotheory.params import Params
from hydrotheory.policies import (N_ACTIONS, SOFTMAX, Policy, choose_action, needs_features, sample_from,
                                  softmax_policy, softmax_probs)
from hydrotheory.sensing import N_FEATURES

__all__ = ["learn_episode", "LearnerState", "LearnerResult", "feature_scale", "episode_stream",
           "train_episodes", "train_learner"]


@jit
def _scaled(F, c, X):
    for j in range(N_FEATURES):
        X[j] = c[j] * F[j]


# learn_episode calls kernels of nac.py, policies.py, dynamics.py; hydrotheory._jit keys the
# on-disk cache on every package source, so an edit to any of them recompiles it.
@jit
def learn_episode(s, phys, mu, max_decisions, learner_is_pursuer, c, hp, xi, v, w,
                  ko, io, wo, opp_feat, rng, traj):
    """Play one game from state ``s`` while the learner updates (xi, v, w) in place.

    ``c``: feature scales (13,); ``hp``: :func:`hydrotheory.nac.hyper_array`;
    ``xi`` (3, 13), ``v`` (13,), ``w`` (3, 13): the learner's actor, critic and
    advantage weights on the scaled features; (ko, io, wo): the frozen
    opponent's policy arrays, ``opp_feat`` whether it senses.  The random
    stream is consumed as in ``run_episode``: pursuer's action, evader's
    action, substep noise.  Returns (T, captured).
    """
    F = np.zeros(N_FEATURES)          # learner's raw features (with memory)
    F_next = np.zeros(N_FEATURES)
    X = np.zeros(N_FEATURES)          # scaled features
    X_next = np.zeros(N_FEATURES)
    Fo = np.zeros(N_FEATURES)         # opponent's features
    e = np.zeros(N_FEATURES)
    z = np.zeros((3, N_FEATURES))
    psi = np.zeros((3, N_FEATURES))
    probs = np.zeros(3)
    oprobs = np.zeros(3)
    pst = np.zeros(1)
    reward = -1.0 if learner_is_pursuer else 1.0
    half_o = 0.5 * phys[TAU] * (phys[W_E] if learner_is_pursuer else phys[W_P])
    record = traj.shape[0] > 0
    sense_into(F, s, learner_is_pursuer, phys, mu, True)
    _scaled(F, c, X)
    for k in range(max_decisions):
        if opp_feat:
            sense_into(Fo, s, not learner_is_pursuer, phys, mu, k == 0)
        if learner_is_pursuer:
            softmax_probs(xi, X, probs)
            a_p = sample_from(probs, rng.random())
            bear_e = bearing_angle(s[3], s[4], s[5], s[0], s[1])
            a_e = choose_action(ko, io, wo, k, Fo, bear_e, half_o, pst, oprobs, rng)
            a = a_p
        else:
            bear_p = bearing_angle(s[0], s[1], s[2], s[3], s[4])
            a_p = choose_action(ko, io, wo, k, Fo, bear_p, half_o, pst, oprobs, rng)
            softmax_probs(xi, X, probs)
            a_e = sample_from(probs, rng.random())
            a = a_e
        if record:
            record_row(traj, k, s, phys[TAU], a_p, a_e)
        captured = advance(s, a_p, a_e, phys, rng)
        if not captured:
            F_next[:] = F
            sense_into(F_next, s, learner_is_pursuer, phys, mu, False)
            _scaled(F_next, c, X_next)
        compatible_features(X, probs, a, psi)
        delta = td_error(reward, v, X, X_next, hp[GAMMA], captured)
        nac_update(xi, v, w, e, z, X, psi, delta, hp)
        if captured:
            if record:
                record_row(traj, k + 1, s, phys[TAU], -1, -1)
            return k + 1, True
        F[:] = F_next
        X[:] = X_next
    if record:
        record_row(traj, max_decisions, s, phys[TAU], -1, -1)
    return max_decisions, False


# -- the learner's state and one learner against a frozen opponent ----------------------------
@dataclass
class LearnerState:
    """Actor ``xi`` (3, 13), critic ``v`` (13,), advantage weights ``w`` (3, 13), on scaled features."""

    xi: np.ndarray
    v: np.ndarray
    w: np.ndarray

    @classmethod
    def uniform(cls) -> "LearnerState":
        """xi = 0: pi(a|o) = 1/3 for every observation (Sec. III.B), critic and w zero."""
        return cls(np.zeros((N_ACTIONS, N_FEATURES)), np.zeros(N_FEATURES), np.zeros((N_ACTIONS, N_FEATURES)))

    @classmethod
    def from_raw(cls, xi, critic=None, advantage=None, *, scale) -> "LearnerState":
        """From weights on the raw features (what policy files hold); exact for power-of-two scales."""
        c = np.asarray(scale)
        xi = softmax_policy(xi).weights / c
        v = np.zeros(N_FEATURES) if critic is None else np.array(critic, dtype=np.float64).reshape(N_FEATURES) / c
        w = (np.zeros((N_ACTIONS, N_FEATURES)) if advantage is None
             else np.array(advantage, dtype=np.float64).reshape(N_ACTIONS, N_FEATURES) / c)
        return cls(np.ascontiguousarray(xi), v, w)

    def copy(self) -> "LearnerState":
        return LearnerState(self.xi.copy(), self.v.copy(), self.w.copy())

    def as_dict(self) -> dict:
        return {"xi": self.xi, "v": self.v, "w": self.w}

    def policy(self, scale, name: str = "softmax-linear") -> Policy:
        """The softmax-linear policy being played, on the foundation's raw features."""
        return Policy(SOFTMAX, weights=np.ascontiguousarray(self.xi * scale), name=name)


def feature_scale(params: Params) -> np.ndarray:
    """Scales c of the 13 features inside the learner (module docstring): Rhat, omega and memories."""
    c = np.ones(N_FEATURES)
    c[[0, 6]] = params.learner.scale_Rhat
    c[[5, 11]] = params.learner.scale_omega
    return c


def episode_stream(seed: int, key: tuple) -> np.random.Generator:
    """Random stream of one learning episode: ``SeedSequence(seed, spawn_key=key)``, e.g. (run, phase, episode)."""
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed, spawn_key=tuple(int(k) for k in key))))


def _check_role(role: str) -> bool:
    if role not in ("pursuer", "evader"):
        raise HydrotheoryError(f"learner role must be 'pursuer' or 'evader', got {role!r}")
    return role == "pursuer"


def train_episodes(params: Params, role: str, state: LearnerState, opponent: Policy, episodes, *,
                   seed: int, key: tuple = (), record=None, on_episode=None):
    """Online learning over ``episodes`` (iterable of ints); ``state`` is updated in place.

    Episode ``k`` draws from ``episode_stream(seed, key + (k,))``.  ``record(k)``
    says whether to keep its trajectory; ``on_episode(k, T, captured)`` is called
    after each.  Returns (T, captured, trajectories) with trajectories a list of
    (k, T, captured, rows).
    """
    is_p = _check_role(role)
    phys, mu, n_max = phys_array(params), params.features.mu, params.max_decisions
    c, hp = feature_scale(params), hyper_array(params.learner)
    full = np.zeros((n_max + 1, len(TRAJECTORY_COLUMNS)))
    none = np.zeros((0, len(TRAJECTORY_COLUMNS)))
    opp_feat = needs_features(opponent.kind)
    Ts, caps, trajs = [], [], []
    for k in episodes:
        rng = episode_stream(seed, tuple(key) + (k,))
        s = random_start(params, rng)
        keep = record is not None and record(k)
        T, cap = learn_episode(s, phys, mu, n_max, is_p, c, hp, state.xi, state.v, state.w,
                               opponent.kind, opponent.ints, opponent.weights, opp_feat, rng, full if keep else none)
        Ts.append(T)
        caps.append(cap)
        if keep:
            trajs.append((k, int(T), bool(cap), full[:T + 1].copy()))
        if on_episode is not None:
            on_episode(k, T, cap)
    return np.array(Ts, dtype=np.int64), np.array(caps, dtype=bool), trajs


@dataclass(frozen=True)
class LearnerResult:
    """What :func:`train_learner` returns: weights on the raw features and the episode log."""

    xi: np.ndarray           # (3, 13) actor on raw features: softmax_policy(xi) plays it
    critic: np.ndarray       # (13,) V(o) = critic . F(o)
    advantage: np.ndarray    # (3, 13) last natural-gradient estimate, raw coordinates
    state: LearnerState      # the learner's own arrays (exact continuation)
    T: np.ndarray            # (episodes,) durations in decisions
    captured: np.ndarray     # (episodes,) bool

    @property
    def policy(self) -> Policy:
        return softmax_policy(self.xi)


def train_learner(params: Params, role: str, opponent: Policy, episodes: int, *, seed: int = 0,
                  key: tuple = (0,), xi=None, critic=None, state: LearnerState | None = None,
                  progress: bool = False) -> LearnerResult:
    """Train one learner (``"pursuer"`` or ``"evader"``) against a frozen ``opponent`` for ``episodes`` games.

    Starts from ``state`` (exact), or from raw-feature ``xi`` / ``critic``
    (e.g. a policy file's arrays), or uniform.  Episode k uses the stream
    ``SeedSequence(seed, spawn_key=key + (k,))``.  Used for best responses.
    """
    _check_role(role)
    if isinstance(episodes, bool) or int(episodes) != episodes or episodes < 0:
        raise HydrotheoryError(f"episodes must be an integer >= 0, got {episodes!r}")
    c = feature_scale(params)
    if state is not None:
        st = state.copy()
    elif xi is not None:
        st = LearnerState.from_raw(xi, critic, scale=c)
    else:
        st = LearnerState.uniform()
    bar = None
    if progress:
        from tqdm import tqdm
        bar = tqdm(total=int(episodes), unit="ep", desc=f"{role} vs {opponent.name or 'opponent'}")
    try:
        T, cap, _ = train_episodes(params, role, st, opponent, range(int(episodes)), seed=seed, key=key,
                                   on_episode=(lambda k, T, cap: bar.update(1)) if bar else None)
    finally:
        if bar is not None:
            bar.close()
    return LearnerResult(st.xi * c, st.v * c, st.w * c, st, T, cap)
