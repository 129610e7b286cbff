"""The recognisers of :mod:`hydrotheory.analysis.strategies` as they were written in numpy,
before they were compiled for the game loop (:mod:`hydrotheory.sim.recognisers`): an independent
oracle for the tests, which check that the compiled labels equal these on stored trajectories.
Not part of the package; nothing here is imported by it."""
from __future__ import annotations

import math

import numpy as np

from hydrotheory.sim.game import TRAJECTORY_COLUMNS
from hydrotheory.analysis.strategies import (DEFENSE, LINEAR_ESCAPE, MIRRORING, SWITCHING, TAILGATING, TWIRLING,
                                             Segment, Switch, Thresholds)

_COL = {name: i for i, name in enumerate(TRAJECTORY_COLUMNS)}


def wrap_angle(a):
    """(-pi, pi] by numpy's mod: independent of the kernel's branch."""
    return np.pi - np.mod(np.pi - np.asarray(a), 2.0 * math.pi)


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
    """Maximal runs of True, gaps of <= max_gap rows bridged, runs shorter than min_len dropped.

    Written apart from the kernel's single pass: the runs' ends from the steps of the padded mask,
    then the gaps merged, then the short runs dropped."""
    steps = np.diff(np.concatenate(([0], np.asarray(mask, dtype=np.int8), [0])))
    merged: list[list[int]] = []
    for a, b in zip(np.flatnonzero(steps == 1), np.flatnonzero(steps == -1)):
        if merged and a - merged[-1][1] <= max_gap:
            merged[-1][1] = int(b)
        else:
            merged.append([int(a), int(b)])
    return [(a, b) for a, b in merged if b - a >= min_len]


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


def _twirl_spans(act, heading, turn, fraction):
    """Runs turning one way (single other decisions bridged) whose own turns and heading both
    complete a loop, with that action on >= ``fraction`` of the run: an (k, 2) array."""
    out = np.empty((act.shape[0] // 2 + 1, 2), dtype=np.int64)
    k, last = 0, heading.shape[0] - 1
    for code, sign in ((1, 1.0), (2, -1.0)):
        for a, b in _runs(act == code, 2, 1):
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


