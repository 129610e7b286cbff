"""``hydrotheory train``: independent runs of one training scheme.

``--scheme alternating`` (default): alternating pursuer / evader phases (Sec. III.B),
:mod:`hydrotheory.learning.phases`.  ``--scheme mmd``: both learners in the same games with magnetic
mirror descent (:mod:`hydrotheory.learning.mmd`), ``phases x episodes-per-phase`` games per run.
``--scheme psro``: policy-space response oracles (:mod:`hydrotheory.learning.psro`), two mixtures
and their members per run.  ``--opponent POLICY``: no alternation, each run trains one learner
against POLICY frozen (:func:`hydrotheory.learning.training.train_learner`, from xi = 0 or
``--init-policy``) and keeps it as a saved best response
(:func:`hydrotheory.learning.exploit.save_response`).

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
import sys
from pathlib import Path
from types import SimpleNamespace

import pandas as pd
from tqdm.auto import tqdm

from hydrotheory.commands._common import check_output_dir, params_from_args
from hydrotheory.commands.parsers.train import CHECKPOINT_EVERY, PAPER_PLAN, check_plan
from hydrotheory.core.errors import ForeignWorkError, HydrotheoryError, StorageError
from hydrotheory.core.io import differences, staging_dir, swap_dirs
from hydrotheory.core.params import Params
from hydrotheory.core.seeding import child_seed
from hydrotheory.agents.mixtures import load_mixture
from hydrotheory.agents.policies import load_policy, parse_policy
from hydrotheory.learning import runs
from hydrotheory.learning.exploit import (check_response_folder, init_state, response_identity, save_response,
                                          target_record)
from hydrotheory.learning.training import train_learner
from hydrotheory.learning.mmd import MmdConfig, read_mmd_manifest, train_mmd_run
from hydrotheory.learning.phases import train_runs
from hydrotheory.learning.psro import PsroPlan, read_psro_manifest, write_psro_run

_MMD_OPTIONS = (("mmd_eta", "eta"), ("mmd_alpha", "alpha"), ("mmd_magnet_rate", "magnet_rate"))
_PSRO_OPTIONS = (("psro_iterations", "iterations"), ("psro_episodes", "episodes"),
                 ("psro_eval_episodes", "eval_episodes"))
_RUN_DIR = re.compile(r"^run\d+$")
_OTHER = {"pursuer": "evader", "evader": "pursuer"}


def _run_dirs(out: Path) -> list[Path]:
    return sorted((p for p in out.iterdir() if p.is_dir() and _RUN_DIR.match(p.name)), key=lambda p: int(p.name[3:]))


def _started(d: Path) -> bool:
    """Whether a run folder holds more than a run killed before its manifest leaves (lock, temporaries)."""
    return any(p.name != "run.lock" and not p.name.endswith(".tmp") for p in d.iterdir())


def _stored(out: Path):
    """Plan and parameters of the existing runs (for --resume without explicit values); ({}, None) if
    no run got as far as its manifest."""
    dirs = _run_dirs(out)
    with_manifest = [d for d in dirs if runs.manifest_path(d).exists()]
    if not with_manifest:
        return {"runs": len(dirs)} if dirs else {}, None
    manifest = runs.read_manifest(with_manifest[0])
    plan = manifest["plan"]
    stored = {key: plan[key] for key in PAPER_PLAN if key != "runs"}
    stored["runs"] = len(dirs)
    try:
        return stored, Params.from_dict(manifest["params"])
    except HydrotheoryError as exc:
        raise HydrotheoryError(f"{runs.manifest_path(with_manifest[0])}: stored parameters refused ({exc})") from None


def _plan(args, out):
    """(plan dict, params): explicit options first, then the stored run (--resume), then the paper's."""
    explicit_params = bool(args.config or args.overrides)
    stored, stored_params = ({}, None)
    if args.resume:
        if not out.is_dir():
            raise HydrotheoryError(f"--resume: {str(out)!r} does not exist; nothing to resume")
        stored, stored_params = _stored(out)
    plan = {}
    for key in PAPER_PLAN:
        value = getattr(args, key)
        plan[key] = value if value is not None else stored.get(key, PAPER_PLAN[key])
    params = params_from_args(args) if explicit_params or stored_params is None else stored_params
    return plan, params


def _check_out(out: Path, resume: bool, args_of_check=None) -> None:
    check_output_dir(out, "--out")
    if resume or not out.exists():
        return
    leftovers = all(p.is_dir() and _RUN_DIR.match(p.name) and not _started(p) for p in out.iterdir())
    if not leftovers:
        raise _occupied(args_of_check, out)


def _scheme_options(args):
    """The scheme's own hyperparameters (validated: a bad value is refused naming its field); options
    of another scheme are refused."""
    scheme = getattr(args, "scheme", "alternating")
    for own, options in (("mmd", _MMD_OPTIONS), ("psro", _PSRO_OPTIONS)):
        if scheme != own:
            for attr, _ in options:
                if getattr(args, attr, None) is not None:
                    raise HydrotheoryError(f"--{attr.replace('_', '-')} applies only to --scheme {own}")
    if scheme == "mmd":
        return MmdConfig(**{f: getattr(args, a) for a, f in _MMD_OPTIONS if getattr(args, a) is not None})
    if scheme == "psro":
        return {f: getattr(args, a) for a, f in _PSRO_OPTIONS if getattr(args, a) is not None}
    return None


def _scheme(args, out: Path) -> str:
    """--scheme, else (with --resume) the scheme of the stored runs, else alternating."""
    if getattr(args, "scheme", None) is not None:
        return args.scheme
    if args.resume and out.is_dir():
        dirs = [d for d in _run_dirs(out) if runs.manifest_path(d).exists()]
        for name, reader in (("mmd", read_mmd_manifest), ("psro", read_psro_manifest)):
            try:
                if dirs and reader(dirs[0]):
                    return name
            except HydrotheoryError:
                pass                       # not this scheme: the alternating path says what is wrong
    return "alternating"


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


def _stored_any(out: Path):
    """(scheme, plan, params, scheme options) of the runs in ``out``; None: no run with a manifest."""
    scheme = _scheme(SimpleNamespace(scheme=None, resume=True), out)
    if scheme == "alternating":          # its option: where the runs' learners started
        plan, params = _stored(out)
        return None if params is None else (scheme, plan, params, _stored_start(out))
    plan, params, options = (_stored_mmd if scheme == "mmd" else _stored_psro)(out)
    return scheme, plan, params, options.as_dict() if scheme == "mmd" else options


def _stored_start(out: Path) -> str:
    """The policy file the stored alternating runs started from ('uniform': none)."""
    d = next(d for d in _run_dirs(out) if runs.manifest_path(d).exists())
    start = runs.read_manifest(d).get("start")
    return start["source"].get("target", "?") if isinstance(start, dict) else "uniform"


def _difference(args, out: Path) -> list[str] | None:
    """What differs between the runs stored in ``out`` and those the command asks for (its options,
    else the paper's plan and parameters); None: no run with a manifest there."""
    try:
        stored = _stored_any(out)
    except HydrotheoryError as exc:
        return [f"runs that cannot be read ({exc})"]
    if stored is None:
        return None
    scheme, plan, params, options = stored
    want = getattr(args, "scheme", None) or "alternating"
    if want != scheme:
        return [f"scheme ({scheme!r} there, {want!r} here)"]
    ours = {k: getattr(args, k) if getattr(args, k) is not None else PAPER_PLAN[k] for k in plan if k in PAPER_PLAN}
    words = differences({k: plan[k] for k in ours}, ours)
    words += differences(params.to_dict(), params_from_args(args).to_dict())[:4]
    if scheme == "mmd":
        words += differences({"mmd": options}, {"mmd": _scheme_options(args).as_dict()})
    elif scheme == "psro":
        words += differences({"psro": {k: options.get(k) for k in _scheme_options(args)}},
                             {"psro": _scheme_options(args)})
    else:
        ours = target_record(args.init_policy)["target"] if args.init_policy else "uniform"
        if ours != options:
            words.append(f"start policy ({options!r} there, {ours!r} here)")
    return words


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


def _train(args, out: Path) -> int:
    args.scheme = scheme = _scheme(args, out)
    if args.resume and scheme == "mmd" and args.checkpoint_every is None:
        args.checkpoint_every = _stored_mmd(out)[0]["checkpoint_every"]
    if args.checkpoint_every is None:
        args.checkpoint_every = CHECKPOINT_EVERY
    options = _scheme_options(args)
    if scheme == "alternating":
        return _run_alternating(args, out)
    stored, params = {}, params_from_args(args)
    if args.resume and scheme in ("mmd", "psro"):
        stored, stored_params, stored_options = (_stored_mmd if scheme == "mmd" else _stored_psro)(out)
        if not (args.config or args.overrides):
            params = stored_params
        if scheme == "mmd" and all(getattr(args, a) is None for a, _ in _MMD_OPTIONS):
            options = stored_options
        if scheme == "psro":
            options = {**stored_options, **options}
    plan = {key: getattr(args, key) if getattr(args, key) is not None else stored.get(key, PAPER_PLAN[key])
            for key in PAPER_PLAN}
    check_plan(plan, args)
    if scheme == "psro":
        for run_ in range(plan["runs"]):       # every plan validated before anything is written
            PsroPlan(**options, seed=child_seed(plan["seed"], run_))
    check_output_dir(out, "--out")
    if not args.resume and out.exists() and any(out.iterdir()):
        raise _occupied(args, out)
    if args.resume and not out.is_dir():
        raise HydrotheoryError(f"--resume: {str(out)!r} does not exist; nothing to resume")
    out.mkdir(parents=True, exist_ok=True)
    for run_ in range(plan["runs"]):       # one after another (--workers applies to alternating runs)
        d = runs.run_dir(out, run_)
        if scheme == "mmd":
            total = plan["phases"] * plan["episodes_per_phase"]
            with tqdm(total=total, unit="ep", desc=f"mmd run {run_}", dynamic_ncols=True) as bar:
                train_mmd_run(params, d, options, run=run_, seed=plan["seed"], phases=plan["phases"],
                              episodes_per_phase=plan["episodes_per_phase"],
                              checkpoint_every=args.checkpoint_every, resume=args.resume,
                              on_episode=lambda k, T, cap: bar.update(k + 1 - bar.n),
                              on_note=lambda msg: print(msg, file=sys.stderr))
            ep = pd.read_parquet(runs.episodes_path(d))
            last = min(500, len(ep))
            print(f"mmd run {run_}: {d}; mean T/Tmax over the last {last} games {ep.T_over_Tmax.tail(last).mean():.3f}; "
                  f"policies {d}/policies/pursuer.npz, evader.npz")
        else:
            psro_plan = PsroPlan(**options, seed=child_seed(plan["seed"], run_))
            write_psro_run(params, d, psro_plan, run=run_, root_seed=plan["seed"], resume=args.resume,
                           on_note=lambda msg: print(msg, file=sys.stderr, flush=True),
                           on_iteration=lambda i, st: print(f"psro run {run_}: iteration {i}/{psro_plan.iterations}, "
                                                            f"meta-game value {st.history[-1]['value']:.3f}",
                                                            flush=True))
            print(f"psro run {run_}: {d}; mixtures {d}/pursuers.json, evaders.json")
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


def _stored_mmd(out: Path):
    """(plan, params, MmdConfig) of an existing MMD run folder, for --resume without explicit values."""
    if not out.is_dir():
        raise HydrotheoryError(f"--resume: {str(out)!r} does not exist; nothing to resume")
    dirs = [d for d in _run_dirs(out) if runs.manifest_path(d).exists()]
    if not dirs:
        raise HydrotheoryError(f"--resume: {str(out)!r} holds no MMD run with a manifest")
    manifest = read_mmd_manifest(dirs[0])
    plan = manifest["plan"]
    stored = {"runs": len(_run_dirs(out)), "seed": plan["seed"], "phases": plan["phases"],
              "episodes_per_phase": plan["episodes_per_phase"], "checkpoint_every": plan["checkpoint_every"]}
    return stored, Params.from_dict(manifest["params"]), MmdConfig(**manifest["mmd"])


def _stored_psro(out: Path):
    """(plan, params, PSRO options) of an existing PSRO run folder, for --resume without explicit values."""
    dirs = [d for d in _run_dirs(out) if runs.manifest_path(d).exists()] if out.is_dir() else []
    if not dirs:
        raise HydrotheoryError(f"--resume: {str(out)!r} holds no PSRO run with a manifest")
    manifest = read_psro_manifest(dirs[0])
    stored = {"runs": len(_run_dirs(out)), "seed": manifest["plan"]["root_seed"]}
    options = {k: v for k, v in manifest["psro"].items() if k != "seed"}
    return stored, Params.from_dict(manifest["params"]), options


def _run_alternating(args, out: Path) -> int:
    plan, params = _plan(args, out)
    check_plan(plan, args)
    start = _run_start(args, params)
    _check_out(out, args.resume, args)
    try:
        train_runs(params, out, runs_=plan["runs"], seed=plan["seed"], phases=plan["phases"],
                   episodes_per_phase=plan["episodes_per_phase"], resume=args.resume,
                   workers=args.workers, progress=True,
                   checkpoint_every=args.checkpoint_every, trajectory_every=plan["trajectory_every"],
                   trajectory_last=plan["trajectory_last"], start=start)
    except StorageError as exc:
        if exc.errno in (errno.ENOSPC, errno.EDQUOT, errno.EFBIG):
            raise StorageError(f"{exc}; the runs keep their last checkpoint: free space, then rerun with "
                               f"--resume", exc.errno) from None
        raise
    print(summary_text(out, last=min(500, plan["episodes_per_phase"])))
    return 0


def _run_start(args, params):
    """The runs' start record for --init-policy FILE (its role: --learner, else the one it records), or None."""
    if args.init_policy is None:
        return None
    role = args.learner or load_policy(args.init_policy).role
    if not role:
        raise HydrotheoryError(f"--init-policy {args.init_policy!r} records no role; name the role it starts "
                               "with --learner pursuer or --learner evader")
    state = init_state(args.init_policy, role, params)
    return runs.start_record(role, {"xi": state.xi, "v": state.v, "w": state.w}, target_record(args.init_policy))


def summary_text(out, last: int = 500) -> str:
    """The per-phase table: mean T/Tmax of the last ``last`` episodes, one column per run."""
    data = runs.load_runs(out)
    table = runs.phase_summary(pd.concat([r.episodes for r in data], ignore_index=True), last=last)
    lines = [f"mean T/Tmax over the last {last} episodes of each phase (+- sem)",
             "phase  learner  " + "  ".join(f"{'run ' + str(r.run):>15s}" for r in data)]
    for phase, g in table.groupby("phase"):
        cells = {int(row.run): f"{row.mean_T_over_Tmax:.3f} +- {row.sem:.3f}" for row in g.itertuples()}
        lines.append(f"{phase:5d}  {runs.role_of_phase(int(phase)):7s}  "
                     + "  ".join(f"{cells.get(r.run, '-'):>15s}" for r in data))
    lines.append(f"policies: {out}/run<r>/policies/phaseNN_<pursuer|evader>.npz")
    return "\n".join(lines)
