"""``hydrotheory train``: independent runs of one learning scheme.

The scheme is looked up by name in :data:`hydrotheory.learning.schemes.SCHEMES` (``--scheme``;
default the paper's alternating phases, Sec. III.B); with ``--resume`` and no ``--scheme``, it is
the one the stored runs' manifests record.  Each scheme's own options (``--mmd-*``, ``--psro-*``,
``--init-policy``) are the flags its record lists; given to another scheme they are refused.
``--opponent POLICY``: no scheme, each run trains one learner against POLICY frozen
(:func:`hydrotheory.learning.training.train_learner`, from xi = 0 or ``--init-policy``) and keeps it
as a saved best response (:func:`hydrotheory.learning.exploitability.save_response`).

Its options, and the checks of their values that ``run`` relies on:
:mod:`hydrotheory.commands.parsers.train` (the command line runs them before importing this
module).

No finished runs are replaced unasked: an ``--out`` holding runs of another scheme, plan or
parameters is refused in one line naming what differs (without ``--resume`` by comparing the
stored plan with the command's; with it, by the runs' own checks).  ``--force`` trains the new
runs in a staging folder beside ``--out`` (:func:`hydrotheory.core.io.staging_dir`; a killed
``--force`` continues there when given again) and swaps them in only when all are complete, so
the old runs stay until then.
"""
from __future__ import annotations

import argparse
import copy
import errno
import re
from pathlib import Path

from hydrotheory.agents.mixtures import load_mixture
from hydrotheory.agents.policies import load_policy, parse_policy
from hydrotheory.commands._common import check_output_dir, params_from_args
from hydrotheory.commands.parsers.train import CHECKPOINT_EVERY, PAPER_PLAN, check_plan
from hydrotheory.core.errors import ForeignWorkError, HydrotheoryError, StorageError
from hydrotheory.core.io import differences, staging_dir, swap_dirs
from hydrotheory.learning import runs
from hydrotheory.learning.exploitability import (check_response_folder, init_state, response_identity, save_response,
                                                 target_record)
from hydrotheory.learning.schemes import SCHEMES, scheme_named
from hydrotheory.learning.schemes.protocol import Job, Scheme
from hydrotheory.learning.training import train_learner

_RUN_DIR = re.compile(r"^run\d+$")
_OTHER = {"pursuer": "evader", "evader": "pursuer"}


def _run_dirs(out: Path) -> list[Path]:
    return sorted((p for p in out.iterdir() if p.is_dir() and _RUN_DIR.match(p.name)), key=lambda p: int(p.name[3:]))


def _started(d: Path) -> bool:
    """Whether a run folder holds more than a run killed before its manifest leaves (lock, temporaries)."""
    return any(p.name != "run.lock" and not p.name.endswith(".tmp") for p in d.iterdir())


def _first_run(out: Path) -> Path | None:
    """The first run folder of ``out`` with a manifest (None: none got that far)."""
    if not out.is_dir():
        return None
    return next((d for d in _run_dirs(out) if runs.manifest_path(d).exists()), None)


# -- the scheme, its options and its plan ------------------------------------------------------------
def _scheme(args, out: Path) -> Scheme:
    """--scheme, else (with --resume) the scheme the stored runs record, else alternating; a
    --resume of runs another scheme wrote is refused naming their manifest and scheme."""
    first = _first_run(out) if args.resume else None
    stored = _recorded(first) if first is not None else None
    if getattr(args, "scheme", None) is None:
        return stored or scheme_named("alternating")
    want = scheme_named(args.scheme)
    if stored is not None and stored is not want:
        raise ForeignWorkError(f"{runs.manifest_path(first)}: runs of the {stored.name} scheme; --scheme {want.name} "
                               "cannot resume them")
    return want


def _recorded(d: Path) -> Scheme:
    """The scheme run folder ``d`` records; an unknown name is a damaged manifest (--force replaces it)."""
    name = runs.recorded_scheme(d)
    if name not in SCHEMES:
        raise runs.ManifestDamaged(f"{runs.manifest_path(d)}: records an unknown learning scheme {name!r} "
                                   f"(known: {', '.join(SCHEMES)})")
    return scheme_named(name)


def _explicit_values(args, scheme: Scheme) -> dict:
    """The scheme's own options given on the command line, by field; another scheme's are refused."""
    own = {dest for dest, _ in scheme.flags}
    for other in map(scheme_named, SCHEMES):
        for dest, _ in other.flags:
            if dest not in own and getattr(args, dest, None) is not None:
                raise HydrotheoryError(f"--{dest.replace('_', '-')} applies only to --scheme {other.name}")
    return {f: getattr(args, dest) for dest, f in scheme.flags if getattr(args, dest, None) is not None}


def _job(args, out: Path) -> Job:
    """The runs to train: explicit options first, then (--resume) the stored runs', then the paper's."""
    if args.resume and not out.is_dir():
        raise HydrotheoryError(f"--resume: {str(out)!r} does not exist; nothing to resume")
    scheme = _scheme(args, out)
    args.scheme = scheme.name
    values = _explicit_values(args, scheme)
    first = _first_run(out) if args.resume else None
    stored = scheme.stored(first) if first is not None else None
    kept = dict(stored.plan) if stored is not None else {}
    if args.resume and _run_dirs(out):
        kept["runs"] = len(_run_dirs(out))
    plan = {key: getattr(args, key) if getattr(args, key) is not None else kept.get(key, PAPER_PLAN[key])
            for key in PAPER_PLAN}
    if args.checkpoint_every is None:
        args.checkpoint_every = kept.get("checkpoint_every", CHECKPOINT_EVERY)
    check_plan(plan, args)
    plan["checkpoint_every"] = args.checkpoint_every
    explicit_params = bool(args.config or args.overrides)
    params = params_from_args(args) if explicit_params or stored is None else stored.params
    options = scheme.options({**(stored.values if stored is not None else {}), **values}, params)
    return Job(params, out, plan, options, resume=args.resume, workers=args.workers, say=_say)


def _say(message: str) -> None:
    print(message, flush=True)


FORCE_HINT = ("choose another --out, or replace the runs with --force (the new runs are trained beside them; the "
              "old runs stay until the new ones are complete)")


def run(args: argparse.Namespace) -> int:
    out = Path(args.out)
    if getattr(args, "opponent", None) is not None:
        return _train_against(args, out)
    if getattr(args, "force", False) and out.is_dir() and any(out.iterdir()):
        return _replace(args, out)
    try:
        return _train(args, out)
    except ForeignWorkError as exc:
        raise ForeignWorkError(f"{exc}; {FORCE_HINT}") from None
    except runs.ManifestDamaged as exc:
        raise runs.ManifestDamaged(f"{exc}; the run cannot be checked against its plan without it: train the runs "
                                   "again with --force (the old ones stay until the new ones are complete)") from None


def _replace(args, out: Path) -> int:
    """Train the runs of ``args`` in the staging folder of ``out`` (continuing a killed --force there),
    then swap them in."""
    stage = staging_dir(out)
    check_output_dir(stage, "the staging folder of --force")
    sub = copy.copy(args)
    sub.out, sub.force, sub.resume = str(stage), False, stage.is_dir() and any(stage.iterdir())
    try:
        rc = _train(sub, stage)
    except ForeignWorkError as exc:
        raise ForeignWorkError(f"{exc}; {str(stage)!r} is the staging folder of an earlier --force of another "
                               "plan: remove it, or give that plan again") from None
    swap_dirs(stage, out)
    print(f"replaced the runs in {out}")
    return rc


def _difference(args, out: Path) -> list[str] | None:
    """What differs between the runs stored in ``out`` and those the command asks for (its options,
    else the paper's plan and parameters); None: no run with a manifest there."""
    first = _first_run(out)
    if first is None:
        return None
    try:
        there = _recorded(first)
        stored = there.stored(first)
    except HydrotheoryError as exc:
        return [f"runs that cannot be read ({exc})"]
    want = scheme_named(getattr(args, "scheme", None) or "alternating")
    if want is not there:
        return [f"scheme ({there.name!r} there, {want.name!r} here)"]
    kept = {**stored.plan, "runs": len(_run_dirs(out))}
    ours = {k: getattr(args, k) if getattr(args, k) is not None else PAPER_PLAN[k] for k in kept if k in PAPER_PLAN}
    params = params_from_args(args)
    words = differences({k: kept[k] for k in ours}, ours)
    words += differences(stored.params.to_dict(), params.to_dict())[:4]
    return words + differences(stored.identity, want.identity(want.options(_explicit_values(args, want), params)))


def _occupied(args, out: Path) -> HydrotheoryError:
    """The refusal of an --out that holds runs, without --resume: what differs, and how to proceed."""
    words = _difference(args, out)
    if words is None:
        return HydrotheoryError(f"--out {str(out)!r} exists and is not empty; pass --resume to continue the runs "
                                "in it, or choose a new folder")
    if words:
        return ForeignWorkError(f"--out {str(out)!r} holds the runs of another plan ({', '.join(words)})")
    return HydrotheoryError(f"--out {str(out)!r} holds runs of this plan; pass --resume to continue them, "
                            "or --force to train them again from the start (the old runs stay until the new ones "
                            "are complete), or choose a new folder")


def _check_out(args, out: Path) -> None:
    """--out may be new, or hold only run folders killed before their manifest, or (--resume) runs."""
    check_output_dir(out, "--out")
    if args.resume or not out.exists():
        return
    if not all(p.is_dir() and _RUN_DIR.match(p.name) and not _started(p) for p in out.iterdir()):
        raise _occupied(args, out)


def _train(args, out: Path) -> int:
    job = _job(args, out)
    _check_out(args, out)
    out.mkdir(parents=True, exist_ok=True)
    try:
        scheme_named(args.scheme).train(job)
    except StorageError as exc:
        if exc.errno in (errno.ENOSPC, errno.EDQUOT, errno.EFBIG):
            raise StorageError(f"{exc}; the runs keep their last checkpoint: free space, then rerun with "
                               f"--resume", exc.errno) from None
        raise
    return 0


# -- one learner against a fixed opponent ------------------------------------------------------
def _recorded_role(spec: str) -> str:
    """The role a policy or mixture file records ('' for a KIND, or a file recording none)."""
    if spec.endswith(".npz"):
        return load_policy(spec).role
    if spec.endswith(".json"):
        roles = {p.role for p in load_mixture(spec).policies if p.role}
        return roles.pop() if len(roles) == 1 else ""
    return ""


def _learner_role(args) -> str:
    """--learner, else the seat facing the opponent file's role, else the --init-policy file's role, else pursuer."""
    facing = _recorded_role(args.opponent)
    guess = (_OTHER[facing] if facing else "") or (load_policy(args.init_policy).role if args.init_policy else "")
    role = args.learner or guess or "pursuer"
    if facing == role:
        raise HydrotheoryError(f"--opponent {args.opponent!r} holds {role} policies; the learner (--learner) must be "
                               f"the {_OTHER[role]}")
    return role


def _opponent_side(spec: str, role: str, params):
    seat = _OTHER[role]
    return load_mixture(spec, seat) if spec.endswith(".json") else parse_policy(spec, seat, params=params)


def _train_against(args, out: Path) -> int:
    """Runs of one learner against the fixed --opponent, each kept as a saved response (run<r>/ROLE.*)."""
    params = params_from_args(args)
    plan = {key: getattr(args, key) if getattr(args, key) is not None else PAPER_PLAN[key] for key in PAPER_PLAN}
    check_plan(plan, args)
    role = _learner_role(args)
    opponent = _opponent_side(args.opponent, role, params)
    start = init_state(args.init_policy, role, params) if args.init_policy else None
    idents = [_run_identity(args, params, role, plan, r) for r in range(plan["runs"])]
    check_output_dir(out, "--out")
    if out.is_dir():
        foreign = sorted(p.name for p in out.iterdir() if not (p.is_dir() and _RUN_DIR.match(p.name)))
        if foreign:
            raise HydrotheoryError(f"--out {str(out)!r} holds files that are no runs ({foreign[0]}); choose a new folder")
    for r, ident in enumerate(idents):
        check_response_folder(runs.run_dir(out, r), {role: ident}, "--out")
    M = plan["episodes_per_phase"]
    for r, ident in enumerate(idents):
        res = train_learner(params, role, opponent, M, seed=plan["seed"], key=(r,), state=start, progress=True)
        path = save_response(runs.run_dir(out, r), role, res, ident, params,
                             summary={"mean_T_over_Tmax_last": float((res.T[-min(500, M):] / params.max_decisions).mean())})
        print(f"run {r}: {role} against {args.opponent}, {M} games; mean T/Tmax over the last {min(500, M)} "
              f"{(res.T[-min(500, M):] / params.max_decisions).mean():.3f}; policy {path}")
    return 0


def _run_identity(args, params, role: str, plan: dict, r: int) -> dict:
    init = target_record(args.init_policy) if args.init_policy else None
    return response_identity(args.opponent, _OTHER[role], role, episodes=plan["episodes_per_phase"],
                             seed=plan["seed"], params=params, run=r, init_policy=init, command="train")
