"""``hydrotheory gap PURSUER EVADER``: the duality gap of a pair, from trained best responses.

Its options, and the checks of their values that ``run`` relies on:
:mod:`hydrotheory.commands.parsers.gap` (the command line runs them before importing this module).
"""
from __future__ import annotations

import argparse
import json

from hydrotheory.agents.mixtures import Mixture, load_mixture
from hydrotheory.agents.policies import parse_policy
from hydrotheory.commands._common import check_output_file, params_from_args
from hydrotheory.core.io import atomic_write_text
from hydrotheory.learning.gap import duality_gap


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
