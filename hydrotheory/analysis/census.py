r"""Strategy census: which strategy each policy's games carry, and how many of them it wins.

Each game of a cross-play pair carries a set of labels (:mod:`hydrotheory.analysis.strategies`);
for a census every game counts once, in one category per side:

* pursuer: ``switch`` (a switch of Fig. 3, or both relations of Eq. C1 held in the game),
  else ``mirroring``, else ``tailgating``, else ``other``;
* evader: ``defense`` (the stall of Sec. IV.B, the most specific), else ``twirling``, else
  ``linear escape`` (a straight flight also happens inside a defense or before a loop), else
  ``other``.

A member's census is taken over its games against the opponent it learned against
(:attr:`hydrotheory.analysis.tournament.Member.opponent`): a phase's learner against the
frozen opponent of its phase (Sec. III.B), a best response against its target.  A game is *won*
by the pursuer on capture and by the evader otherwise.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from hydrotheory.analysis.strategies import DEFENSE, LINEAR_ESCAPE, MIRRORING, SWITCHING, TAILGATING, TWIRLING

__all__ = ["PURSUER_CATEGORIES", "EVADER_CATEGORIES", "CENSUS_COLUMNS", "categories", "census_of",
           "census_table", "census_text"]

PURSUER_CATEGORIES = ("mirroring", "tailgating", "switch", "other")
EVADER_CATEGORIES = ("defense", "linear escape", "twirling", "other")
CENSUS_COLUMNS = ("member", "role", "group", "opponent", "episodes", "category", "share", "won_share")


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
