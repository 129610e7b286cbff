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
Only a few games of a run keep their trajectory, but every game of its episode log carries its
labels: :func:`logged_candidates` finds the logged games that may fill an empty panel, which
:func:`hydrotheory.learning.phases.replay_games` plays again to draw them.
A panel without any candidate stays empty (``None``) rather than showing a
wrong strategy; :func:`fill_gallery` then offers the empty panels to other games, whose
``source`` names them, and :func:`pick_in_order` does so tier by tier: the games of the
training runs, then those of the targeted best responses against their frozen targets, then
the designed controllers of :mod:`hydrotheory.analysis.designed_games`.  A panel is filled from
the first tier that has a candidate for it, however well a later tier's game would score.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from hydrotheory.analysis.strategies import LABELS, find_switch, label_segments

__all__ = ["EpisodeSummary", "PanelRule", "PANELS", "describe_episode", "candidates", "pick_gallery", "fill_gallery",
           "pick_in_order", "logged_candidates", "CLOSE_FACTOR", "EVADER_RESPONSE"]

MIR, TAIL, SWITCH = "mirroring", "tailgating", "switching"
DEF, LIN, TWIRL = "hydrodynamic_defense", "linear_escape", "twirling"
CLOSE = "close_encounter"     # R came within a few Rc without capture (Fig. 2i)
#: A close encounter: R <= CLOSE_FACTOR * Rc in a game the evader wins, the "hydrodynamic collision
#: at rendez-vous" of Fig. 2(i): within a few capture radii, where the dipole flows (Appendix A) are strongest.
CLOSE_FACTOR = 3.0
#: Caption prefix of the games of an evader's best response (the games of a trained evader).
EVADER_RESPONSE = "evader's best response"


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
    spans: dict = field(default_factory=dict)     # label -> (first row, end row) of its longest segment

    @property
    def labels(self) -> set:
        found = {k for k, v in self.coverage.items() if v > 0}
        return found | ({SWITCH} if self.switches else set())

    @property
    def key(self) -> tuple:
        """Identity of the game: (run, phase, episode), and its source for games of no training run."""
        return (self.run, self.phase, self.episode, self.source)

    def caption(self) -> str:
        return self.source or f"run{self.run} ph{self.phase} ep{self.episode}"

    @property
    def evader_learned(self) -> bool:
        """Whether the game's evader is a trained policy: a training game after phase 1 (phase 1's
        evader is the uniform policy of Sec. III.B), or a game of an evader's best response."""
        return self.phase >= 2 if not self.source else self.source.startswith(EVADER_RESPONSE)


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
    evader_learned: bool = False      # only games whose evader is a trained policy

    def accepts(self, s: EpisodeSummary) -> bool:
        return (s.captured == self.pursuer_wins and set(self.requires) <= s.labels
                and not set(self.excludes) & s.labels and (s.evader_learned or not self.evader_learned))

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
    PanelRule("k", "switches induced\nby the evader", False, (SWITCH,), favours=(LIN,), penalises=(TWIRL,),
              evader_learned=True),
    PanelRule("l", "twirling trap", False, (TWIRL,)),
    PanelRule("m", "twirling trap", False, (TWIRL,)),
)


def describe_episode(traj, params, run, phase, episode, captured, close_factor=CLOSE_FACTOR) -> EpisodeSummary:
    """Label a trajectory (rows of ``TRAJECTORY_COLUMNS``) with :mod:`hydrotheory.analysis.strategies`."""

    arr = np.asarray(traj, dtype=float)
    n = max(len(arr), 1)
    cov: dict = {}
    spans: dict = {}
    for seg in label_segments(arr, params):
        cov[seg.label] = cov.get(seg.label, 0.0) + (seg.end - seg.start) / n
        a, b = spans.get(seg.label, (0, 0))
        if seg.end - seg.start > b - a:
            spans[seg.label] = (seg.start, seg.end)
    if not captured and len(arr) and arr[:, 7].min() <= close_factor * params.Rc:
        cov[CLOSE] = 1.0 / n
    T_over_Tmax = (len(arr) - 1) / params.max_decisions
    return EpisodeSummary(int(run), int(phase), int(episode), bool(captured), float(T_over_Tmax), cov,
                          len(find_switch(arr, params)), spans=spans)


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


def pick_in_order(*tiers, panels=PANELS) -> dict:
    """Panels filled from the first tier of summaries (:func:`pick_gallery`), the panels still
    empty from the next tier (:func:`fill_gallery`), and so on: an earlier tier always wins a panel."""
    chosen = {rule.letter: None for rule in panels}
    for tier in tiers:
        if not any(s is None for s in chosen.values()):
            break
        chosen = fill_gallery(chosen, tier, panels)
    return chosen


def logged_candidates(log, letters, limit: int, per_panel: int = 2, panels=PANELS) -> dict:
    """Training games of an episode log (rows of ``episodes.parquet``) that may fill the panels
    ``letters``: the panel's winner, every label it requires (but the close encounter, which needs
    the trajectory) and none it excludes.  At most ``per_panel`` per panel, the earliest of their
    phase first, among the first ``limit`` games of a phase (a replay plays its phase up to the
    game).  Returns ``{(run, phase): sorted episodes}``."""
    bit = {name: 1 << b for b, name in enumerate(LABELS)}
    ok = log[(log["labels"] >= 0) & (log["episode"] < limit)].sort_values(["episode", "run", "phase"])
    bits, won = ok["labels"].to_numpy(), ok["captured"].to_numpy(bool)
    out: dict = {}
    for rule in (r for r in panels if r.letter in letters):
        need = sum(bit[k] for k in rule.requires if k in bit)
        bar = sum(bit[k] for k in rule.excludes if k in bit)
        trained = ok["phase"].to_numpy() >= 2 if rule.evader_learned else True
        hit = ok[((bits & need) == need) & ((bits & bar) == 0) & (won == rule.pursuer_wins) & trained].head(per_panel)
        for run, phase, episode in zip(hit["run"], hit["phase"], hit["episode"]):
            out.setdefault((int(run), int(phase)), set()).add(int(episode))
    return {key: sorted(v) for key, v in sorted(out.items())}
