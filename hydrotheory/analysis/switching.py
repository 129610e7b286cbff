r"""The switch of Fig. 3: a pursuer that tailgates and then mirrors.

:func:`hydrotheory.analysis.strategies.find_switch` finds every switch between mirroring
(:math:`\Sigma = \Phi_e + \Phi_p \approx 0`) and tailgating (:math:`\Sigma \approx \pi`, Eq. C1);
Fig. 3 shows the first from tailgating to mirroring.  The search lives here, below the figures,
so that the episode is chosen with the data and :mod:`hydrotheory.figures.fig3_switching` only
draws it.  :func:`switching_episode` finds the episode Fig. 3 shows, among the stored trajectories of
training runs (loaded by :func:`hydrotheory.learning.runs.load_runs`), else in fresh games of a
phase-1 pursuer.
"""
from __future__ import annotations

import numpy as np

from tqdm.auto import tqdm

from hydrotheory.analysis.strategies import MIRRORING, TAILGATING, Switch, find_switch, label_segments
from hydrotheory.sim.game import play_episode

__all__ = ["tail_to_mirror_switch", "switching_episode"]


def tail_to_mirror_switch(traj, params) -> Switch | None:
    """The first tailgating -> mirroring switch of the trajectory, or ``None``."""
    for sw in find_switch(np.asarray(traj, dtype=float), params):
        if sw.before == "tailgating" and sw.after == "mirroring":
            return sw
    return None


def _switch_score(traj, params, sw, captured):
    """Rank switching episodes like Fig. 3's: captured, one clean switch away from the ends.

    Key, best largest: captured; switch in the middle 80 % of the game; fewest
    switches; share of the game labelled mirroring or tailgating; switch nearest
    the middle.
    """
    n = max(len(traj), 1)
    frac = sw.index / max(n - 1, 1)
    held = sum(s.end - s.start for s in label_segments(traj, params) if s.label in (MIRRORING, TAILGATING))
    return (bool(captured), 0.1 <= frac <= 0.9, -len(find_switch(traj, params)), round(held / n, 2),
            -abs(frac - 0.5))


def _clean(score) -> bool:
    return score[0] and score[1] and score[2] == -1


def _stored_switch(runs, params):
    best = None
    for r in runs:
        for t in r.trajectories:
            sw = tail_to_mirror_switch(t.data, params)
            if sw is None:
                continue
            score = _switch_score(t.data, params, sw, t.captured)
            if best is None or score > best[0]:
                best = (score, t.data, f"run{t.run} phase {t.phase} episode {t.episode}, stored")
    return best


def _fresh_switch(run, params, search, seed, progress):
    """Fresh games of ``run``'s phase-1 pursuer against the (still uniform) phase-1 evader."""
    pursuer, evader = run.policies.get((1, "pursuer")), run.policies.get((1, "evader"))
    if pursuer is None or evader is None:
        return None
    best = None
    for k in tqdm(range(search), desc="fig3: searching a switch", unit="game", disable=not progress, leave=False):
        res = play_episode(params, pursuer, evader, seed=seed, episode=k, trajectory=True)
        sw = tail_to_mirror_switch(res.trajectory, params)
        if sw is None:
            continue
        score = _switch_score(res.trajectory, params, sw, res.captured)
        if best is None or score > best[0]:
            best = (score, res.trajectory,
                    f"run{run.run} phase-1 pursuer vs phase-1 evader, seed {seed}, game {k}")
        if _clean(score):
            break
    return best


def switching_episode(runs, params, search=400, seed=0, progress=False):
    """A tailgating -> mirroring episode for Fig. 3: ``(trajectory, label, info)``, trajectory None if none.

    The stored trajectories are searched first (ranked by :func:`_switch_score`);
    unless one is a captured game with a single switch away from its ends,
    ``search`` fresh games of the first run's phase-1 pursuer are played
    (``seed``, episodes 0, 1, ...), stopping at the first such game.
    """
    best = _stored_switch(runs, params)
    if best is None or not _clean(best[0]):
        fresh = _fresh_switch(runs[0], params, search, seed, progress)
        if fresh is not None and (best is None or fresh[0] > best[0]):
            best = fresh
    if best is None:
        return None, "", {"found": False, "reason": f"no tailgating -> mirroring switch in the stored "
                                                    f"trajectories nor in {search} fresh phase-1 games"}
    _, traj, label = best
    sw = tail_to_mirror_switch(traj, params)
    return traj, label, {"found": True, "label": label, "switch_t_over_Tmax": float(sw.t / params.Tmax),
                         "switch_index": int(sw.index), "captured": bool(best[0][0])}
