"""Policies as plain arrays plus a kind, so that compiled code can run them.

A :class:`Policy` is a kind plus the parameters that kind plays:

===============  ==============================================================
kind             fields used
===============  ==============================================================
RANDOM           none
STRAIGHT         none (always action 0)
SEQUENCE         ``actions``, the last one repeated
SOFTMAX          ``xi``, the weights of Eq. (8), shape (3, n): n = 13 (Table I) or 31 (extended)
PURE_PURSUIT     ``N_p``, the persistency of the randomized target (Sec. IV.A.1)
CONTROLLER       ``law`` (:mod:`.controllers`) and ``Gammas``, Gamma per decision, (1, n)
===============  ==============================================================

Compiled code receives the integer parameters of a kind packed as its *schedule*
(:meth:`Policy.schedule`: the actions of SEQUENCE, ``[N_p]`` of PURE_PURSUIT).

Actions are 0 (straight), 1 (``+``, counterclockwise, Omega = +varpi) and
2 (``-``, Omega = -varpi) (Sec. III).

Softmax-linear (Sec. III.A): pi(a|o) = exp(F(o).xi_a) / sum_b exp(F(o).xi_b).

Randomized pure pursuit (Sec. IV.A.1): the pursuer knows the evader's
bearing Phi_e only up to the 180-degree ambiguity; at decisions 0, N_p, 2N_p,
... it draws its target, the evader (Phi_e) or its image (Phi_e + pi), with
probability 1/2 each; at every decision it turns toward the target's bearing,
going straight when that bearing is within half a turn step varpi tau / 2.
"""
from __future__ import annotations

import math
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from hydrotheory.agents.controllers import GAMMA, LAW_CONSTRAINT, strategy_gamma
from hydrotheory.agents.cue import cue_weights
from hydrotheory.core.jit import leaf_jit
from hydrotheory.core.errors import PolicyFileError
from hydrotheory.core.params import FEATURE_SETS
from hydrotheory.physics.geometry import wrap_angle
from hydrotheory.physics.sensing import N_FEATURES, feature_width
from hydrotheory.core.io import atomic_savez

RANDOM, STRAIGHT, SEQUENCE, SOFTMAX, PURE_PURSUIT, CONTROLLER = range(6)
#: The action of a swimmer whose heading a controller imposes (no discrete action).
NO_ACTION = -1
N_ACTIONS = 3
POLICY_FORMAT = "hydrotheory-policy-v1"
_ACTION_CODES = {"0": 0, "+": 1, "-": 2}

__all__ = ["Policy", "RANDOM", "STRAIGHT", "SEQUENCE", "SOFTMAX", "PURE_PURSUIT", "N_ACTIONS",
           "random_policy", "straight_policy", "sequence_policy", "softmax_policy", "real_array",
           "pure_pursuit_policy", "cue_policy", "controller_policy", "CONTROLLER", "NO_ACTION", "parse_policy", "save_policy", "load_policy",
           "check_seat", "MAX_WEIGHT", "MAX_PERSISTENCY", "FEATURE_WIDTHS",
           "choose_action", "softmax_probs", "needs_features"]


#: Largest ``|xi|`` a policy file may hold: beyond it xi . F could overflow to inf inside the
#: softmax (features reach |D| / Rc^2 <= 1e25 within the parameter bounds); any meaningful
#: policy is deterministic long before (a logit gap of 1e3 is a certainty).
MAX_WEIGHT = 1e12
#: Largest persistency N_p: more than the decisions of any game (1e7), so every larger N_p
#: plays alike.
MAX_PERSISTENCY = 10**7
ROLES = ("pursuer", "evader")
#: Widths a softmax policy's xi may have: those of the feature sets (13 for Table I's, 31 for
#: ``extended``, Appendix B).
FEATURE_WIDTHS = tuple(sorted({feature_width(name) for name in FEATURE_SETS}))


@dataclass(frozen=True)
class Policy:
    kind: int
    xi: np.ndarray = field(default_factory=lambda: np.zeros((N_ACTIONS, N_FEATURES)))
    actions: np.ndarray = field(default_factory=lambda: np.zeros(1, dtype=np.int64))
    N_p: int = 0
    law: int = -1
    Gammas: np.ndarray = field(default_factory=lambda: np.zeros((1, 1)))
    name: str = ""
    role: str = ""      # the seat a policy file was trained for ("pursuer", "evader"; "" if none)
    features: str = ""  # the feature set (features.set) a policy file was trained with ("" if none)

    def schedule(self) -> np.ndarray:
        """The integer parameters compiled code reads: SEQUENCE's actions, ``[N_p]`` of pure pursuit."""
        if self.kind == PURE_PURSUIT:
            return np.array([self.N_p], dtype=np.int64)
        return np.asarray(self.actions, dtype=np.int64)


def random_policy() -> Policy:
    return Policy(RANDOM, name="random")


def straight_policy() -> Policy:
    return Policy(STRAIGHT, name="straight")


def sequence_policy(actions) -> Policy:
    arr = np.asarray(actions, dtype=np.int64)
    if arr.ndim != 1 or arr.size == 0 or arr.min() < 0 or arr.max() > 2:
        raise PolicyFileError("an action sequence needs at least one action, each 0, 1 (+) or 2 (-)")
    return Policy(SEQUENCE, actions=arr, name="actions")


def real_array(values, what: str) -> np.ndarray:
    """``values`` as float64, refusing complex, text, boolean and object entries (which numpy would
    truncate to their real part, or fail on later) in one line naming ``what``."""
    arr = np.asarray(values)
    if arr.dtype.kind not in "iuf":
        raise PolicyFileError(f"{what} must be real numbers, got an array of {arr.dtype}")
    return np.ascontiguousarray(arr, dtype=np.float64)


def softmax_policy(xi) -> Policy:
    xi = real_array(xi, "softmax weights xi")
    if xi.ndim != 2 or xi.shape[0] != N_ACTIONS or xi.shape[1] not in FEATURE_WIDTHS or not np.all(np.isfinite(xi)):
        shapes = " or ".join(f"(3, {n})" for n in FEATURE_WIDTHS)
        raise PolicyFileError(f"softmax weights xi must be finite with shape {shapes}, got {xi.shape}")
    return Policy(SOFTMAX, xi=xi, name="softmax-linear")


def cue_policy(params, band: float = 0.43, beta: float = 50.0, offset: float = 0.0) -> Policy:
    """The cue-only mirroring/tailgating pursuer (Appendix C, :mod:`hydrotheory.agents.cue`): a
    softmax-linear policy on sin gamma, cos gamma and the constant, for the evader of ``params``."""
    name = f"cue:b={band:g},beta={beta:g}" + (f",offset={offset:.3g}" if offset else "")
    return Policy(SOFTMAX, xi=softmax_policy(cue_weights(params, band, beta, offset)).xi, name=name)


def controller_policy(law: int, Gammas, name: str = "controller") -> Policy:
    """A full-information controller: heading law ``law`` with Gamma per decision (last repeated)."""
    arr = np.ascontiguousarray(Gammas, dtype=np.float64).reshape(1, -1)
    if arr.size == 0 or not np.all(np.isfinite(arr)):
        raise PolicyFileError("a controller needs a non-empty array of finite Gamma angles")
    return Policy(CONTROLLER, law=int(law), Gammas=arr, name=name)


def pure_pursuit_policy(n_p: int) -> Policy:
    if isinstance(n_p, bool) or int(n_p) != n_p or not 1 <= n_p <= MAX_PERSISTENCY:
        raise PolicyFileError(f"pure-pursuit persistency N_p must be an integer in [1, {MAX_PERSISTENCY}], "
                              f"got {n_p!r}")
    return Policy(PURE_PURSUIT, N_p=int(n_p), name=f"pure-pursuit:{n_p}")


def parse_policy(spec: str, seat: str | None = None, allow_swap: bool = False, params=None) -> Policy:
    """Policy from a command-line KIND: random, straight, actions:SEQ, pure-pursuit:N_P, mirroring,
    tailgating (the full-information controllers of Appendix C, heading law of the constraint),
    cue (the pursuer that holds them from the strain cue alone, :func:`cue_policy`: it needs the
    game's ``params``), FILE.npz.

    ``seat`` and ``allow_swap`` go to :func:`load_policy` for a file.
    """
    if spec == "cue":
        if seat == "evader":
            raise PolicyFileError("cue is a pursuer's law (it holds the evader's strain cue); give it to the pursuer")
        if params is None:
            raise PolicyFileError("the cue pursuer needs the game's parameters (the sign of the evader's dipole)")
        return cue_policy(params)
    if spec in GAMMA:
        return controller_policy(LAW_CONSTRAINT, [strategy_gamma(spec)], name=spec)
    if spec == "random":
        return random_policy()
    if spec == "straight":
        return straight_policy()
    if spec.startswith("actions:"):
        codes = [c.strip() for c in spec[len("actions:"):].split(",")]
        bad = [c for c in codes if c not in _ACTION_CODES]
        if bad or not codes:
            raise PolicyFileError(f"actions:SEQ takes a comma-separated list of 0, +, -; got {bad[0]!r}"
                                  if bad else "actions:SEQ needs at least one action")
        return sequence_policy([_ACTION_CODES[c] for c in codes])
    if spec.startswith("pure-pursuit:"):
        raw = spec[len("pure-pursuit:"):]
        try:
            n_p = int(raw)
        except ValueError:
            raise PolicyFileError(f"pure-pursuit:N_P needs an integer N_P in [1, {MAX_PERSISTENCY}], "
                                  f"got {raw!r}") from None
        return pure_pursuit_policy(n_p)
    if spec.endswith(".npz"):
        return load_policy(spec, seat, allow_swap)
    raise PolicyFileError(
        f"unknown policy {spec!r}; use random, straight, actions:SEQ, pure-pursuit:N_P, mirroring, tailgating, "
        "cue or a .npz file")


def save_policy(path, xi, **extra) -> dict:
    """Write a softmax-linear policy as .npz (no pickle), atomically; returns the file's record.

    A ``role`` entry among ``extra`` records the seat the policy was trained for.
    """

    xi = softmax_policy(xi).xi
    arrays = {k: np.asarray(v) for k, v in extra.items()}
    return atomic_savez(path, format=np.array(POLICY_FORMAT), kind=np.array("softmax-linear"), xi=xi, **arrays)


def _read_policy_arrays(path: Path) -> tuple[np.ndarray, str, str]:
    """(xi, recorded role, feature set) of a policy file; anything but a hydrotheory policy .npz is refused."""
    try:
        data = np.load(path, allow_pickle=False)
        if not isinstance(data, np.lib.npyio.NpzFile):
            raise PolicyFileError(f"{path}: not a policy .npz archive (a bare .npy array)")
        with data:
            keys = set(data.files)
            if "format" not in keys or str(data["format"]) != POLICY_FORMAT:
                raise PolicyFileError(f"{path}: not a hydrotheory policy file (missing or foreign 'format')")
            if "xi" not in keys:
                raise PolicyFileError(f"{path}: policy file has no 'xi' weights")
            xi = real_array(data["xi"], "its weights xi")
            role = str(data["role"]) if "role" in keys and data["role"].ndim == 0 else ""
            # files from before feature sets were all trained on Table I
            features = str(data["feature_set"]) if "feature_set" in keys and data["feature_set"].ndim == 0 else "table1"
    except PolicyFileError as exc:
        raise (exc if str(exc).startswith(str(path)) else PolicyFileError(f"{path}: {exc}")) from None
    except FileNotFoundError:
        raise PolicyFileError(f"{path}: no such policy file") from None
    except IsADirectoryError:
        raise PolicyFileError(f"{path}: is a folder, not a policy file") from None
    except ValueError as exc:  # numpy refuses object arrays without allow_pickle
        raise PolicyFileError(f"{path}: refused, it needs pickle or is malformed ({exc})") from None
    except (OSError, zipfile.BadZipFile, EOFError, KeyError, TypeError) as exc:
        raise PolicyFileError(f"{path}: unreadable policy file ({exc})") from None
    return xi, role, features


def load_policy(path, seat: str | None = None, allow_swap: bool = False) -> Policy:
    """Read a softmax-linear policy file; unreadable, foreign, pickled or overflowing files are refused.

    With ``seat`` ("pursuer" or "evader"), a file recording the other role is refused
    unless ``allow_swap``.
    """
    path = Path(path)
    xi, role, features = _read_policy_arrays(path)
    try:
        pol = softmax_policy(xi)
    except PolicyFileError as exc:
        raise PolicyFileError(f"{path}: {exc}") from None
    if np.abs(pol.xi).max() > MAX_WEIGHT:
        raise PolicyFileError(f"{path}: weights |xi| = {np.abs(pol.xi).max():g} exceed the allowed "
                              f"{MAX_WEIGHT:g} (they would overflow the softmax)")
    if role not in ("", *ROLES):
        raise PolicyFileError(f"{path}: unknown recorded role {role!r}; allowed: {', '.join(ROLES)}")
    if features not in FEATURE_SETS:
        raise PolicyFileError(f"{path}: unknown feature set {features!r}; allowed: {', '.join(FEATURE_SETS)}")
    if pol.xi.shape[1] != feature_width(features):
        raise PolicyFileError(f"{path}: xi has {pol.xi.shape[1]} feature columns, but feature set {features!r} "
                              f"has {feature_width(features)}")
    return check_seat(Policy(SOFTMAX, xi=pol.xi, name=path.name, role=role, features=features), seat, allow_swap,
                      path)


def check_seat(policy: Policy, seat: str | None, allow_swap: bool = False, where=None) -> Policy:
    """Refuse a policy file trained for the other seat (``allow_swap``: play it there on purpose)."""
    if seat is None or not policy.role or policy.role == seat or allow_swap:
        return policy
    article = "an" if policy.role[0] in "aeiou" else "a"
    raise PolicyFileError(f"{where or policy.name}: the file holds {article} {policy.role} policy, given the "
                          f"{seat}'s seat; pass --allow-role-swap to play it there on purpose")


def needs_features(kind: int) -> bool:
    return kind == SOFTMAX


@leaf_jit
def softmax_probs(xi, F, out):
    """pi(a|o) of the softmax-linear policy (Sec. III.A), into ``out`` (length 3)."""
    best = -1e300
    for a in range(N_ACTIONS):
        z = 0.0
        for j in range(F.shape[0]):
            z += xi[a, j] * F[j]
        out[a] = z
        best = max(best, z)
    tot = 0.0
    for a in range(N_ACTIONS):
        out[a] = math.exp(out[a] - best)
        tot += out[a]
    for a in range(N_ACTIONS):
        out[a] /= tot


@leaf_jit
def sample_from(probs, u):
    if u < probs[0]:
        return 0
    if u < probs[0] + probs[1]:
        return 1
    return 2


@leaf_jit
def pursue_target(bearing, half_step):
    """Action turning toward a target at ``bearing``; straight within half a turn step."""
    if abs(bearing) <= half_step:
        return 0
    return 1 if bearing > 0.0 else 2


@leaf_jit
def choose_action(kind, schedule, xi, k, F, bearing, half_step, pstate, probs, rng):
    """Action of a policy at decision k.

    schedule: :meth:`Policy.schedule`; xi: softmax weights; F: features; bearing: true bearing of the opponent (used only by pure
    pursuit); half_step: varpi tau / 2; pstate[0]: pure-pursuit target offset
    (0 evader, pi image), redrawn here every N_p decisions; probs: scratch.
    """
    if kind == RANDOM:
        return min(int(rng.random() * 3.0), 2)
    if kind == STRAIGHT:
        return 0
    if kind == SEQUENCE:
        return schedule[min(k, schedule.shape[0] - 1)]
    if kind == SOFTMAX:
        softmax_probs(xi, F, probs)
        return sample_from(probs, rng.random())
    if kind == PURE_PURSUIT:
        if k % schedule[0] == 0:
            pstate[0] = math.pi if rng.random() < 0.5 else 0.0
        return pursue_target(wrap_angle(bearing + pstate[0]), half_step)
    return NO_ACTION
