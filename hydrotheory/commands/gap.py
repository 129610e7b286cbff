"""``hydrotheory gap PURSUER EVADER``: the duality gap of a pair, from trained best responses."""
from __future__ import annotations

import argparse
import json

from hydrotheory.agents.mixtures import Mixture, load_mixture
from hydrotheory.agents.policies import parse_policy
from hydrotheory.commands._common import (MAX_EPISODES, add_param_options, add_role_swap_option, check_int,
                                          check_output_file, check_seed, params_from_args)
from hydrotheory.core.io import atomic_write_text
from hydrotheory.learning.gap import duality_gap


def register(sub) -> None:
    p = sub.add_parser(
        "gap", help="duality gap G = max_e V(P, e) - min_p V(p, E) of a pursuer-evader pair",
        description="Train a fresh evader against PURSUER and a fresh pursuer against EVADER (the natural "
                    "actor-critic, from the uniform policy), evaluate both on fresh games and print "
                    "G = max_e V(P, e) - min_p V(p, E) with V = <T>/Tmax, and the bracket of the game value. "
                    "G is a lower bound that grows with --episodes. Each side is a policy .npz, a baseline "
                    "KIND (random, straight, actions:SEQ, pure-pursuit:N_P) or a mixture .json.")
    p.add_argument("pursuer", metavar="PURSUER")
    p.add_argument("evader", metavar="EVADER")
    p.add_argument("--episodes", type=int, default=10000, metavar="N", help="training games of each best response")
    p.add_argument("--eval-episodes", type=int, default=1000, metavar="M", help="fresh games of each evaluation")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json", metavar="FILE", help="also write the result as JSON")
    add_role_swap_option(p)
    add_param_options(p)
    p.set_defaults(func=run)


def _side(spec: str, role: str, allow_swap: bool):
    if spec.endswith(".json"):
        return load_mixture(spec, role, allow_swap)
    return parse_policy(spec, role, allow_swap)


def run(args: argparse.Namespace) -> int:
    params = params_from_args(args)
    check_int("--episodes", args.episodes, 1, MAX_EPISODES)
    check_int("--eval-episodes", args.eval_episodes, 2, MAX_EPISODES)
    check_seed(args.seed)
    if args.json:
        check_output_file(args.json, "--json")
    pursuer = _side(args.pursuer, "pursuer", args.allow_role_swap)
    evader = _side(args.evader, "evader", args.allow_role_swap)
    g = duality_gap(params, pursuer, evader, episodes=args.episodes, eval_episodes=args.eval_episodes,
                    seed=args.seed, progress=True)
    kind = lambda s: "mixture" if isinstance(s, Mixture) else "policy"  # noqa: E731
    print(f"V(P, E)          = {g.value:.4f} +- {g.value_sem:.4f}")
    print(f"max_e V(P, e)    = {g.upper:.4f} +- {g.upper_sem:.4f}   (evader best response, {g.episodes} games)")
    print(f"min_p V(p, E)    = {g.lower:.4f} +- {g.lower_sem:.4f}   (pursuer best response, {g.episodes} games)")
    print(f"duality gap G    = {g.gap:.4f} +- {g.gap_sem:.4f}   (a lower bound; game value in "
          f"[{g.lower:.4f}, {g.upper:.4f}])")
    if args.json:
        out = {"pursuer": args.pursuer, "evader": args.evader, "pursuer_kind": kind(pursuer),
               "evader_kind": kind(evader), **g.as_dict()}
        atomic_write_text(args.json, json.dumps(out, indent=1) + "\n")
    return 0
