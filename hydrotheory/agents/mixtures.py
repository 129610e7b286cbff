"""Mixtures of policies: a population with weights, played one member per game.

A :class:`Mixture` is what an equilibrium-seeking scheme outputs (the meta-Nash mixture of a
population, e.g. PSRO) and what a best response is trained against.  In every game the member
is drawn with the mixture's weights from the game's own member stream
``SeedSequence(seed, spawn_key=key + (MEMBER_STREAM,))``, independent of the game's stream, so a
one-member mixture plays exactly like its member.

Mixture files are JSON: ``{"format": "hydrotheory-mixture-v1", "policies": [KIND, ...],
"weights": [w, ...]}`` with each KIND a policy file (relative to the mixture file) or a baseline.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hydrotheory.agents.policies import Policy, parse_policy, real_array
from hydrotheory.core.errors import PolicyFileError
from hydrotheory.core.io import atomic_write_text
from hydrotheory.core.seeding import stream

__all__ = ["Mixture", "as_mixture", "load_mixture", "save_mixture", "MIXTURE_FORMAT", "MEMBER_STREAM"]

MIXTURE_FORMAT = "hydrotheory-mixture-v1"
#: The last spawn-key word of the member stream (games themselves use the key without it).
MEMBER_STREAM = 2**31 - 1


@dataclass(frozen=True)
class Mixture:
    """Policies with weights (non-negative, summing to 1)."""

    policies: tuple
    weights: np.ndarray
    name: str = "mixture"

    def __post_init__(self):
        w = real_array(self.weights, "mixture weights")
        if len(self.policies) == 0 or w.shape != (len(self.policies),):
            raise PolicyFileError(f"a mixture needs one weight per policy, got {len(self.policies)} policies "
                                  f"and weights of shape {w.shape}")
        if not np.all(np.isfinite(w)) or w.min() < 0 or not math.isclose(w.sum(), 1.0, rel_tol=0, abs_tol=1e-9):
            raise PolicyFileError(f"mixture weights must be >= 0 and sum to 1, got {w.tolist()}")
        object.__setattr__(self, "weights", w / w.sum())

    def member(self, seed: int, key: tuple) -> int:
        """Index of the member that plays game ``key`` under root ``seed``."""
        if len(self.policies) == 1:
            return 0
        u = stream(seed, tuple(key) + (MEMBER_STREAM,)).random()
        return int(min(np.searchsorted(np.cumsum(self.weights), u, side="right"), len(self.policies) - 1))


def as_mixture(side) -> Mixture:
    """A Mixture from a Mixture or a single Policy (weight 1)."""
    if isinstance(side, Mixture):
        return side
    if isinstance(side, Policy):
        return Mixture((side,), np.ones(1), name=side.name or "policy")
    raise PolicyFileError(f"expected a policy or a mixture, got {type(side).__name__}")


def load_mixture(path, role: str | None = None, allow_role_swap: bool = False) -> Mixture:
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError:
        raise PolicyFileError(f"{path}: no such mixture file") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise PolicyFileError(f"{path}: unreadable mixture file ({exc})") from None
    if not isinstance(data, dict) or data.get("format") != MIXTURE_FORMAT:
        raise PolicyFileError(f"{path}: not a hydrotheory mixture file (format {MIXTURE_FORMAT!r} expected)")
    specs, weights = data.get("policies"), data.get("weights")
    if not isinstance(specs, list) or not isinstance(weights, list) or not all(isinstance(s, str) for s in specs):
        raise PolicyFileError(f"{path}: 'policies' must be a list of KINDs and 'weights' a list of numbers")
    resolved = [str(path.parent / s) if s.endswith(".npz") and not Path(s).is_absolute() else s for s in specs]
    policies = tuple(parse_policy(s, role, allow_role_swap) for s in resolved)
    if not all(isinstance(w, (int, float)) and not isinstance(w, bool) for w in weights):
        raise PolicyFileError(f"{path}: weights must be numbers")
    try:
        return Mixture(policies, np.array(weights, dtype=np.float64), name=path.name)
    except PolicyFileError as exc:
        raise PolicyFileError(f"{path}: {exc}") from None


def save_mixture(path, specs, weights) -> None:
    """Write a mixture file of policy KINDs (paths relative to the file's folder) and weights."""
    atomic_write_text(path, json.dumps({"format": MIXTURE_FORMAT, "policies": list(specs),
                                        "weights": [float(w) for w in weights]}, indent=1) + "\n")
