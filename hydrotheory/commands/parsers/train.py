"""``hydrotheory train``: its options, the paper's plan, and the checks of the values given."""
from __future__ import annotations

from hydrotheory.commands.parsers.common import (MAX_EPISODES, add_param_options, check_int, check_seed,
                                                 check_workers)
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.learning.schemes import SCHEMES
from hydrotheory.learning.defaults import (MMD_ALPHA, MMD_ETA, MMD_MAGNET_RATE, PSRO_EPISODES, PSRO_EVAL_EPISODES,
                                           PSRO_ITERATIONS)

#: The paper's plan (Sec. III.B, Fig. 2a): 3 runs x 6 phases x M = 5000 episodes.
PAPER_PLAN = {"runs": 3, "phases": 6, "episodes_per_phase": 5000, "seed": 0,
              "trajectory_every": 250, "trajectory_last": 10}
CHECKPOINT_EVERY = 250
MAX_RUNS = 1000
ROLES = ("pursuer", "evader")
#: Options of the alternating and regularized schemes that a run against a fixed --opponent has no use for.
NOT_WITH_OPPONENT = ("phases", "checkpoint_every", "trajectory_every", "trajectory_last", "workers", "mmd_eta",
                     "mmd_alpha", "mmd_magnet_rate", "psro_iterations", "psro_episodes", "psro_eval_episodes")


def register(sub):
    p = sub.add_parser(
        "train", help="train pursuer and evader (alternating phases; or --scheme mmd / psro)",
        description="Train independent runs (run0, run1, ... under --out) of alternating phases: phase 1 the "
                    "pursuer against the frozen uniform evader, phase 2 the evader against the frozen phase-1 "
                    "pursuer, and so on. Runs go in parallel, one progress bar each; a per-phase summary is "
                    "printed at the end. With --resume, a killed run continues from its last checkpoint and "
                    "ends identical to an uninterrupted one, and damaged or missing files of a run are "
                    "rebuilt; the plan and parameters default to the stored ones. --scheme mmd: both learners learn in the "
                    "same games by magnetic mirror descent (phases x episodes-per-phase games per run; checkpoints, "
                    "and --resume continues a killed run identically and rebuilds damaged or missing files; "
                    "policies/pursuer.npz, evader.npz). --scheme psro: policy-space response "
                    "oracles (pursuers.json, evaders.json mixtures and their members; a checkpoint after every "
                    "iteration, and --resume continues a killed run identically and rebuilds its outputs). "
                    "--opponent POLICY: no alternation; each run trains one learner (--learner) against POLICY "
                    "frozen for --episodes-per-phase games, from xi = 0 or --init-policy, and keeps it as a "
                    "saved response (run<r>/ROLE.npz, ROLE_games.csv, ROLE.json; the format of exploit "
                    "--save-policy).")
    p.add_argument("--scheme", choices=tuple(SCHEMES), default=None,
                   help="alternating phases (default, Sec. III.B; with --resume: the stored run's scheme); mmd: magnetic mirror descent, both learners "
                        "in the same games, phases x episodes-per-phase games; psro: policy-space response "
                        "oracles (meta-Nash mixtures)")
    p.add_argument("--runs", type=int, default=None, help=f"independent runs (default {PAPER_PLAN['runs']})")
    p.add_argument("--phases", type=int, default=None, help=f"phases per run (default {PAPER_PLAN['phases']}; may grow on --resume)")
    p.add_argument("--episodes-per-phase", type=int, default=None, metavar="M", help="episodes per phase "
                   f"(default {PAPER_PLAN['episodes_per_phase']})")
    p.add_argument("--seed", type=int, default=None, help=f"root seed (default {PAPER_PLAN['seed']})")
    p.add_argument("--out", required=True, metavar="DIR", help="folder of the run directories")
    p.add_argument("--resume", action="store_true", help="continue the runs in DIR")
    p.add_argument("--force", action="store_true",
                   help="replace the runs in DIR (another plan, scheme or parameters) once the new ones are complete")
    p.add_argument("--workers", type=int, default=None,
                   help="processes (default: one per run, at most 4 per core); alternating only: mmd and psro "
                        "runs go one after another")
    p.add_argument("--checkpoint-every", type=int, default=None, metavar="K",
                   help=f"episodes between checkpoints (default {CHECKPOINT_EVERY}; phase ends always; mmd --resume: the stored "
                        "value; psro: after every iteration)")
    p.add_argument("--trajectory-every", type=int, default=None, metavar="K",
                   help="keep the trajectory of every K-th episode of a phase "
                        f"(default {PAPER_PLAN['trajectory_every']})")
    p.add_argument("--trajectory-last", type=int, default=None, metavar="N",
                   help=f"and of the last N episodes of each phase (default {PAPER_PLAN['trajectory_last']})")
    p.add_argument("--mmd-eta", type=float, default=None, help=f"mmd: actor step per decision (default {MMD_ETA:g})")
    p.add_argument("--mmd-alpha", type=float, default=None,
                   help=f"mmd: pull toward the magnet (default {MMD_ALPHA:g})")
    p.add_argument("--mmd-magnet-rate", type=float, default=None,
                   help=f"mmd: per-game move of the magnet toward the policy (default {MMD_MAGNET_RATE:g}: the "
                        "uniform magnet)")
    p.add_argument("--psro-iterations", type=int, default=None,
                   help=f"psro: response rounds (default {PSRO_ITERATIONS})")
    p.add_argument("--psro-episodes", type=int, default=None,
                   help=f"psro: training games of each response (default {PSRO_EPISODES})")
    p.add_argument("--psro-eval-episodes", type=int, default=None,
                   help=f"psro: games per cross-play entry (default {PSRO_EVAL_EPISODES})")
    p.add_argument("--opponent", metavar="POLICY",
                   help="train one learner against POLICY frozen (random, straight, actions:SEQ, pure-pursuit:N_P, "
                        "mirroring, tailgating, cue, FILE.npz or a mixture FILE.json): run r is the best response "
                        "of seed (--seed, r); --scheme mmd/psro, --phases, --resume, --force, --workers, "
                        "--checkpoint-every and --trajectory-* do not apply and are refused")
    p.add_argument("--learner", choices=ROLES, default=None,
                   help="with --opponent: the learning role (default: the seat facing the role the opponent's "
                        "file records, else the --init-policy file's role, else pursuer); with --init-policy "
                        "alone: the role the file starts (default: the role it records)")
    p.add_argument("--init-policy", metavar="FILE",
                   help="the learner starts from this policy file (weights, and critic where saved; its recorded "
                        "role must be the learner's) instead of xi = 0: with --opponent the one learner; in the "
                        "alternating phases that role's learner in every run, the other starting uniform "
                        "(kept in each run's manifest; --resume continues from it)")
    add_param_options(p)
    return p


def check_plan(plan, args) -> None:
    """Every number of the plan in its range (the message names the option and the range); a value
    still None (to come from the stored runs) is skipped."""
    check_int("--runs", plan["runs"], 1, MAX_RUNS)
    check_int("--phases", plan["phases"], 1, MAX_EPISODES)
    check_int("--episodes-per-phase", plan["episodes_per_phase"], 1, MAX_EPISODES)
    if None not in (plan["phases"], plan["episodes_per_phase"]) and \
            plan["phases"] * plan["episodes_per_phase"] > MAX_EPISODES:
        raise HydrotheoryError(f"--phases x --episodes-per-phase = {plan['phases'] * plan['episodes_per_phase']} "
                               f"episodes per run; allowed at most {MAX_EPISODES}")
    check_seed(plan["seed"])
    check_int("--trajectory-every", plan["trajectory_every"], 1, MAX_EPISODES)
    check_int("--trajectory-last", plan["trajectory_last"], 0, MAX_EPISODES)
    check_int("--checkpoint-every", args.checkpoint_every, 1, MAX_EPISODES)
    check_workers(args.workers)


def check(args) -> None:
    """The numbers given on the command line; the command checks the plan again once the stored
    runs (--resume) and the paper's values have filled it in."""
    check_opponent_options(args)
    check_plan({key: getattr(args, key) for key in PAPER_PLAN}, args)


def check_opponent_options(args) -> None:
    """--opponent, --learner and --init-policy, and the options that do not go with them."""
    if getattr(args, "opponent", None) is None:
        if args.init_policy is not None and args.scheme not in (None, "alternating"):
            raise HydrotheoryError(f"--init-policy applies to the alternating phases and to --opponent, not to "
                                   f"--scheme {args.scheme}")
        if args.learner is not None and args.init_policy is None:
            raise HydrotheoryError("--learner needs --opponent or --init-policy (the alternating phases start "
                                   "both learners at xi = 0, Sec. III.B)")
        return
    if args.scheme not in (None, "alternating"):
        raise HydrotheoryError(f"--opponent does not apply to --scheme {args.scheme} (both of its sides learn); "
                               "drop one of them")
    for flag in ("resume", "force"):
        if getattr(args, flag, False):
            raise HydrotheoryError(f"--{flag} does not apply with --opponent (each run is one saved response); "
                               "choose a new --out")
    for name in NOT_WITH_OPPONENT:
        if getattr(args, name, None) is not None:
            raise HydrotheoryError(f"--{name.replace('_', '-')} does not apply with --opponent (each run is one "
                                   "learner's --episodes-per-phase games)")
