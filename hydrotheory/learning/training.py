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

from collections import namedtuple
from dataclasses import dataclass

import numpy as np
from tqdm.auto import tqdm

from hydrotheory.agents.mixtures import as_mixture
from hydrotheory.agents.policies import N_ACTIONS, SOFTMAX, Policy, softmax_policy
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.jit import hot_jit, jit, leaf_jit
from hydrotheory.core.params import Params
from hydrotheory.core.seeding import stream
from hydrotheory.learning.nac import DISCOUNT, compatible_features, hyper_array, mmd_actor_step, nac_update, td_error
from hydrotheory.physics.dynamics import PURSUER, TEAM, WORK_COLUMNS
from hydrotheory.physics.sensing import (ABS_OMEGA, EXTENDED_FEATURES, LOG_RHAT, N_FEATURES, OMEGA_OVER_RHAT, RHAT,
                                         RHAT_SQUARED, feature_mask, feature_width, sense)
from hydrotheory.sim.game import game_of, team_start
from hydrotheory.sim.recognisers import UNLABELLED, episode_labels, trajectory_labels
from hydrotheory.sim.step import (LABEL_WIDTH, advance, begin_decision, count_captures, nearest_opponents, record_last,
                                  row_width)

__all__ = ["learn_episode", "compile_learning", "Learners", "Sides", "learners_of", "one_side", "LearnerState", "LearnerResult", "feature_scale", "episode_stream",
           "Played", "train_episodes", "train_learner"]


@leaf_jit
def _scaled(F, c, X):
    for j in range(F.shape[0]):
        X[j] = c[j] * F[j]


#: Who learns, and how, in :func:`learn_episode`: ``index`` (n_l,) the learning swimmers, ``side``
#: (n_l,) their team (0 pursuers, 1 evaders), ``c`` the feature scales, ``hp`` the
#: :func:`hydrotheory.learning.nac.hyper_array`, ``mmd`` (eta, alpha) of the magnetic mirror-descent
#: actor step (:func:`hydrotheory.learning.nac.mmd_actor_step`), or eta = 0 for the natural
#: actor-critic's own actor step.
Learners = namedtuple("Learners", "index side c hp mmd")
#: The learners' arrays by team, stacked (2, ...) with side 0 the pursuers' and 1 the evaders':
#: actor ``xi`` (2, 3, n), critic ``v`` (2, n), advantage weights ``w`` (2, 3, n) and ``magnet``
#: (2, 3, n), all on the scaled features (n = 13, or 31 for ``features.set = "extended"``).  A side
#: without learners is left untouched.
Sides = namedtuple("Sides", "xi v w magnet")
#: Scratch of each learner (own traces): raw features with memory, next scaled features, critic
#: trace ``e``, actor trace ``z``, compatible features ``psi`` and whether its game is over.
_Traces = namedtuple("_Traces", "raw X_next e z psi done")


def learners_of(index, side, c, hp, mmd=(0.0, 0.0)) -> Learners:
    """Pack :data:`Learners` with the dtypes of the compiled loop."""
    return Learners(np.asarray(index, dtype=np.int64), np.asarray(side, dtype=np.int64), np.asarray(c, dtype=float),
                    np.asarray(hp, dtype=float), np.asarray(mmd, dtype=float))


def one_side(side: int, xi, v, w) -> Sides:
    """:data:`Sides` whose side ``side`` holds (xi, v, w) (copies; read them back with ``[side]``)."""
    n = np.shape(v)[0]
    out = Sides(np.zeros((2, N_ACTIONS, n)), np.zeros((2, n)), np.zeros((2, N_ACTIONS, n)), np.zeros((2, N_ACTIONS, n)))
    out.xi[side], out.v[side], out.w[side] = xi, v, w
    return out


#: The loop's scratch, allocated once per game by :func:`learn_episode`: ``alive`` (N,), ``F``
#: (N, n) the features the policies read (scaled for learners), ``probs``, ``pstate``, ``actions``,
#: ``target``, ``work`` and ``capture_k`` as in :mod:`hydrotheory.sim.step`.
_Scratch = namedtuple("_Scratch", "alive F probs pstate actions target work capture_k")


# learn_episode calls kernels of nac.py, policies.py, step.py; hydrotheory.core.jit keys the
# on-disk cache on every kernel source and its imports, so an edit to any of them recompiles it.
@jit
def learn_episode(st, table, consts, seats, needs, mu, max_decisions, lr, sides, rng, traj):
    """Play one game from ``st`` (N, 3) while the learners ``lr`` (:data:`Learners`) update their
    team's arrays ``sides`` (:data:`Sides`) in place.

    Every swimmer of a learning team shares its team's actor, critic and advantage weights, each
    with its own eligibility traces; one or both teams may learn.  The other swimmers play
    ``seats`` (``needs``: which of them sense).  A learner's seat is a softmax seat whose weights
    are its team's actor and whose features are its scaled features, so the random stream is
    consumed exactly as in :func:`hydrotheory.sim.game.run_episode`: actions in swimmer order,
    then substep noise.  Returns (T, every evader captured).

    This function allocates the game's arrays; the decisions run in :func:`_learn_loop`, compiled
    without reference counting and with the learner's step inlined, so that a decision passes no
    arrays by reference count (measured: the counted call of the learner's step cost as much as
    its sensing and update together).
    """
    n = st.shape[0]
    n_l = lr.index.shape[0]
    nf = lr.c.shape[0]                 # the width of the feature set
    sc = _Scratch(np.ones(n, dtype=np.int64), np.zeros((n, nf)), np.zeros((n, N_ACTIONS)), np.zeros((n, 1)),
                  np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64), np.zeros((WORK_COLUMNS, n)),
                  np.full(n, -1, dtype=np.int64))
    tr = _Traces(np.zeros((n_l, nf)), np.zeros((n_l, nf)), np.zeros((n_l, nf)), np.zeros((n_l, N_ACTIONS, nf)),
                 np.zeros((N_ACTIONS, nf)), np.zeros(n_l, dtype=np.bool_))
    for m in range(n_l):
        seats.xi[lr.index[m]] = sides.xi[lr.side[m]]
    nearest_opponents(st, sc.alive, table, sc.target)
    for m in range(n_l):
        sense(tr.raw[m], st, sc.alive, table, lr.index[m], mu, True, consts.boundary)
        _scaled(tr.raw[m], lr.c, sc.F[lr.index[m]])
    T, captured = _learn_loop(st, table, consts, seats, needs, mu, max_decisions, lr, sides, rng, traj, sc, tr)
    record_last(traj, T, st, sc.alive, table, consts.tau, sc.actions, sc.target)
    return T, captured


@hot_jit
def _learn_loop(st, table, consts, seats, needs, mu, max_decisions, lr, sides, rng, traj, sc, tr):
    """The decisions of :func:`learn_episode`; returns (T, every evader captured)."""
    n = st.shape[0]
    for k in range(max_decisions):
        begin_decision(st, sc.alive, table, consts, seats, needs, mu, k, sc.F, sc.target, sc.pstate, sc.probs,
                       sc.actions, rng)
        advance(st, sc.alive, sc.actions, table, consts, seats, k, sc.target, sc.work, rng, traj)
        over = count_captures(table, sc.alive, sc.capture_k, k) == 0
        _learn_decision(st, sc, table, consts, mu, seats, over, lr, sides, tr)
        if over:
            return k + 1, True
        if n > 2:
            nearest_opponents(st, sc.alive, table, sc.target)
    return max_decisions, False


@leaf_jit
def _learn_decision(st, sc, table, consts, mu, seats, over, lr, sides, tr):
    """After a decision: each learner senses its next features and takes one natural actor-critic
    step (a TD error of reward -1 per decision for pursuers, +1 for evaders; capture is terminal,
    Tmax is not), and every seat of its team plays the new actor."""
    alive, F, probs, actions = sc.alive, sc.F, sc.probs, sc.actions
    n_l = lr.index.shape[0]
    for m in range(n_l):
        i, s = lr.index[m], lr.side[m]
        if tr.done[m]:
            continue
        terminal = over or alive[i] == 0
        if not terminal:
            sense(tr.raw[m], st, alive, table, i, mu, False, consts.boundary)
            _scaled(tr.raw[m], lr.c, tr.X_next[m])
        compatible_features(F[i], probs[i], actions[i], tr.psi)
        reward = -1.0 if s == 0 else 1.0
        delta = td_error(reward, sides.v[s], F[i], tr.X_next[m], lr.hp[DISCOUNT], terminal)
        nac_update(sides.xi[s], sides.v[s], sides.w[s], tr.e[m], tr.z[m], F[i], tr.psi, delta, lr.hp)
        if lr.mmd[0] > 0.0:           # MMD: alpha_actor = 0 in hp, the actor moves here instead
            mmd_actor_step(sides.xi[s], sides.w[s], sides.magnet[s], lr.mmd[0], lr.mmd[1])
        for q in range(n_l):
            if lr.side[q] == s:
                _copy_actor(sides.xi[s], seats.xi[lr.index[q]])
        tr.done[m] = terminal
        if not terminal:
            for j in range(F.shape[1]):
                F[i, j] = tr.X_next[m, j]


@leaf_jit
def _copy_actor(src, dst):
    """dst[:, :] = src by hand: a slice assignment may allocate a temporary, which the kernels
    without reference counting cannot."""
    for b in range(N_ACTIONS):
        for j in range(src.shape[1]):
            dst[b, j] = src[b, j]


# -- the learner's state and one learner against a frozen opponent ----------------------------
@dataclass
class LearnerState:
    """Actor ``xi`` (3, n), critic ``v`` (n,), advantage weights ``w`` (3, n), on scaled features
    (n = 13, or 31 for ``features.set = "extended"``)."""

    xi: np.ndarray
    v: np.ndarray
    w: np.ndarray

    @classmethod
    def uniform(cls, width: int = N_FEATURES) -> "LearnerState":
        """xi = 0: pi(a|o) = 1/3 for every observation (Sec. III.B), critic and w zero."""
        return cls(np.zeros((N_ACTIONS, width)), np.zeros(width), np.zeros((N_ACTIONS, width)))

    @classmethod
    def from_raw(cls, xi, critic=None, advantage=None, *, scale) -> "LearnerState":
        """From weights on the raw features (what policy files hold); exact for power-of-two scales."""
        c = np.asarray(scale)
        n = c.shape[0]

        def scaled(a):                  # a / c, and weight 0 on a dropped feature (c = 0)
            return np.divide(a, c, out=np.zeros(np.shape(a)), where=np.broadcast_to(c != 0, np.shape(a)))

        xi = softmax_policy(xi).xi
        if xi.shape[1] != n:
            raise HydrotheoryError(f"xi weighs {xi.shape[1]} features, but the feature scales have {n}")
        xi = scaled(xi)
        v = np.zeros(n) if critic is None else scaled(np.array(critic, dtype=np.float64).reshape(n))
        w = (np.zeros((N_ACTIONS, n)) if advantage is None
             else scaled(np.array(advantage, dtype=np.float64).reshape(N_ACTIONS, n)))
        return cls(np.ascontiguousarray(xi), v, w)

    def copy(self) -> "LearnerState":
        return LearnerState(self.xi.copy(), self.v.copy(), self.w.copy())

    def as_dict(self) -> dict:
        return {"xi": self.xi, "v": self.v, "w": self.w}

    def policy(self, scale, name: str = "softmax-linear") -> Policy:
        """The softmax-linear policy being played, on the foundation's raw features."""
        return Policy(SOFTMAX, xi=np.ascontiguousarray(self.xi * scale), name=name)


def feature_scale(params: Params) -> np.ndarray:
    """Scales c of the features inside the learner (module docstring): Rhat, omega and memories,
    and 0 for the features outside ``features.set``: the learner sees them as zero, so their
    weights never leave 0 and the saved policy ignores them.  The extended features F14..F31
    (Appendix B) are scaled by their cue (:data:`hydrotheory.physics.sensing.EXTENDED_FEATURES`):
    Rhat and |omega| as F1 and F6, Rhat^2 by scale_Rhat^2, omega / Rhat (within [-2, 2] for one
    source) by 1/2, log Rhat (within about [-8, 2.5] in the paper's game) by 1/8, the harmonics
    by 1; powers of two, so that :meth:`LearnerState.from_raw` is exact."""
    c = np.ones(feature_width(params.features.set))
    c[[0, 6]] = params.learner.scale_Rhat
    c[[5, 11]] = params.learner.scale_omega
    if c.shape[0] > N_FEATURES:
        c[N_FEATURES:] = [_extended_scale(f.cue, params.learner) for f in EXTENDED_FEATURES]
    return c * feature_mask(params.features.set)


def _extended_scale(cue: int, learner) -> float:
    return {RHAT: learner.scale_Rhat, ABS_OMEGA: learner.scale_omega, RHAT_SQUARED: learner.scale_Rhat ** 2,
            OMEGA_OVER_RHAT: 0.5, LOG_RHAT: 0.125}.get(cue, 1.0)


def compile_learning(params: Params) -> None:
    """Compile (or load from the on-disk cache) the kernels of :func:`learn_episode` in this process:
    one learning game of two decisions, on a stream of its own.  A pool of training workers calls
    it in the parent first, so that the workers load the cache instead of compiling in parallel.
    Every learning game has the one compiled signature (the arrays' dtypes and ranks do not depend
    on the parameters, the opponents or the feature set)."""
    short = params.with_overrides([f"game.Tmax_over_T0={2.0 * params.game.tau_over_T0!r}"])   # two decisions
    train_episodes(short, "pursuer", LearnerState.uniform(feature_width(params.features.set)),
                   Policy(SOFTMAX, xi=np.zeros((N_ACTIONS, feature_width(params.features.set))), name="warm-up"),
                   range(1), seed=0)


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
    after each.  Every game of the pair is labelled (:mod:`hydrotheory.sim.recognisers`) from
    the rows the loop records into one scratch buffer.  Returns :data:`Played`.
    """
    is_p = _check_role(role)
    n_p, n_e = params.game.n_pursuers, params.game.n_evaders
    seat = Policy(SOFTMAX, xi=np.zeros((N_ACTIONS, feature_width(params.features.set))), name="learner")
    mixture = as_mixture(opponent)
    games = [game_of(params, [seat] * n_p + [o] * n_e if is_p else [o] * n_p + [seat] * n_e, n_p)
             for o in mixture.policies]
    # teams: every swimmer of the learner's team shares the one actor and critic (own traces)
    learners = np.arange(n_p) if is_p else np.arange(n_p, n_p + n_e)
    needs = [g.needs.copy() for g in games]
    for nd in needs:
        nd[learners] = False                  # learners sense their raw features themselves
    side = 0 if is_p else 1
    lr = learners_of(learners, np.full(len(learners), side), feature_scale(params), hyper_array(params.learner))
    sides = one_side(side, state.xi, state.v, state.w)
    n_max = params.max_decisions
    full = np.zeros((n_max + 1, row_width(n_p + n_e)))
    none = np.zeros((0, row_width(n_p + n_e)))
    rc = games[0].recognise           # the pair's games record their label rows; teams' do not
    label_only = np.zeros((n_max + 1, LABEL_WIDTH)) if rc is not None else none
    Ts, caps, bits, trajs = [], [], [], []
    for k in episodes:
        m = mixture.member(seed, tuple(key) + (k,))   # a single opponent: always 0, nothing drawn
        game = games[m]
        rng = episode_stream(seed, tuple(key) + (k,))
        st = team_start(params, n_p, n_e, rng)
        keep = record is not None and record(k)
        T, cap = learn_episode(st, game.table, game.consts, game.seats, needs[m], game.mu, n_max, lr, sides, rng,
                               full if keep else label_only)
        state.xi[:], state.v[:], state.w[:] = sides.xi[side], sides.v[side], sides.w[side]
        Ts.append(T)
        caps.append(cap)
        if rc is None:
            bits.append(UNLABELLED)
        else:
            bits.append(trajectory_labels(full, T + 1, rc) if keep else episode_labels(label_only, T + 1, rc))
        if keep:
            trajs.append((k, int(T), bool(cap), full[:T + 1].copy()))
        if on_episode is not None:
            on_episode(k, T, cap)
    return Played(np.array(Ts, dtype=np.int64), np.array(caps, dtype=bool), np.array(bits, dtype=np.int64), trajs)


#: What :func:`train_episodes` returns: per game T (decisions), captured, the strategy labels (bits of
#: :data:`hydrotheory.sim.recognisers.LABELS`, -1 for teams), and the kept trajectories as a list
#: of (k, T, captured, rows).
Played = namedtuple("Played", "T captured labels trajectories")


@dataclass(frozen=True)
class LearnerResult:
    """What :func:`train_learner` returns: weights on the raw features and the episode log."""

    xi: np.ndarray           # (3, n) actor on raw features: softmax_policy(xi) plays it
    critic: np.ndarray       # (n,) V(o) = critic . F(o)
    advantage: np.ndarray    # (3, n) last natural-gradient estimate, raw coordinates
    state: LearnerState      # the learner's own arrays (exact continuation)
    T: np.ndarray            # (episodes,) durations in decisions
    captured: np.ndarray     # (episodes,) bool
    labels: np.ndarray       # (episodes,) strategy label bits (hydrotheory.sim.recognisers)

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
        st = LearnerState.uniform(c.shape[0])
    bar = None
    if progress:
        bar = tqdm(total=int(episodes), unit="ep", desc=f"{role} vs {getattr(opponent, 'name', '') or 'opponent'}")
    try:
        log = train_episodes(params, role, st, opponent, range(int(episodes)), seed=seed, key=key,
                             on_episode=(lambda k, T, cap: bar.update(1)) if bar else None)
    finally:
        if bar is not None:
            bar.close()
    return LearnerResult(st.xi * c, st.v * c, st.w * c, st, log.T, log.captured, log.labels)
