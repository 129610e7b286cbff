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

Segments are ``(start, end, label)`` with row indices, ``end`` exclusive.
Pursuer segments never overlap each other, nor do two segments with the same
label; pursuer and evader labels can overlap in time.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from hydrotheory.core.jit import jit
from hydrotheory.physics.geometry import wrap_angle
from hydrotheory.sim.game import TRAJECTORY_COLUMNS
import pandas as pd

__all__ = ["MIRRORING", "TAILGATING", "SWITCHING", "DEFENSE", "LINEAR_ESCAPE", "TWIRLING",
           "PURSUER_LABELS", "EVADER_LABELS", "Segment", "Switch", "Thresholds",
           "bearing_sum", "pursuit_relation", "path_straightness", "swim_straightness", "label_segments", "episode_strategies",
           "find_switch", "segments_frame"]

MIRRORING, TAILGATING, SWITCHING = "mirroring", "tailgating", "switching"
DEFENSE, LINEAR_ESCAPE, TWIRLING = "hydrodynamic_defense", "linear_escape", "twirling"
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


@dataclass(frozen=True)
class Thresholds:
    """Tolerances of the recognisers; durations in units of T0 = R0/v_e."""

    tol: float = math.pi / 4             # band of Sigma around 0 / pi
    hold_window_T0: float = 0.5          # window of the held-relation test
    hold_fraction: float = 0.8           # share of the window in the band
    min_duration_T0: float = 0.5         # shortest run of qualifying windows
    max_gap_T0: float = 0.02             # excursions bridged inside a defense or escape
    max_switch_gap_T0: float = 1.0       # largest pause between the two sides of a switch
    cancel: float = 0.75                 # defense: flows cancel this fraction of c
    min_closing: float = 0.25            # defense: c > min_closing * v_p
    defense_T0: float = 2.0              # defense: shortest stall
    escape_T0: float = 1.0               # linear escape: shortest straight path
    escape_window_T0: float = 0.5        # linear escape: window of the straightness test
    straightness: float = 0.98           # linear escape: displacement / path length per window
    swim_straightness: float = 0.95      # linear escape: the same for the swimming path (headings)
    twirl_fraction: float = 0.75         # twirling: share of the run turning the same way


def _array(traj) -> np.ndarray:
    arr = np.asarray(traj[list(TRAJECTORY_COLUMNS)] if hasattr(traj, "columns") else traj, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != len(TRAJECTORY_COLUMNS):
        raise ValueError(f"a trajectory has shape (rows, {len(TRAJECTORY_COLUMNS)}), got {arr.shape}")
    return arr


def bearing_sum(traj) -> np.ndarray:
    """Sigma = Phi_e + Phi_p per row, wrapped to (-pi, pi] (Fig. 3a)."""
    arr = _array(traj)
    return wrap_angle(arr[:, _COL["Phi_e"]] + arr[:, _COL["Phi_p"]])


def pursuit_relation(traj, tol: float = math.pi / 4) -> np.ndarray:
    """Per row: +1 mirroring band, -1 tailgating band, 0 neither (Eq. C1)."""
    sigma = bearing_sum(traj)
    out = np.zeros(sigma.shape, dtype=np.int8)
    out[np.abs(sigma) < tol] = 1
    out[np.abs(wrap_angle(sigma - np.pi)) < tol] = -1
    return out


def _runs(mask: np.ndarray, min_len: int, max_gap: int) -> list[tuple[int, int]]:
    """Maximal runs of True, gaps of <= max_gap rows bridged, runs shorter than min_len dropped."""
    spans = _run_spans(np.asarray(mask, dtype=np.bool_), min_len, max_gap)
    return [(int(a), int(b)) for a, b in spans]


@jit
def _run_spans(mask, min_len, max_gap):
    """(k, 2) array of the runs of :func:`_runs` (compiled: a random evader's actions hold ~10^3 runs)."""
    out = np.empty((mask.shape[0] // 2 + 1, 2), dtype=np.int64)
    k, start, inside = 0, 0, False
    for i in range(mask.shape[0] + 1):
        on = i < mask.shape[0] and mask[i]
        if on and not inside:
            start, inside = i, True
        elif inside and not on:
            inside = False
            if k > 0 and start - out[k - 1, 1] <= max_gap:
                out[k - 1, 1] = i
            else:
                out[k, 0], out[k, 1] = start, i
                k += 1
    n = 0
    for j in range(k):
        if out[j, 1] - out[j, 0] >= min_len:
            out[n] = out[j]
            n += 1
    return out[:n]


def _decisions(params, duration_T0: float) -> int:
    return max(1, int(round(duration_T0 * params.T0 / params.tau)))


def _held(mask: np.ndarray, window: int, fraction: float, n_min: int) -> list[tuple[int, int]]:
    """Spans where ``mask`` is true on >= fraction of a centred window, for >= n_min centres."""
    n = len(mask)
    window = min(window, n)
    if window < 1:
        return []
    csum = np.concatenate(([0.0], np.cumsum(mask)))
    lo = np.clip(np.arange(n) - window // 2, 0, n - window)   # window [lo, lo + window)
    share = (csum[lo + window] - csum[lo]) / window
    spans = []
    for a, b in _runs(share >= fraction, n_min, 0):
        a, b = lo[a], lo[b - 1] + window
        inside = np.flatnonzero(mask[a:b])
        if inside.size:
            a, b = int(a + inside[0]), int(a + inside[-1] + 1)
            if spans and a <= spans[-1][1]:
                spans[-1] = (spans[-1][0], b)
            else:
                spans.append((a, b))
    return spans


def _pursuer_segments(arr, params, th: Thresholds) -> list[Segment]:
    rel = pursuit_relation(arr, th.tol)
    window, n_min = _decisions(params, th.hold_window_T0), _decisions(params, th.min_duration_T0)
    segs = [Segment(a, b, MIRRORING) for a, b in _held(rel == 1, window, th.hold_fraction, n_min)]
    segs += [Segment(a, b, TAILGATING) for a, b in _held(rel == -1, window, th.hold_fraction, n_min)]
    return sorted(segs)


def _defense_segments(arr, params, th: Thresholds) -> list[Segment]:
    p, e = params.pursuer, params.evader
    phi_e, phi_p, R = arr[:, _COL["Phi_e"]], arr[:, _COL["Phi_p"]], arr[:, _COL["R"]]
    closing = p.v * np.cos(phi_e) + e.v * np.cos(phi_p)
    opening = (p.D * np.cos(2 * phi_e) + e.D * np.cos(2 * phi_p)) / R
    mask = (closing > th.min_closing * p.v) & (opening >= th.cancel * closing)
    runs = _runs(mask, _decisions(params, th.defense_T0), _decisions(params, th.max_gap_T0))
    t = arr[:, _COL["t"]]
    segs = []
    for a, b in runs:   # the stall must show in R itself, not only in the rates
        b1 = min(b, len(R) - 1)
        approach = (R[a] - R[b1]) / max(t[b1] - t[a], 1e-300)
        if approach <= (1.0 - th.cancel) * closing[a:b].mean():
            segs.append(Segment(a, b, DEFENSE))
    return segs


def path_straightness(traj, window: int) -> np.ndarray:
    """Per start row k: |x_e(k + window) - x_e(k)| / (path length of the evader from k to k + window).

    1 on a straight path, sin(a/2)/(a/2) on an arc turning by a, near 0 on a loop.
    """
    arr = _array(traj)
    x, y = arr[:, _COL["x_e"]], arr[:, _COL["y_e"]]
    if len(x) <= window:
        return np.zeros(0)
    path = np.concatenate(([0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))))
    chord = np.hypot(x[window:] - x[:-window], y[window:] - y[:-window])
    return chord / np.maximum(path[window:] - path[:-window], 1e-300)


def swim_straightness(traj, window: int) -> np.ndarray:
    """Per start row k: |mean of exp(i theta_e)| over rows k .. k + window - 1.

    The chord-to-arc ratio of the path the evader swims by itself (constant speed along its
    heading), without the advection by the pursuer's flow; aligned with :func:`path_straightness`.
    """
    arr = _array(traj)
    if len(arr) <= window:
        return np.zeros(0)
    e = np.concatenate(([0.0], np.cumsum(np.exp(1j * arr[:-1, _COL["theta_e"]]))))
    return np.abs(e[window:] - e[:-window]) / window


def _escape_segments(arr, params, th: Thresholds) -> list[Segment]:
    window = _decisions(params, th.escape_window_T0)
    straight = ((path_straightness(arr, window) >= th.straightness)
                & (swim_straightness(arr, window) >= th.swim_straightness))
    n_min = max(1, _decisions(params, th.escape_T0) - window)      # a run of k starts spans k + window rows
    return [Segment(a, min(b + window, len(arr)), LINEAR_ESCAPE)
            for a, b in _runs(straight, n_min, _decisions(params, th.max_gap_T0))]


def _twirl_segments(arr, params, th: Thresholds) -> list[Segment]:
    act = arr[:, _COL["action_e"]].astype(np.int64)
    heading = np.unwrap(arr[:, _COL["theta_e"]])
    turn = params.evader.varpi * params.tau          # the evader's own turn per decision
    return sorted(Segment(int(a), int(b), TWIRLING) for a, b in _twirl_spans(act, heading, turn, th.twirl_fraction))


@jit
def _twirl_spans(act, heading, turn, fraction):
    """Runs turning one way (single other decisions bridged) whose own turns and heading both
    complete a loop, with that action on >= ``fraction`` of the run: an (k, 2) array."""
    out = np.empty((act.shape[0] // 2 + 1, 2), dtype=np.int64)
    k, last = 0, heading.shape[0] - 1
    for code, sign in ((1, 1.0), (2, -1.0)):
        for span in _run_spans(act == code, 2, 1):
            a, b = span[0], span[1]
            same, other = 0, 0
            for i in range(a, b):
                same += act[i] == code
                other += act[i] == 3 - code
            own = turn * (same - other)
            looped = sign * (heading[min(b, last)] - heading[a]) >= 2 * np.pi
            if looped and own >= 2 * np.pi and same / (b - a) >= fraction:
                out[k, 0], out[k, 1] = a, b
                k += 1
    return out[:k]


def label_segments(traj, params, thresholds: Thresholds | None = None) -> list[Segment]:
    """All recognised segments ``(start, end, label)``, sorted by start row."""
    arr, th = _array(traj), thresholds or Thresholds()
    segs = (_pursuer_segments(arr, params, th) + _defense_segments(arr, params, th)
            + _escape_segments(arr, params, th) + _twirl_segments(arr, params, th))
    return sorted(segs)


def find_switch(traj, params, thresholds: Thresholds | None = None) -> list[Switch]:
    """Switches between mirroring and tailgating (Fig. 3), in time order."""
    arr, th = _array(traj), thresholds or Thresholds()
    segs = sorted(_pursuer_segments(arr, params, th))
    gap = _decisions(params, th.max_switch_gap_T0)
    out = []
    for first, second in zip(segs, segs[1:]):
        if first.label != second.label and second.start - first.end <= gap:
            out.append(Switch(second.start, float(arr[second.start, _COL["t"]]), first.label, second.label))
    return out


def episode_strategies(traj, params, thresholds: Thresholds | None = None) -> set[str]:
    """The set of labels found in one episode, plus ``switching`` if a switch occurs."""
    labels = {s.label for s in label_segments(traj, params, thresholds)}
    if find_switch(traj, params, thresholds):
        labels.add(SWITCHING)
    return labels


def segments_frame(segments, traj):
    """Segments as a DataFrame with start/end rows and times (for tables and gallery captions)."""

    t = _array(traj)[:, _COL["t"]]
    rows = [{"start": s.start, "end": s.end, "label": s.label, "t_start": t[s.start],
             "t_end": t[min(s.end, len(t) - 1)]} for s in segments]
    return pd.DataFrame(rows, columns=["start", "end", "label", "t_start", "t_end"])
