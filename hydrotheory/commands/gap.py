"""``hydrotheory gap PURSUER EVADER``: the duality gap of a pair, from trained best responses.

Its options, and the checks of their values that ``run`` relies on:
:mod:`hydrotheory.commands.parsers.gap` (the command line runs them before importing this module).
"""
from __future__ import annotations

import argparse
import contextlib
import json

from hydrotheory.agents.mixtures import Mixture, load_mixture
from hydrotheory.agents.policies import parse_policy
from hydrotheory.commands._common import check_output_file, params_from_args
from hydrotheory.core.entry import output_lock
from hydrotheory.core.io import atomic_write_text
from hydrotheory.learning.exploitability import (check_response_folder, gap_responses, response_identity,
                                                 save_response)


def _side(spec: str, role: str, allow_swap: bool, params):
    if spec.endswith(".json"):
        return load_mixture(spec, role, allow_swap)
    return parse_policy(spec, role, allow_swap, params)


def run(args: argparse.Namespace) -> int:
    params = params_from_args(args)
    if args.json:
        check_output_file(args.json, "--json")
    pursuer = _side(args.pursuer, "pursuer", args.allow_role_swap, params)
    evader = _side(args.evader, "evader", args.allow_role_swap, params)
    identities = _identities(args, params) if args.save_policy else None
    with output_lock(args.save_policy, "--save-policy") if args.save_policy else contextlib.nullcontext():
        if identities is not None:     # under the lock: no other writer finishes there meanwhile
            check_response_folder(args.save_policy, identities)
        g, responses = gap_responses(params, pursuer, evader, episodes=args.episodes,
                                     eval_episodes=args.eval_episodes, seed=args.seed, progress=True)
        _print(g)
        if identities is not None:
            summary = {"gap": g.as_dict(), "pursuer": args.pursuer, "evader": args.evader}
            for role, (learner, T) in responses.items():
                path = save_response(args.save_policy, role, learner, identities[role], params, eval_T=T,
                                     summary=summary)
                print(f"best {role} response {path}")
    if args.json:
        out = {"pursuer": args.pursuer, "evader": args.evader, "pursuer_kind": _kind(pursuer),
               "evader_kind": _kind(evader), **g.as_dict()}
        atomic_write_text(args.json, json.dumps(out, indent=1) + "\n")
    return 0


def _kind(side) -> str:
    return "mixture" if isinstance(side, Mixture) else "policy"


def _identities(args, params) -> dict:
    """Each best response's identity: the evader answers PURSUER, the pursuer answers EVADER."""
    common = dict(episodes=args.episodes, seed=args.seed, params=params, eval_episodes=args.eval_episodes,
                  command="gap")
    return {"evader": response_identity(args.pursuer, "pursuer", "evader", **common),
            "pursuer": response_identity(args.evader, "evader", "pursuer", **common)}


def _print(g) -> None:
    print(f"V(P, E)          = {g.value:.4f} +- {g.value_sem:.4f}")
    print(f"max_e V(P, e)    = {g.upper:.4f} +- {g.upper_sem:.4f}   (evader best response, {g.episodes} games)")
    print(f"min_p V(p, E)    = {g.lower:.4f} +- {g.lower_sem:.4f}   (pursuer best response, {g.episodes} games)")
    print(f"duality gap G    = {g.gap:.4f} +- {g.gap_sem:.4f}   (a lower bound; game value in "
          f"[{g.lower:.4f}, {g.upper:.4f}])")
