r"""Strategy census: which strategy each policy's games carry, and how many of them it wins.

Each game of a cross-play pair carries a set of labels (:mod:`hydrotheory.analysis.strategies`);
for a census every game counts once, in one category per side:

* pursuer: ``switch`` (a switch of Fig. 3, or both relations of Eq. C1 held in the game),
  else ``mirroring``, else ``tailgating``, else ``other``;
* evader: ``defense`` (the stall of Sec. IV.B, the most specific), else ``twirling``, else
  ``linear escape`` (a straight flight also happens inside a defense or before a loop), else
  ``other``.

The census of a training run (:func:`training_census`) reads the labels that every game of its
episode log carries (``episodes.parquet``, labelled as it was played): per run and phase, the
phase learner's categories over its games against the frozen opponent of the phase (Sec. III.B),
all of them or the last ``last``.

In a tournament, a member's census is taken over its games against the opponent it learned against
(:attr:`hydrotheory.analysis.tournament.Member.opponent`): a phase's learner against the
frozen opponent of its phase (Sec. III.B), a best response against its target.  A game is *won*
by the pursuer on capture and by the evader otherwise.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from hydrotheory.analysis.strategies import DEFENSE, LINEAR_ESCAPE, MIRRORING, SWITCHING, TAILGATING, TWIRLING

__all__ = ["PURSUER_CATEGORIES", "EVADER_CATEGORIES", "CENSUS_COLUMNS", "TRAINING_CENSUS_COLUMNS", "categories",
           "census_of", "census_table", "census_text", "LoggedGames", "training_census", "training_census_text"]

PURSUER_CATEGORIES = ("mirroring", "tailgating", "switch", "other")
EVADER_CATEGORIES = ("defense", "linear escape", "twirling", "other")
CENSUS_COLUMNS = ("member", "role", "group", "opponent", "episodes", "category", "share", "won_share")
TRAINING_CENSUS_COLUMNS = ("run", "phase", "role", "episodes", "category", "share", "won_share")


def categories(games, role: str) -> np.ndarray:
    """The census category of each game for ``role`` (module docstring).

    ``games``: a :class:`hydrotheory.analysis.tournament.PairGames` (anything with ``has(label)``
    and ``captured``).
    """
    if role == "pursuer":
        both = games.has(MIRRORING) & games.has(TAILGATING)
        rules = [(games.has(SWITCHING) | both, "switch"), (games.has(MIRRORING), "mirroring"),
                 (games.has(TAILGATING), "tailgating")]
    else:
        rules = [(games.has(DEFENSE), "defense"), (games.has(TWIRLING), "twirling"),
                 (games.has(LINEAR_ESCAPE), "linear escape")]
    return np.select([mask for mask, _ in rules], [name for _, name in rules], "other")


def census_of(games, role: str) -> pd.DataFrame:
    """Per category: share of the games, and share of the games that carry it and that ``role`` won."""
    cat = categories(games, role)
    won = games.captured if role == "pursuer" else ~games.captured
    names = PURSUER_CATEGORIES if role == "pursuer" else EVADER_CATEGORIES
    return pd.DataFrame({"category": names, "share": [float(np.mean(cat == c)) for c in names],
                         "won_share": [float(np.mean((cat == c) & won)) for c in names]})


def census_table(population, results: dict) -> pd.DataFrame:
    """The census of every member that learned against an opponent present in the population.

    ``population``: a :class:`hydrotheory.analysis.tournament.Population`; ``results``:
    ``{(pursuer name, evader name): PairGames}`` of a tournament.
    Rows: :data:`CENSUS_COLUMNS`, four per member, in population order (pursuers first).
    """
    frames = []
    for role in ("pursuer", "evader"):
        for m in population.side(role):
            key = (m.name, m.opponent) if role == "pursuer" else (m.opponent, m.name)
            if m.opponent is None or key not in results:
                continue
            games = results[key]
            frames.append(census_of(games, role).assign(member=m.name, role=role, group=m.group,
                                                        opponent=m.opponent, episodes=len(games.T)))
    if not frames:
        return pd.DataFrame(columns=list(CENSUS_COLUMNS))
    return pd.concat(frames, ignore_index=True)[list(CENSUS_COLUMNS)]


def census_text(table: pd.DataFrame) -> str:
    """The census as text: per member, the share of each category (the won share in brackets)."""
    lines = []
    for member, rows in table.groupby("member", sort=False):
        first = rows.iloc[0]
        cells = "  ".join(f"{r.category} {r.share:.2f} ({r.won_share:.2f})" for r in rows.itertuples())
        lines.append(f"  {member} ({first.role} vs {first.opponent}, {first.episodes} games): {cells}")
    return "\n".join(["census: share of games by strategy (won share)"] + lines) if lines else ""


class LoggedGames:
    """Games of an episode log (rows of ``episodes.parquet``) seen as :func:`categories` reads them."""

    def __init__(self, log: pd.DataFrame):
        self.captured = log["captured"].to_numpy(bool)
        self._log = log

    def has(self, label: str) -> np.ndarray:
        return self._log[label].to_numpy(bool)


def training_census(log: pd.DataFrame, last: int | None = None) -> pd.DataFrame:
    """Per run and phase, the census of the phase learner's games (rows :data:`TRAINING_CENSUS_COLUMNS`).

    ``log``: an episode log with its label columns (:data:`hydrotheory.learning.runs.EPISODE_COLUMNS`),
    one or several runs; ``last``: only the last games of each phase (None: all).  Phases with an
    unlabelled game (a log written before labels existed, or teams) are left out.
    """
    frames = []
    for (run, phase), games in log.sort_values(["run", "phase", "episode"]).groupby(["run", "phase"], sort=True):
        games = games.tail(last) if last else games
        if (games["labels"] < 0).any():
            continue
        role = str(games["learner"].iloc[0])
        frames.append(census_of(LoggedGames(games), role).assign(run=int(run), phase=int(phase), role=role,
                                                                  episodes=len(games)))
    if not frames:
        return pd.DataFrame(columns=list(TRAINING_CENSUS_COLUMNS))
    return pd.concat(frames, ignore_index=True)[list(TRAINING_CENSUS_COLUMNS)]


def training_census_text(table: pd.DataFrame) -> str:
    """The training census as text: per run and phase, the share of each category (won share)."""
    lines = []
    for (run, phase), rows in table.groupby(["run", "phase"], sort=True):
        first = rows.iloc[0]
        cells = "  ".join(f"{r.category} {r.share:.2f} ({r.won_share:.2f})" for r in rows.itertuples())
        lines.append(f"  run {run} phase {phase} ({first.role}, {first.episodes} games): {cells}")
    return "\n".join(["training census: share of the learner's games by strategy (won share)"] + lines) \
        if lines else ""
