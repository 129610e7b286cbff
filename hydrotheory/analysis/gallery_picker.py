"""Which stored episode illustrates which strategy of Fig. 2(b)-(m).

The picker never looks at pictures: every stored trajectory is labelled by the
strategy recognition of :mod:`hydrotheory.analysis.strategies` (mirroring, tailgating,
switches, hydrodynamic defense, linear escape, twirling), summarised as the
fraction of its duration each label covers (:func:`describe_episode`), and each
panel of the caption of Fig. 2 is a rule over those summaries
(:data:`PANELS`): who won, which labels must be present, which count for or
against.  :func:`pick_gallery` fills the panels with distinct episodes, the
panels with fewest candidates first, each taking its best-scoring candidate;
ties go to the earliest (run, phase, episode), so the choice is deterministic.
A panel without any candidate stays empty (``None``) rather than showing a
wrong strategy; :func:`fill_gallery` then offers the empty panels to other games (the designed
controllers of :mod:`hydrotheory.analysis.designed_games`), whose ``source`` names them.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from hydrotheory.analysis.strategies import find_switch, label_segments

__all__ = ["EpisodeSummary", "PanelRule", "PANELS", "describe_episode", "candidates", "pick_gallery", "fill_gallery"]

MIR, TAIL, SWITCH = "mirroring", "tailgating", "switching"
DEF, LIN, TWIRL = "hydrodynamic_defense", "linear_escape", "twirling"
CLOSE = "close_encounter"     # R came within a few Rc without capture (Fig. 2i)


@dataclass(frozen=True)
class EpisodeSummary:
    """Strategy content of one stored episode."""

    run: int
    phase: int
    episode: int
    captured: bool
    T_over_Tmax: float
    coverage: dict = field(default_factory=dict)   # label -> fraction of the episode's rows
    switches: int = 0
    source: str = ""          # where a game not of a training run comes from (its caption)

    @property
    def labels(self) -> set:
        found = {k for k, v in self.coverage.items() if v > 0}
        return found | ({SWITCH} if self.switches else set())

    @property
    def key(self) -> tuple:
        return (self.run, self.phase, self.episode)

    def caption(self) -> str:
        return self.source or f"run{self.run + 1} ph{self.phase} ep{self.episode}"


@dataclass(frozen=True)
class PanelRule:
    """A panel of Fig. 2: its winner, required labels, and what scores for and against."""

    letter: str
    title: str
    pursuer_wins: bool
    requires: tuple
    favours: tuple = ()
    penalises: tuple = ()
    excludes: tuple = ()

    def accepts(self, s: EpisodeSummary) -> bool:
        return (s.captured == self.pursuer_wins and set(self.requires) <= s.labels
                and not set(self.excludes) & s.labels)

    def score(self, s: EpisodeSummary) -> float:
        cov = s.coverage
        return (sum(cov.get(k, 0.0) for k in self.requires + self.favours)
                - sum(cov.get(k, 0.0) for k in self.penalises) + 0.1 * s.switches * (SWITCH in self.requires))


#: Fig. 2 caption: (b)-(g) winning pursuit, (h)-(m) winning evasion strategies.
PANELS = (
    PanelRule("b", "mirroring", True, (MIR,), penalises=(TAIL, DEF), excludes=(LIN, TWIRL)),
    PanelRule("c", "tailgating", True, (TAIL,), penalises=(MIR, DEF), excludes=(LIN, TWIRL)),
    PanelRule("d", "mirroring vs linear\nescape (rendezvous)", True, (MIR, LIN), penalises=(TAIL,)),
    PanelRule("e", "tailgating vs\nhydrodynamic defense", True, (TAIL, DEF), excludes=(TWIRL,)),
    PanelRule("f", "tailgating vs\nhydrodynamic defense", True, (TAIL, DEF), excludes=(TWIRL,)),
    PanelRule("g", "failing twirling\non mirroring", True, (TWIRL,), favours=(MIR,)),
    PanelRule("h", "hydrodynamic defense", False, (DEF,), favours=(TAIL,), excludes=(TWIRL,)),
    PanelRule("i", "linear escape with turn,\ncollision at rendezvous", False, (LIN, CLOSE)),
    PanelRule("j", "linear escape\nagainst mirroring", False, (LIN, MIR), penalises=(TAIL,),
              excludes=(CLOSE,)),
    PanelRule("k", "switches induced\nby the evader", False, (SWITCH,), favours=(LIN,), penalises=(TWIRL,)),
    PanelRule("l", "twirling trap", False, (TWIRL,)),
    PanelRule("m", "twirling trap", False, (TWIRL,)),
)


def describe_episode(traj, params, run, phase, episode, captured, close_factor=3.0) -> EpisodeSummary:
    """Label a trajectory (rows of ``TRAJECTORY_COLUMNS``) with :mod:`hydrotheory.analysis.strategies`."""

    arr = np.asarray(traj, dtype=float)
    n = max(len(arr), 1)
    cov: dict = {}
    for seg in label_segments(arr, params):
        cov[seg.label] = cov.get(seg.label, 0.0) + (seg.end - seg.start) / n
    if not captured and len(arr) and arr[:, 7].min() <= close_factor * params.Rc:
        cov[CLOSE] = 1.0 / n
    T_over_Tmax = (len(arr) - 1) / params.max_decisions
    return EpisodeSummary(int(run), int(phase), int(episode), bool(captured), float(T_over_Tmax), cov,
                          len(find_switch(arr, params)))


def candidates(rule: PanelRule, summaries) -> list:
    """Summaries the rule accepts, best first (ties: earliest run, phase, episode)."""
    ok = [s for s in summaries if rule.accepts(s)]
    return sorted(ok, key=lambda s: (-rule.score(s), s.key))


def pick_gallery(summaries, panels=PANELS) -> dict:
    """Map each panel letter to a distinct :class:`EpisodeSummary`, or ``None`` if none fits."""
    summaries = list(summaries)
    ranked = {rule.letter: candidates(rule, summaries) for rule in panels}
    chosen: dict = {rule.letter: None for rule in panels}
    used = set()
    for rule in sorted(panels, key=lambda r: (len(ranked[r.letter]), r.letter)):
        for s in ranked[rule.letter]:
            if s.key not in used:
                chosen[rule.letter] = s
                used.add(s.key)
                break
    return chosen


def fill_gallery(chosen: dict, summaries, panels=PANELS) -> dict:
    """``chosen`` with its empty panels filled by :func:`pick_gallery` over ``summaries``
    (distinct from each other and from the episodes already chosen); filled panels are kept."""
    empty = [rule for rule in panels if chosen.get(rule.letter) is None]
    used = {s.key for s in chosen.values() if s is not None}
    extra = pick_gallery([s for s in summaries if s.key not in used], empty)
    return {rule.letter: chosen.get(rule.letter) or extra.get(rule.letter) for rule in panels}
