r"""Recognising the strategies of Sec. IV and Figs. 2-3 in a trajectory.

A trajectory is an array (or DataFrame) with the columns
:data:`hydrotheory.sim.game.TRAJECTORY_COLUMNS`, one row per decision time.
Every label is a *held* relation: a per-row test, kept for at least a minimum
duration, with short excursions bridged.

Pursuer (Appendix C, Eq. C1), from the bearing sum :math:`\Sigma = \Phi_e + \Phi_p`:

* ``mirroring``:  :math:`|\Sigma| < tol` (mod :math:`2\pi`), i.e. :math:`\Phi_p = -\Phi_e`;
* ``tailgating``: :math:`|\Sigma - \pi| < tol`, i.e. :math:`\Phi_p = -\Phi_e + \pi`;
* a *switch* (Fig. 3) is a mirroring segment followed by a tailgating one, or the
  reverse, with at most ``max_switch_gap_T0`` between them.

A relation is *held* where, in a centred window of ``hold_window_T0``, at least
``hold_fraction`` of the rows lie in its band, for at least ``min_duration_T0``
of consecutive window centres; the segment spans those windows, trimmed to rows
in the band.  The tolerance pi/4 is wide because a discrete-action pursuer
changes Sigma by varpi_p tau = 0.45 rad in one decision.  Calibration: for two
uniform-random agents (paper parameters, 40 games, 2e5 decisions) Sigma is an
uncorrelated random walk of 0.44 rad per decision and the longest run of
qualifying window centres was 49 decisions (0.49 T0), so the defaults label no
random game.

The pursuer labels test a geometric relation only, not whether it brings the pursuer closer: a
pursuer that does not pursue at all holds a band by chance in some long games, most often against
a straight evader (Sigma then diffuses with the pursuer's heading alone).  This is kept, by choice,
so that the labels mean what Eq. (C1) says; what a label tells about a learned pursuer is read
against the uniform-random pursuer's share under the same evader, not against zero: the cross-play
table of ``hydrotheory tournament`` (``crossplay.csv``) gives every label's share for every pair,
the ``random`` pursuer's among them.

Evader (Sec. IV.B-C):

* ``hydrodynamic_defense``: the pursuer gains by swimming, closing speed
  :math:`c = v_p\cos\Phi_e + v_e\cos\Phi_p > 0`, but the dipole flows, which are
  purely radial, open the gap at the rate
  :math:`h = (D_p\cos 2\Phi_e + D_e\cos 2\Phi_p)/R` (see :mod:`hydrotheory.theory.defense`)
  and cancel most of it (``h >= cancel * c``), so the pursuer is kept at bay, for at
  least ``defense_T0`` ("at a fixed distance", Sec. IV.B: a tailgater behind a straight
  evader stalls at R = (D_p + D_e)/(v_p - v_e) = 1.2 for good);
* ``linear_escape``: the evader's *path* is straight: over every window of
  ``escape_window_T0`` its displacement is at least ``straightness`` times the length of
  its path (a chord-to-arc ratio 0.98 allows an arc of 0.69 rad per window), and so is its
  own swimming (heading) path, to ``swim_straightness`` (near the pursuer the dipole flow
  alone can carry an evader in a line while its heading wanders), for at least
  ``escape_T0``.  The geometry, not the action share, so small zig-zags and the turns the
  flows impose near the pursuer still count (Figs. 2i-j);
* ``twirling``: the evader keeps turning the same way (that action on at least
  ``twirl_fraction`` of a run, single other decisions bridged), its own turns add up to
  a full loop and its heading completes one (net change >= 2 pi, flows included).

Calibration of the evader labels (paper parameters, games of designed controllers, see
``tests/test_strategies.py``): a uniform-random evader has straight windows (ratio >= 0.98
over 0.5 T0) for at most 0.8 T0 in 160 games against four pursuers, stalls a tailgater for
at most 1.0 T0, and completes a loop by chance in 1 game of 160 without the share test.

The kernels are compiled in :mod:`hydrotheory.sim.recognisers`, so that every game the package
plays (training, evaluation, tournaments) carries its labels without keeping its trajectory; this
module applies them to stored trajectories and gives the segments.

Segments are ``(start, end, label)`` with row indices, ``end`` exclusive.
Pursuer segments never overlap each other, nor do two segments with the same
label; pursuer and evader labels can overlap in time.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import pandas as pd

from hydrotheory.physics.geometry import wrap_angles
from hydrotheory.sim.game import TRAJECTORY_COLUMNS
from hydrotheory.sim.recognisers import (DEFENSE, LABELS, LINEAR_ESCAPE, MIRRORING, SWITCHING, TAILGATING, TWIRLING,
                                         Thresholds, label_names, pursuer_rows, recogniser_constants, segment_rows,
                                         straightness_rows, switch_rows, trajectory_labels)
from hydrotheory.sim.step import label_rows_of

__all__ = ["MIRRORING", "TAILGATING", "SWITCHING", "DEFENSE", "LINEAR_ESCAPE", "TWIRLING", "LABELS",
           "PURSUER_LABELS", "EVADER_LABELS", "Segment", "Switch", "Thresholds",
           "bearing_sum", "pursuit_relation", "path_straightness", "swim_straightness", "label_segments",
           "episode_strategies", "find_switch", "segments_frame"]

PURSUER_LABELS = (MIRRORING, TAILGATING)
EVADER_LABELS = (DEFENSE, LINEAR_ESCAPE, TWIRLING)
_COL = {name: i for i, name in enumerate(TRAJECTORY_COLUMNS)}


class Segment(NamedTuple):
    start: int   # first row
    end: int     # one past the last row
    label: str


class Switch(NamedTuple):
    index: int        # first row of the new strategy
    t: float          # its time
    before: str       # label of the earlier segment
    after: str        # label of the later segment


def _array(traj) -> np.ndarray:
    arr = np.asarray(traj[list(TRAJECTORY_COLUMNS)] if hasattr(traj, "columns") else traj, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != len(TRAJECTORY_COLUMNS):
        raise ValueError(f"a trajectory has shape (rows, {len(TRAJECTORY_COLUMNS)}), got {arr.shape}")
    return np.ascontiguousarray(arr)


def _label_rows(traj) -> np.ndarray:
    """The label rows the recognisers read (:func:`hydrotheory.sim.step.label_rows_of`)."""
    arr = _array(traj)
    return label_rows_of(arr, len(arr))


def bearing_sum(traj) -> np.ndarray:
    """Sigma = Phi_e + Phi_p per row, wrapped to (-pi, pi] (Fig. 3a)."""
    arr = _array(traj)
    return wrap_angles(arr[:, _COL["Phi_e"]] + arr[:, _COL["Phi_p"]])


def pursuit_relation(traj, tol: float = math.pi / 4) -> np.ndarray:
    """Per row: +1 mirroring band, -1 tailgating band, 0 neither (Eq. C1)."""
    sigma = bearing_sum(traj)
    out = np.zeros(sigma.shape, dtype=np.int8)
    out[np.abs(sigma) < tol] = 1
    out[np.abs(wrap_angles(sigma - np.pi)) < tol] = -1
    return out


def path_straightness(traj, window: int) -> np.ndarray:
    """Per start row k: |x_e(k + window) - x_e(k)| / (path length of the evader from k to k + window).

    1 on a straight path, sin(a/2)/(a/2) on an arc turning by a, near 0 on a loop.
    """
    rows = _label_rows(traj)
    return straightness_rows(rows, len(rows), int(window))[0]


def swim_straightness(traj, window: int) -> np.ndarray:
    """Per start row k: |mean of exp(i theta_e)| over rows k .. k + window - 1.

    The chord-to-arc ratio of the path the evader swims by itself (constant speed along its
    heading), without the advection by the pursuer's flow; aligned with :func:`path_straightness`.
    """
    rows = _label_rows(traj)
    return straightness_rows(rows, len(rows), int(window))[1]


def label_segments(traj, params, thresholds: Thresholds | None = None) -> list[Segment]:
    """All recognised segments ``(start, end, label)``, sorted."""
    rows = _label_rows(traj)
    rows = segment_rows(rows, len(rows), recogniser_constants(params, thresholds))
    return sorted(Segment(int(a), int(b), LABELS[c]) for a, b, c in rows)


def find_switch(traj, params, thresholds: Thresholds | None = None) -> list[Switch]:
    """Switches between mirroring and tailgating (Fig. 3), in time order."""
    arr = _array(traj)
    rc = recogniser_constants(params, thresholds)
    rows = pursuer_rows(_label_rows(arr), len(arr), rc)   # sorted mirroring and tailgating segments
    return [Switch(int(rows[i, 0]), float(arr[rows[i, 0], _COL["t"]]), LABELS[rows[i - 1, 2]], LABELS[rows[i, 2]])
            for i in switch_rows(rows, rc.switch_gap)]


def episode_strategies(traj, params, thresholds: Thresholds | None = None) -> set[str]:
    """The set of labels found in one episode, plus ``switching`` if a switch occurs."""
    arr = _array(traj)
    return label_names(int(trajectory_labels(arr, len(arr), recogniser_constants(params, thresholds))))


def segments_frame(segments, traj):
    """Segments as a DataFrame with start/end rows and times (for tables and gallery captions)."""

    t = _array(traj)[:, _COL["t"]]
    rows = [{"start": s.start, "end": s.end, "label": s.label, "t_start": t[s.start],
             "t_end": t[min(s.end, len(t) - 1)]} for s in segments]
    return pd.DataFrame(rows, columns=["start", "end", "label", "t_start", "t_end"])
