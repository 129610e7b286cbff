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

A run directory of ``train --scheme mmd`` (:func:`train_mmd_run`), every file written atomically::

    manifest.json               scheme "mmd", its hyperparameters, parameters, plan, versions, git,
                                times, and the size and SHA-256 of every other file
    episodes.parquet            one row per game: run, episode, T, T_over_Tmax, captured
    policies/pursuer.npz        the final (or latest) policies, in the policy file format of
    policies/evader.npz         hydrotheory.agents.policies.save_policy (learner arrays included)
    policies/EEEEEEE_<role>.npz both policies after EEEEEEE games (at every checkpoint)
    checkpoint.npz              both learners, both magnets, the log so far (the commit point)

Game ``k`` of run ``r`` draws from ``SeedSequence(seed, spawn_key=(r, k))``; checkpoints fall
between games and hold every array the next game reads, so a run killed at any moment (even
``kill -9``) resumes from its last checkpoint and ends byte-identical to an uninterrupted one
(the manifest excepted: it records the resume times).
"""
from __future__ import annotations

import io
import math
import re
import zipfile
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from hydrotheory.agents.policies import N_ACTIONS, SOFTMAX, Policy, save_policy
from hydrotheory.core.errors import ForeignWorkError, HydrotheoryError, ParameterError
from hydrotheory.core.io import atomic_savez, atomic_write_bytes, file_record, record_problem
from hydrotheory.core.params import Params
from hydrotheory.learning import runs
from hydrotheory.learning.defaults import MMD_ALPHA, MMD_ETA, MMD_MAGNET_RATE
from hydrotheory.learning.nac import ALPHA_ACTOR, XI_BOUND, hyper_array, mmd_actor_step
from hydrotheory.learning.training import Sides, episode_stream, feature_scale, learn_episode, learners_of
from hydrotheory.physics.sensing import N_FEATURES, feature_width
from hydrotheory.sim.game import game_of, team_start
from hydrotheory.sim.step import row_width

__all__ = ["MmdConfig", "MmdState", "mmd_actor_step", "mmd_episodes", "train_mmd_run",
           "load_mmd_policies", "policy_path", "read_mmd_manifest", "MMD_FORMAT", "MMD_CHECKPOINT_FORMAT", "SIDES"]

MMD_FORMAT = "hydrotheory-mmd-run-v1"
MMD_CHECKPOINT_FORMAT = "hydrotheory-mmd-checkpoint-v1"
SIDES = ("pursuer", "evader")                   # side 0, side 1 of the stacked arrays
_LOG_COLUMNS = ("run", "episode", "T", "T_over_Tmax", "captured")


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


# -- the run directory ---------------------------------------------------------------------------
def _checkpoint_path(d: Path) -> Path:
    return d / "checkpoint.npz"


def policy_path(d, role: str, episodes: int | None = None) -> Path:
    """``policies/<role>.npz`` (latest) or ``policies/EEEEEEE_<role>.npz`` (after ``episodes`` games)."""
    return Path(d) / "policies" / (f"{role}.npz" if episodes is None else f"{episodes:07d}_{role}.npz")


def _write_checkpoint(d: Path, done: int, state: MmdState, T, cap, params: Params, cfg: MmdConfig, plan) -> dict:
    arrays = {"params_digest": np.array(params.digest()), "mmd": np.array(repr(cfg.as_dict())),
              "seed": np.array(plan["seed"], dtype=np.uint64), "run": np.array(plan["run"], dtype=np.int64),
              "done": np.array(done, dtype=np.int64), "T": np.asarray(T, dtype=np.int64),
              "captured": np.asarray(cap, dtype=bool), **state.arrays()}
    return atomic_savez(_checkpoint_path(d), format=np.array(MMD_CHECKPOINT_FORMAT),
                        checksum=np.array(runs.array_checksum(arrays)), **arrays)


def _read_checkpoint(d: Path, params: Params, cfg: MmdConfig, plan, on_note=None):
    """(done, state, T, captured) of the checkpoint, or None if there is none or it is damaged
    (unreadable, or its format or checksum differs: said through ``on_note``, and the run is played
    again from its first game, which is deterministic); refuses a foreign one."""
    path = _checkpoint_path(d)
    if not path.exists():
        return None
    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files}
        intact = (str(arrays.pop("format", "")) == MMD_CHECKPOINT_FORMAT
                  and str(arrays.pop("checksum", "")) == runs.array_checksum(arrays))
        problem = "" if intact else "not an intact MMD checkpoint (format or checksum)"
    except (ValueError, OSError, EOFError, KeyError, zipfile.BadZipFile) as exc:
        problem = f"unreadable checkpoint ({type(exc).__name__}: {exc})"
    if problem:
        if on_note is not None:
            on_note(f"{path}: {problem}; training the run again from its first game")
        return None
    want = {"params_digest": params.digest(), "mmd": repr(cfg.as_dict()), "seed": plan["seed"], "run": plan["run"]}
    for key, value in want.items():
        got = str(arrays[key]) if key in ("params_digest", "mmd") else arrays[key].item()
        if got != value:
            raise HydrotheoryError(f"{path}: checkpoint belongs to another run ({key} = {got!r}, expected {value!r})")
    state = MmdState(*(np.array(arrays[k], dtype=np.float64) for k in ("xi", "v", "w", "magnet")))
    return int(arrays["done"]), state, np.array(arrays["T"]), np.array(arrays["captured"])


def episode_log_bytes(run: int, T, captured, max_decisions: int) -> bytes:
    T = np.asarray(T, dtype=np.int64)
    table = pa.table({"run": np.full(len(T), run, dtype=np.int64), "episode": np.arange(len(T), dtype=np.int64),
                      "T": T, "T_over_Tmax": T / float(max_decisions), "captured": np.asarray(captured, dtype=bool)})
    buf = io.BytesIO()
    pq.write_table(table, buf)
    return buf.getvalue()


def _write_policies(d: Path, state: MmdState, c, plan, done: int, feature_set: str, latest: bool = True) -> dict:
    """Both policies after ``done`` games, and (``latest``) as the run's current policies."""
    out = {}
    for s, role in enumerate(SIDES):
        for path in (policy_path(d, role, done), policy_path(d, role))[:2 if latest else 1]:
            out[path.relative_to(d).as_posix()] = save_policy(
                path, state.xi[s] * c, critic=state.v[s] * c, advantage=state.w[s] * c, feature_scale=c,
                xi_scaled=state.xi[s], critic_scaled=state.v[s], advantage_scaled=state.w[s],
                magnet_scaled=state.magnet[s], role=np.array(role), scheme=np.array("mmd"),
                episodes=np.array(done, dtype=np.int64), run=np.array(plan["run"]),
                seed=np.array(plan["seed"], dtype=np.uint64), feature_set=np.array(feature_set))
    return out


def _new_manifest(params: Params, cfg: MmdConfig, plan: dict) -> dict:
    base = runs.new_manifest(params, runs.RunPlan())
    base.update({"format": MMD_FORMAT, "scheme": "mmd", "mmd": cfg.as_dict(), "plan": dict(plan), "files": {}})
    return base


def _check_resumable(manifest: dict, params: Params, cfg: MmdConfig, plan: dict, d: Path) -> None:
    if manifest.get("format") != MMD_FORMAT:
        raise ForeignWorkError(f"{d}: not an MMD run (format != {MMD_FORMAT!r})")
    if manifest.get("params_digest") != params.digest():
        raise ForeignWorkError(f"{d}: cannot resume with other parameters than the run was started with")
    if manifest.get("mmd") != cfg.as_dict():
        raise ForeignWorkError(f"{d}: cannot resume with other MMD hyperparameters ({cfg.as_dict()}) than the run "
                               f"was started with ({manifest.get('mmd')})")
    for name in ("run", "seed"):
        if manifest["plan"].get(name) != plan[name]:
            raise ForeignWorkError(f"{d}: cannot resume with {name} = {plan[name]}; the run was started with "
                                   f"{name} = {manifest['plan'].get(name)}")
    if plan["episodes_per_phase"] != manifest["plan"].get("episodes_per_phase"):
        raise ForeignWorkError(f"{d}: cannot resume with episodes_per_phase = {plan['episodes_per_phase']}; the run "
                               f"was started with {manifest['plan'].get('episodes_per_phase')}")
    if plan["phases"] < manifest["plan"].get("phases", 0):
        raise ForeignWorkError(f"{d}: cannot resume with phases = {plan['phases']}; the run was started "
                               f"with {manifest['plan']['phases']} (phases can only grow)")


def _repair(d: Path, params: Params, cfg: MmdConfig, plan: dict, files: dict, got, on_note) -> None:
    """Rewrite the files of the games done whose bytes differ from the manifest's record.

    The log and the policies after the checkpoint's ``done`` games come from the checkpoint; an
    older snapshot ``policies/EEEEEEE_<role>.npz`` is replayed from the first game (the run is
    deterministic), so it costs as many games as it lies from the start.  Files beyond the
    checkpoint are rewritten by the games that follow anyway."""
    done, state, T_all, cap_all = got
    c = feature_scale(params)
    bad = sorted(rel for rel, rec in files.items() if rel != "checkpoint.npz" and record_problem(d / rel, rec))
    snapshots = {rel: int(Path(rel).name[:7]) for rel in bad if _SNAPSHOT.fullmatch(rel)}
    if "episodes.parquet" in bad:
        files["episodes.parquet"] = atomic_write_bytes(runs.episodes_path(d), episode_log_bytes(
            plan["run"], T_all, cap_all, params.max_decisions))
    if set(bad) & {f"policies/{r}.npz" for r in SIDES} or done in snapshots.values():
        files.update(_write_policies(d, state, c, plan, done, params.features.set))
    older = sorted({e for e in snapshots.values() if e < done})
    replay, at = MmdState.uniform(c.shape[0]), 0
    for e in older:
        mmd_episodes(params, cfg, replay, range(at, e), seed=plan["seed"], key=(plan["run"],))
        files.update(_write_policies(d, replay, c, plan, e, params.features.set, latest=False))
        at = e
    rebuilt = [rel for rel in bad if rel in ("episodes.parquet", f"policies/{SIDES[0]}.npz", f"policies/{SIDES[1]}.npz")
               or snapshots.get(rel, done + 1) <= done]
    if rebuilt and on_note is not None:
        on_note(f"{d}: rebuilt {len(rebuilt)} damaged or missing file(s): {', '.join(rebuilt)}"
                + (f" (replayed {older[-1]} games)" if older else ""))


_SNAPSHOT = re.compile(r"policies/\d{7}_(pursuer|evader)\.npz")


def train_mmd_run(params: Params, out_dir, cfg: MmdConfig, *, run: int = 0, seed: int = 0, phases: int = 6,
                  episodes_per_phase: int = 5000, checkpoint_every: int = 250, resume: bool = False,
                  on_episode=None, on_note=None) -> Path:
    """Train one MMD run (module docstring) of ``phases x episodes_per_phase`` games into ``out_dir``.

    The equal budget of the alternating scheme: as many games, each one training both learners
    (``phases`` only counts games here; nothing alternates).  Checkpoints every
    ``checkpoint_every`` games and at the end; ``resume=True`` continues from the last checkpoint
    (``phases`` may grow) and first rebuilds every damaged or missing file of the games done
    (:func:`_repair`), telling ``on_note(message)``.  ``on_episode(k, T, captured)`` after every
    game.  Returns the folder.
    """
    for name, value, lo in (("run", run, 0), ("seed", seed, 0), ("phases", phases, 1),
                            ("episodes_per_phase", episodes_per_phase, 1), ("checkpoint_every", checkpoint_every, 1)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < lo:
            raise HydrotheoryError(f"{name} must be an integer >= {lo}, got {value!r}")
    d = Path(out_dir)
    episodes = int(phases) * int(episodes_per_phase)
    plan = {"run": int(run), "seed": int(seed), "phases": int(phases), "episodes_per_phase": int(episodes_per_phase),
            "episodes": episodes, "checkpoint_every": int(checkpoint_every)}
    if not d.parent.is_dir():
        raise HydrotheoryError(f"output folder {str(d.parent)!r} does not exist")
    manifest = None
    if runs.manifest_path(d).exists():
        if not resume:
            raise HydrotheoryError(f"{d}: a run already exists there; pass resume=True (--resume) to continue it")
        manifest = read_mmd_manifest(d)
        _check_resumable(manifest, params, cfg, plan, d)
    elif d.exists() and any(p.name != "run.lock" and not p.name.endswith(".tmp") for p in d.iterdir()):
        raise runs.ManifestDamaged(f"{d}: folder exists, is not empty and has no manifest; refusing to write into it")
    d.mkdir(exist_ok=True)
    with runs.RunLock(d):
        runs.remove_stale(d)
        got = _read_checkpoint(d, params, cfg, plan, on_note) if manifest is not None else None
        if manifest is None:
            manifest = _new_manifest(params, cfg, plan)
        else:
            manifest["resumed"].append({"time": runs._now(), "git": runs._git_state(), "phases": int(phases)})
            manifest["plan"].update(phases=int(phases), episodes=episodes, checkpoint_every=int(checkpoint_every))
            manifest["finished"] = None
        done, state, T_all, cap_all = got if got is not None else (
            0, MmdState.uniform(feature_width(params.features.set)), np.zeros(0, np.int64), np.zeros(0, bool))
        c, files = feature_scale(params), manifest.setdefault("files", {})
        if got is not None:
            _repair(d, params, cfg, plan, files, got, on_note)
        runs.write_manifest(d, manifest)
        while done < episodes:
            end = min(episodes, (done // checkpoint_every + 1) * checkpoint_every)
            T, cap = mmd_episodes(params, cfg, state, range(done, end), seed=seed, key=(run,), on_episode=on_episode)
            T_all, cap_all, done = np.concatenate([T_all, T]), np.concatenate([cap_all, cap]), end
            files["episodes.parquet"] = atomic_write_bytes(runs.episodes_path(d), episode_log_bytes(
                run, T_all, cap_all, params.max_decisions))
            files.update(_write_policies(d, state, c, plan, done, params.features.set))
            runs.write_manifest(d, manifest)
            _write_checkpoint(d, done, state, T_all, cap_all, params, cfg, plan)
        files["checkpoint.npz"] = file_record(_checkpoint_path(d))
        manifest["finished"] = runs._now()
        runs.write_manifest(d, manifest)
    return d


def read_mmd_manifest(d) -> dict:
    """The manifest of an MMD run directory, refused in one line if it is not one."""
    return runs.read_scheme_manifest(d, MMD_FORMAT, "plan", "an MMD")


def load_mmd_policies(d, episodes: int | None = None) -> dict:
    """{role: Policy} of an MMD run directory: the latest, or after ``episodes`` games."""
    from_file = {}
    for role in SIDES:
        with np.load(policy_path(d, role, episodes), allow_pickle=False) as z:
            from_file[role] = Policy(SOFTMAX, xi=np.array(z["xi"], dtype=np.float64), name=f"mmd {role}")
    return from_file
