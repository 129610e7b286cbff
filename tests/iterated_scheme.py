"""A learning scheme written for the tests, to show what adding one takes: this module and a registry
entry (``tests/test_scheme_registry.py`` adds it to :data:`hydrotheory.learning.schemes.SCHEMES`).

Simultaneous iterated best response: in round k both sides answer the other's policy of round
k - 1 with a fresh learner from xi = 0 (:func:`hydrotheory.learning.training.train_learner`,
``episodes_per_phase`` games, stream key ``(run, k, side)``), both starting uniform.  ``phases``
counts the rounds.  Its run folder is the common one: ``manifest.json`` naming the scheme,
``policies/roundKK_<role>.npz`` after every round and the sealed ``checkpoint.npz`` of
:func:`hydrotheory.learning.runs.seal_checkpoint`, so a resumed run ends with the same files.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from hydrotheory.agents.policies import load_policy, save_policy, softmax_policy
from hydrotheory.core.errors import ForeignWorkError
from hydrotheory.core.params import Params
from hydrotheory.learning import runs
from hydrotheory.learning.schemes.protocol import Job, Scheme, Stored
from hydrotheory.learning.training import train_learner
from hydrotheory.physics.sensing import feature_width

NAME = "iterated"
CHECKPOINT_FORMAT = "hydrotheory-iterated-checkpoint-v1"
_KEYS = ("params_digest", "seed", "run", "done", "pursuer", "evader")


def policy_file(d, k: int, role: str) -> Path:
    return Path(d) / "policies" / f"round{k:02d}_{role}.npz"


def _start(params: Params, d: Path, plan: dict, r: int, resume: bool):
    """(manifest, rounds done, xi of both sides) of a new or a resumed run."""
    zero = np.zeros((3, feature_width(params.features.set)))
    if not (resume and runs.manifest_path(d).exists()):
        manifest = runs.new_manifest(params, runs.RunPlan(run=r, seed=plan["seed"], phases=plan["phases"],
                                                          episodes_per_phase=plan["episodes_per_phase"]))
        manifest["scheme"] = NAME
        return manifest, 0, {"pursuer": zero, "evader": zero}
    if runs.recorded_scheme(d) != NAME:
        raise ForeignWorkError(f"{runs.manifest_path(d)}: not a run of the {NAME} scheme")
    manifest = runs.read_manifest(d)
    path = runs.checkpoint_path(d)
    arrays = runs.open_checkpoint(path, CHECKPOINT_FORMAT, NAME, _KEYS)
    runs.check_checkpoint_owner(path, arrays, {"params_digest": params.digest(), "seed": plan["seed"], "run": r})
    manifest["plan"]["phases"] = plan["phases"]
    return manifest, int(arrays["done"]), {role: np.array(arrays[role]) for role in runs.ROLES}


def train_one(params: Params, d: Path, plan: dict, r: int, resume: bool) -> Path:
    d.mkdir(parents=True, exist_ok=True)
    manifest, done, xi = _start(params, d, plan, r, resume)
    runs.write_manifest(d, manifest)
    for k in range(done, plan["phases"]):
        frozen = {role: softmax_policy(xi[role]) for role in runs.ROLES}
        xi = {role: train_learner(params, role, frozen["evader" if role == "pursuer" else "pursuer"],
                                  plan["episodes_per_phase"], seed=plan["seed"], key=(r, k, side)).policy.xi
              for side, role in enumerate(runs.ROLES)}
        for role in runs.ROLES:
            save_policy(policy_file(d, k + 1, role), xi[role], role=np.array(role), scheme=np.array(NAME))
        runs.seal_checkpoint(runs.checkpoint_path(d), CHECKPOINT_FORMAT, {
            "params_digest": np.array(params.digest()), "seed": np.array(plan["seed"], dtype=np.uint64),
            "run": np.array(r, dtype=np.int64), "done": np.array(k + 1, dtype=np.int64), **xi})
    return d


def _train(job: Job) -> list[Path]:
    return [train_one(job.params, runs.run_dir(job.out, r), job.plan, r, job.resume) for r in range(job.plan["runs"])]


def _stored(d) -> Stored:
    manifest = runs.read_manifest(d)
    plan = {k: manifest["plan"][k] for k in ("seed", "phases", "episodes_per_phase")}
    return Stored(plan, Params.from_dict(manifest["params"]))


def _snapshots(params: Params, seed: int, budget, work: Path) -> list:
    plan = {"seed": seed, "phases": budget.checkpoints, "episodes_per_phase": budget.chunk_games}
    d = train_one(params, work / "run", plan, 0, True)
    return [(2 * k * budget.chunk_games, load_policy(policy_file(d, k, "pursuer")),
             load_policy(policy_file(d, k, "evader"))) for k in range(1, budget.checkpoints + 1)]


SCHEME = Scheme(name=NAME, summary="iterated best response, both sides each round", flags=(),
                options=lambda values, params: None, identity=lambda options: {}, train=_train, stored=_stored,
                snapshots=_snapshots)
