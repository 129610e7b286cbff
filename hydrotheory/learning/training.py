r"""Online learning against a frozen opponent, and the alternating phases of Sec. III.B.

One learning episode (:func:`learn_episode`) is the game loop of
:func:`hydrotheory.sim.game.run_episode` with the natural actor-critic update of
:mod:`hydrotheory.learning.nac` after every decision, all in one compiled call.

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
:mod:`hydrotheory.learning.phases`, which calls :func:`train_episodes`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from tqdm import tqdm

from hydrotheory.agents.mixtures import as_mixture
from hydrotheory.agents.policies import N_ACTIONS, SOFTMAX, Policy, softmax_policy
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.jit import jit, leaf_jit
from hydrotheory.core.params import Params
from hydrotheory.core.seeding import stream
from hydrotheory.learning.nac import DISCOUNT, compatible_features, hyper_array, nac_update, td_error
from hydrotheory.physics.dynamics import PURSUER, TEAM, WORK_COLUMNS
from hydrotheory.physics.sensing import N_FEATURES, sense
from hydrotheory.sim.game import game_of, team_start
from hydrotheory.sim.step import advance, begin_decision, count_captures, nearest_opponents, record_last, row_width

__all__ = ["learn_episode", "LearnerState", "LearnerResult", "feature_scale", "episode_stream",
           "train_episodes", "train_learner"]


@leaf_jit
def _scaled(F, c, X):
    for j in range(N_FEATURES):
        X[j] = c[j] * F[j]


# learn_episode calls kernels of nac.py, policies.py, step.py; hydrotheory.core.jit keys the
# on-disk cache on every package source, so an edit to any of them recompiles it.
@jit
def learn_episode(st, table, consts, seats, needs, mu, max_decisions, learners, c, hp, xi, v, w, rng, traj):
    """Play one game from ``st`` (N, 3) while the learners update (xi, v, w) in place.

    ``learners``: indices of the learning swimmers, all of one team, sharing one actor ``xi``
    (3, 13), critic ``v`` (13,) and advantage weights ``w`` (3, 13) on the scaled features
    (scales ``c``), each with its own eligibility traces; ``hp``:
    :func:`hydrotheory.learning.nac.hyper_array`.  The other swimmers play ``seats`` (``needs``:
    which of them sense).  A learner's seat is a softmax seat whose weights are ``xi`` and whose
    features are its scaled features, so the random stream is consumed exactly as in
    :func:`hydrotheory.sim.game.run_episode`: actions in swimmer order, then substep noise.
    Returns (T, every evader captured).
    """
    n = st.shape[0]
    n_l = learners.shape[0]
    alive = np.ones(n, dtype=np.int64)
    F = np.zeros((n, N_FEATURES))      # features as the policies read them (scaled for learners)
    raw = np.zeros((n_l, N_FEATURES))  # learners' raw features (with memory)
    X_next = np.zeros((n_l, N_FEATURES))
    e = np.zeros((n_l, N_FEATURES))
    z = np.zeros((n_l, N_ACTIONS, N_FEATURES))
    psi = np.zeros((N_ACTIONS, N_FEATURES))
    probs = np.zeros((n, N_ACTIONS))
    pstate = np.zeros((n, 1))
    actions = np.zeros(n, dtype=np.int64)
    target = np.zeros(n, dtype=np.int64)
    done = np.zeros(n_l, dtype=np.bool_)
    work = np.zeros((WORK_COLUMNS, n))
    capture_k = np.full(n, -1, dtype=np.int64)
    reward = -1.0 if table[learners[0], TEAM] == PURSUER else 1.0
    for m in range(n_l):
        seats.xi[learners[m]] = xi
    act_xi = seats.xi[learners[0]]     # the shared actor, updated in place
    nearest_opponents(st, alive, table, target)
    for m in range(n_l):
        sense(raw[m], st, alive, table, learners[m], mu, True, consts.boundary)
        _scaled(raw[m], c, F[learners[m]])
    for k in range(max_decisions):
        begin_decision(st, alive, table, consts, seats, needs, mu, k, F, target, pstate, probs, actions, rng, traj)
        advance(st, alive, actions, table, consts, seats, k, target, work, rng)
        over = count_captures(table, alive, capture_k, k) == 0
        for m in range(n_l):
            i = learners[m]
            if done[m]:
                continue
            terminal = over or alive[i] == 0
            if not terminal:
                sense(raw[m], st, alive, table, i, mu, False, consts.boundary)
                _scaled(raw[m], c, X_next[m])
            compatible_features(F[i], probs[i], actions[i], psi)
            delta = td_error(reward, v, F[i], X_next[m], hp[DISCOUNT], terminal)
            nac_update(act_xi, v, w, e[m], z[m], F[i], psi, delta, hp)
            for q in range(n_l):
                seats.xi[learners[q]] = act_xi
            done[m] = terminal
            if not terminal:
                F[i] = X_next[m]
        if over:
            record_last(traj, k + 1, st, alive, table, consts.tau, actions, target)
            xi[:, :] = act_xi
            return k + 1, True
        if n > 2:
            nearest_opponents(st, alive, table, target)
    record_last(traj, max_decisions, st, alive, table, consts.tau, actions, target)
    xi[:, :] = act_xi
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
        xi = softmax_policy(xi).xi / c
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
        return Policy(SOFTMAX, xi=np.ascontiguousarray(self.xi * scale), name=name)


def feature_scale(params: Params) -> np.ndarray:
    """Scales c of the 13 features inside the learner (module docstring): Rhat, omega and memories."""
    c = np.ones(N_FEATURES)
    c[[0, 6]] = params.learner.scale_Rhat
    c[[5, 11]] = params.learner.scale_omega
    return c


def episode_stream(seed: int, key: tuple) -> np.random.Generator:
    """Random stream of one learning episode: ``SeedSequence(seed, spawn_key=key)``, e.g. (run, phase, episode)."""
    return stream(seed, key)


def _check_role(role: str) -> bool:
    if role not in ("pursuer", "evader"):
        raise HydrotheoryError(f"learner role must be 'pursuer' or 'evader', got {role!r}")
    return role == "pursuer"


def train_episodes(params: Params, role: str, state: LearnerState, opponent: Policy, episodes, *,
                   seed: int, key: tuple = (), record=None, on_episode=None):
    """Online learning over ``episodes`` (iterable of ints); ``state`` is updated in place.

    ``opponent``: a Policy, or a :class:`hydrotheory.agents.mixtures.Mixture` whose member is drawn
    per episode from that episode's member stream.

    Episode ``k`` draws from ``episode_stream(seed, key + (k,))``.  ``record(k)``
    says whether to keep its trajectory; ``on_episode(k, T, captured)`` is called
    after each.  Returns (T, captured, trajectories) with trajectories a list of
    (k, T, captured, rows).
    """
    is_p = _check_role(role)
    n_p, n_e = params.game.n_pursuers, params.game.n_evaders
    seat = Policy(SOFTMAX, name="learner")
    mixture = as_mixture(opponent)
    games = [game_of(params, [seat] * n_p + [o] * n_e if is_p else [o] * n_p + [seat] * n_e, n_p)
             for o in mixture.policies]
    # teams: every swimmer of the learner's team shares the one actor and critic (own traces)
    learners = np.arange(n_p) if is_p else np.arange(n_p, n_p + n_e)
    needs = [g.needs.copy() for g in games]
    for nd in needs:
        nd[learners] = False                  # learners sense their raw features themselves
    c, hp, n_max = feature_scale(params), hyper_array(params.learner), params.max_decisions
    full = np.zeros((n_max + 1, row_width(n_p + n_e)))
    none = np.zeros((0, row_width(n_p + n_e)))
    Ts, caps, trajs = [], [], []
    for k in episodes:
        m = mixture.member(seed, tuple(key) + (k,))   # a single opponent: always 0, nothing drawn
        game = games[m]
        rng = episode_stream(seed, tuple(key) + (k,))
        st = team_start(params, n_p, n_e, rng)
        keep = record is not None and record(k)
        T, cap = learn_episode(st, game.table, game.consts, game.seats, needs[m], game.mu, n_max, learners, c, hp,
                               state.xi, state.v, state.w, rng, full if keep else none)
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
        bar = tqdm(total=int(episodes), unit="ep", desc=f"{role} vs {getattr(opponent, 'name', '') or 'opponent'}")
    try:
        T, cap, _ = train_episodes(params, role, st, opponent, range(int(episodes)), seed=seed, key=key,
                                   on_episode=(lambda k, T, cap: bar.update(1)) if bar else None)
    finally:
        if bar is not None:
            bar.close()
    return LearnerResult(st.xi * c, st.v * c, st.w * c, st, T, cap)
