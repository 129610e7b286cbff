"""``hydrotheory gap``: its options, and the checks that need no policy or parameters."""
from __future__ import annotations

from hydrotheory.commands.parsers.common import (MAX_EPISODES, add_param_options, add_role_swap_option, check_int,
                                                 check_seed)


def register(sub):
    p = sub.add_parser(
        "gap", help="duality gap G = max_e V(P, e) - min_p V(p, E) of a pursuer-evader pair",
        description="Train a fresh evader against PURSUER and a fresh pursuer against EVADER (the natural "
                    "actor-critic, from the uniform policy), evaluate both on fresh games and print "
                    "G = max_e V(P, e) - min_p V(p, E) with V = <T>/Tmax, and the bracket of the game value. "
                    "G is a lower bound that grows with --episodes. Each side is a policy .npz, a baseline "
                    "KIND (random, straight, actions:SEQ, pure-pursuit:N_P, mirroring, tailgating, cue) or a mixture .json.")
    p.add_argument("pursuer", metavar="PURSUER", help="the pursuer's side (a policy, KIND or mixture)")
    p.add_argument("evader", metavar="EVADER", help="the evader's side (a policy, KIND or mixture)")
    p.add_argument("--episodes", type=int, default=10000, metavar="N", help="training games of each best response (default 10000)")
    p.add_argument("--eval-episodes", type=int, default=1000, metavar="M", help="fresh games of each evaluation (default 1000)")
    p.add_argument("--seed", type=int, default=0, help="root seed of the training and evaluation games")
    p.add_argument("--json", metavar="FILE", help="also write the result as JSON")
    p.add_argument("--save-policy", metavar="DIR",
                   help="keep both best responses in DIR (created with missing parents): evader.npz answers "
                        "PURSUER, pursuer.npz answers EVADER, policy files every command reads; beside each "
                        "ROLE_games.csv (training and evaluation games) and ROLE.json (what it answers, budget, "
                        "seed, parameters); a DIR holding a response of another identity is refused")
    add_role_swap_option(p)
    add_param_options(p)
    return p


def check(args) -> None:
    """Games and seed; the parameters, the --json location and both sides are checked by the command."""
    check_int("--episodes", args.episodes, 1, MAX_EPISODES)
    check_int("--eval-episodes", args.eval_episodes, 2, MAX_EPISODES)
    check_seed(args.seed)
