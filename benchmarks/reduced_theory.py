"""Numbers: reduced model vs full dynamics, first passage, defense, cue pursuer.

    .venv/bin/python benchmarks/reduced_theory.py [--games 40] [--episodes 500] [--seed 0] [--part all]

Parts (``--part``): ``departure`` (how far and when the full dynamics with
dipoles leaves Eqs. 6-7), ``first-passage`` (mirroring capture times: reduced
MC, full simulation with/without flows, diffusion and Fokker-Planck
estimates), ``defense`` (stall separations and fixed points, checked in the
simulator), ``cue`` (cue-only pursuer vs random, pure pursuit N_p = 400, the
full-information kinematic pursuers and a learned pursuer).

Measured (2 shared cores, seed 0, defaults): departure 3 s, defense 2 s,
first-passage 62 s, cue 70 s.  Mirroring with v_p = v_e, no flows: reduced MC
= full simulation, <T>/Tmax = 0.248 +- 0.015 (500 games), Fokker-Planck
0.259, diffusion estimate 0.179; with dipoles 0.175 +- 0.013 (Fokker-Planck
with dipole terms 0.198).  Paper speeds: 0.143 +- 0.012 without flows
(Fokker-Planck 0.156), 0.131 +- 0.011 with (Fokker-Planck 0.133).
"""
from __future__ import annotations

import argparse
import math
import time

import numpy as np


def departure(params, games: int, seed: int) -> None:
    from hydrotheory.sim.game import episode_rng, random_start
    from hydrotheory.theory.reduced import compare_full_reduced, departure as depart

    for strategy in ("mirroring", "tailgating"):
        rows = []
        for k in range(games):
            acts = np.random.default_rng([seed, k]).integers(0, 3, params.max_decisions)
            fr = compare_full_reduced(params, strategy, acts, random_start(params, episode_rng(seed, k)))
            t1, R1, dR, dPhi = depart(fr, "paper", 0.01)
            t2, R2, _, _ = depart(fr, "paper", 0.1)
            dip = float(np.max(np.abs(fr.R_full - fr.R_dipole)))
            rows.append((t1 / params.T0, R1, t2 / params.T0, R2, dR, dPhi, dip, fr.t.iloc[-1] / params.T0))
        a = np.array(rows)
        print(f"{strategy}: {games} games with the paper's dipoles, Eqs. (6)-(7) vs full simulation")
        print(f"  |dR| > 0.01 first at t/T0: median {np.nanmedian(a[:, 0]):.3f} (R there {np.nanmedian(a[:, 1]):.3f})")
        print(f"  |dR| > 0.1  first at t/T0: median {np.nanmedian(a[:, 2]):.3f} (R there {np.nanmedian(a[:, 3]):.3f}),"
              f" never in {int(np.isnan(a[:, 2]).sum())} games")
        print(f"  max |dR| median {np.median(a[:, 4]):.3f}, max |dPhi| median {np.median(a[:, 5]):.3f};"
              f" game length median {np.median(a[:, 7]):.2f} T0")
        print(f"  with the exact dipole terms: max |dR| over all games {a[:, 6].max():.2e}")


def first_passage(params, n: int, seed: int, workers: int) -> None:
    from hydrotheory.theory import first_passage as fp

    t0 = time.perf_counter()
    table, _ = fp.first_passage_table(params, n, seed=seed, workers=workers)
    print(table.to_string(index=False, float_format=lambda x: f"{x:.4f}"))
    for case, over in (("v_p = v_e", [f"pursuer.v={params.evader.v!r}"]), ("paper speeds", [])):
        for hydro in (False, True):
            q = params.with_overrides(over + ([] if hydro else ["pursuer.D=0", "evader.D=0"]))
            t, S = fp.fokker_planck_survival(q, "mirroring", hydrodynamics=hydro)
            print(f"Fokker-Planck, {case}, {'dipole terms' if hydro else 'no flows'}: "
                  f"<T>/Tmax = {np.trapezoid(S, t) / q.Tmax:.4f}, capture fraction {1 - S[-1]:.4f}")
    print(f"({time.perf_counter() - t0:.0f} s)")


def defense(params) -> None:
    from hydrotheory.theory import defense as d

    for r in d.axis_stalls(params):
        print(f"  {r['configuration']:32s} R* = {r['R_star']:.4f}  max growth rate {r['max_growth_rate']:.4f}")
    for R, pe, pp in d.stall_points(params):
        ev = d.stall_stability(params, R, pe, pp)
        print(f"  fixed point R = {R:.4f}, Phi_e = {pe:+.4f}, Phi_p = {pp:+.4f}, eigenvalues {np.round(ev, 4)}")
    tr = d.play_straight(params, d.configuration_state(params, 2.4, 0.0, math.pi), 3000)
    print(f"  simulator, straight from behind from R = 2.4: R(300 time units) = {tr[-1, 7]:.5f}")
    tr = d.play_straight(params, d.configuration_state(params, 1.0, 0.0, 0.0), 3000)
    near = np.flatnonzero(np.abs(tr[:, 7] - 0.24) < 1e-3)
    print(f"  simulator, head-on from R = 1: |R - 0.24| < 1e-3 from t = {tr[near[0], 0]:.1f} "
          f"to {tr[near[-1], 0]:.1f}, min R {tr[:, 7].min():.4f}")
    _, _, Rs = d.stall_map(params, 361)
    print(f"  stall exists on {np.mean(np.isfinite(Rs)):.3f} of the (Phi_e, Phi_p) torus; "
          f"where it does, R* > Rc on {np.mean(Rs[np.isfinite(Rs)] > params.Rc):.3f}")


def cue(params, n: int, seed: int, workers: int) -> None:
    from hydrotheory.analysis import cue_control as cc
    from hydrotheory.analysis.baseline import scan_point
    from hydrotheory.sim.kinematic import kinematic_episodes
    from hydrotheory.agents.policies import pure_pursuit_policy, random_policy
    from hydrotheory.learning.training import train_learner

    print(cc.cue_scan(params, bands=(0.0, 0.2, 0.43, 0.7), betas=(5.0, 50.0), episodes=n, seed=seed,
                      workers=workers).to_string(index=False, float_format=lambda x: f"{x:.4f}"))
    print(cc.cue_scan(params, bands=(0.43,), offsets=tuple(np.arange(8) * math.pi / 4), episodes=n, seed=seed,
                      workers=workers).to_string(index=False, float_format=lambda x: f"{x:.4f}"))
    t0 = time.perf_counter()
    learned = train_learner(params, "pursuer", random_policy(), 5000, seed=0)
    print(f"learned pursuer trained in {time.perf_counter() - t0:.0f} s, "
          f"training <T>/Tmax last 500 = {learned.T[-500:].mean() / params.max_decisions:.4f}")
    table = cc.compare_pursuers(params, {"random": random_policy(), "pure pursuit N_p=400": pure_pursuit_policy(400),
                                         "cue b=0.43 beta=50": cc.cue_policy(params),
                                         "learned (5000 ep, seed 0)": learned.policy},
                                n, seed=seed, workers=workers)
    for strategy in ("mirroring", "tailgating"):
        T, cap = kinematic_episodes(params, strategy, random_policy(), n, seed=seed, workers=workers)
        table.loc[len(table)] = {"pursuer": f"full-information {strategy}", **scan_point(T, cap, params.max_decisions)}
    print(table.to_string(index=False, float_format=lambda x: f"{x:.4f}"))


def main() -> None:
    from hydrotheory.commands._common import default_workers
    from hydrotheory.core.params import Params

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--games", type=int, default=40, help="games for the departure statistics")
    ap.add_argument("--episodes", type=int, default=500, help="games per Monte Carlo point")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--part", default="all", choices=("all", "departure", "first-passage", "defense", "cue"))
    args = ap.parse_args()
    p, w = Params(), args.workers or default_workers()
    if args.part in ("all", "departure"):
        departure(p, args.games, args.seed)
    if args.part in ("all", "defense"):
        print("hydrodynamic defense (paper parameters)")
        defense(p)
    if args.part in ("all", "first-passage"):
        first_passage(p, args.episodes, args.seed, w)
    if args.part in ("all", "cue"):
        cue(p, args.episodes, args.seed, w)


if __name__ == "__main__":
    main()
