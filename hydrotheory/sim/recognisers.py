r"""The strategy recognisers of Sec. IV and Appendix C, compiled, for every game as it is played.

The definitions (bands, held relations, the defense stall, the straight path, the loop) and
their calibration are documented in :mod:`hydrotheory.analysis.strategies`, which reads stored
trajectories through this module; here are the kernels, written so that a game loop can label
every game it plays without keeping its trajectory.

Why a scratch of rows and not running sums: the held relations use *centred* windows
(``hold_window_T0`` around each decision) and the straight-path test windows that start at each
decision, so a decision's verdict needs half a window of the future, and the segment ends are
trimmed back to the last row in a band.  A loop that records its rows into one reusable buffer of
``Tmax / tau + 1`` rows and calls :func:`episode_labels` once at the end gives the labels in O(T)
time and a fixed memory per worker (a few hundred kB), whatever the number of games; streaming
sums with a delay line would give the same verdicts with more code and a second copy of every rule.

The kernels read *label rows* (:data:`hydrotheory.sim.step.LABEL_COLUMNS`): the evader's position
and heading with its cosine and sine, R, cos Phi_e, cos Phi_p and cos Sigma, computed from the
state by dot products (:func:`hydrotheory.sim.step.label_row`).  A game that keeps no trajectory
records them directly; a stored trajectory is turned into the same rows, bit for bit, by
:func:`~hydrotheory.sim.step.label_rows_of` (the x, y and theta columns are the game's state), so
a game has the same labels whether they were found as it was played or later from its file.
Why not the bearings: recording them costs two arctangents per decision and the tests read them
back through cosines; the band tests |Sigma| < tol are the same as cos Sigma > cos tol, and the
row costs a third of the trajectory's.

Labels are bits of an integer, in the order of :data:`LABELS`; ``-1`` means "not labelled"
(games between teams: the recognisers are defined for the pair).
"""
from __future__ import annotations

import math
from collections import namedtuple
from dataclasses import dataclass

import numpy as np

from hydrotheory.core.jit import jit
from hydrotheory.sim.step import LABEL_COLUMNS, LABEL_WIDTH, label_rows_of

__all__ = ["MIRRORING", "TAILGATING", "SWITCHING", "DEFENSE", "LINEAR_ESCAPE", "TWIRLING", "LABELS",
           "UNLABELLED", "Thresholds", "RecogniserConstants", "recogniser_constants", "pursuer_rows", "segment_rows",
           "switch_rows", "episode_labels", "trajectory_labels", "label_bits", "label_names", "LABEL_COLUMNS"]

MIRRORING, TAILGATING, SWITCHING = "mirroring", "tailgating", "switching"
DEFENSE, LINEAR_ESCAPE, TWIRLING = "hydrodynamic_defense", "linear_escape", "twirling"
#: Bit b of a game's labels is set when it carries ``LABELS[b]``.
LABELS = (MIRRORING, TAILGATING, SWITCHING, DEFENSE, LINEAR_ESCAPE, TWIRLING)
UNLABELLED = -1
_MIR, _TAIL, _SW, _DEF, _ESC, _TWI = range(6)

_T, _XE, _YE, _THE, _CE, _SE, _R, _CPE, _CPP, _CSIG, _AE = range(LABEL_WIDTH)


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


#: The thresholds in decisions and the swimmers' constants, as the compiled kernels take them:
#: ``hold`` (window, minimum run) of the held relations, ``gap`` the bridged excursion,
#: ``switch_gap``, ``defense`` and ``escape`` minimum runs, ``escape_window``; the pair's
#: ``v_p, v_e, D_p, D_e`` and the evader's own turn per decision ``turn = varpi_e tau``.
RecogniserConstants = namedtuple("RecogniserConstants",
                                 "tol window fraction n_min gap switch_gap cancel min_closing defense_n "
                                 "escape_n escape_window straightness swim_straightness twirl_fraction "
                                 "v_p v_e D_p D_e turn")


def _decisions(params, duration_T0: float) -> int:
    return max(1, int(round(duration_T0 * params.T0 / params.tau)))


def recogniser_constants(params, thresholds: Thresholds | None = None) -> RecogniserConstants:
    """The constants of the kernels for the pair of ``params``."""
    th = thresholds or Thresholds()
    n = lambda T0: _decisions(params, T0)   # noqa: E731 -- durations in decisions
    p, e = params.pursuer, params.evader
    return RecogniserConstants(float(th.tol), n(th.hold_window_T0), float(th.hold_fraction), n(th.min_duration_T0),
                               n(th.max_gap_T0), n(th.max_switch_gap_T0), float(th.cancel), float(th.min_closing),
                               n(th.defense_T0), n(th.escape_T0), n(th.escape_window_T0), float(th.straightness),
                               float(th.swim_straightness), float(th.twirl_fraction), float(p.v), float(e.v),
                               float(p.D), float(e.D), float(e.varpi * params.tau))


# -- runs and held relations --------------------------------------------------------------------
@jit
def run_spans(mask, min_len, max_gap):
    """(k, 2) array of the maximal runs of True in ``mask`` (end exclusive), gaps of at most
    ``max_gap`` rows bridged, runs shorter than ``min_len`` dropped."""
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
            out[n, 0], out[n, 1] = out[j, 0], out[j, 1]   # elementwise: a row copy costs ~4 s of compile
            n += 1
    return out[:n]


@jit
def _held(mask, window, fraction, n_min):
    """Spans where ``mask`` holds on >= ``fraction`` of a centred window of ``window`` rows (clipped
    at the game's ends), for >= ``n_min`` consecutive centres; each span trimmed to its first and
    last row in the band, overlapping spans merged."""
    n = mask.shape[0]
    window = min(window, n)
    out = np.empty((n // 2 + 1, 2), dtype=np.int64)
    if window < 1:
        return out[:0]
    csum = np.zeros(n + 1, dtype=np.int64)
    for i in range(n):
        csum[i + 1] = csum[i] + mask[i]
    least = 0             # the smallest count c with c / window >= fraction: the same test per row
    while least <= window and least / window < fraction:     # without a division (the quotient
        least += 1                                            # rises with c)
    lo = np.empty(n, dtype=np.int64)
    share = np.empty(n, dtype=np.bool_)
    for i in range(n):
        lo[i] = min(max(i - window // 2, 0), n - window)      # window [lo, lo + window)
        share[i] = csum[lo[i] + window] - csum[lo[i]] >= least
    k = 0
    for span in run_spans(share, n_min, 0):
        a, b = lo[span[0]], lo[span[1] - 1] + window
        first, last = -1, -1
        for i in range(a, b):
            if mask[i]:
                last = i
                if first < 0:
                    first = i
        if first < 0:
            continue
        if k > 0 and first <= out[k - 1, 1]:
            out[k - 1, 1] = last + 1
        else:
            out[k, 0], out[k, 1] = first, last + 1
            k += 1
    return out[:k]


# -- the four recognisers -----------------------------------------------------------------------
@jit
def _relation(rows, n, tol):
    """Per row: +1 in the mirroring band |Sigma| < tol, -1 in the tailgating band |Sigma - pi| < tol
    (the latter wins where both hold, tol > pi / 2): cos Sigma > cos tol and cos Sigma < -cos tol."""
    rel = np.zeros(n, dtype=np.int8)
    c = math.cos(tol)
    for i in range(n):
        cs = rows[i, _CSIG]
        if cs > c:
            rel[i] = 1
        if cs < -c:
            rel[i] = -1
    return rel


@jit
def pursuer_rows(rows, n, rc):
    """Mirroring and tailgating segments (start, end, code), sorted by (start, end, code)."""
    rel = _relation(rows, n, rc.tol)
    mir = _held(rel == 1, rc.window, rc.fraction, rc.n_min)
    tail = _held(rel == -1, rc.window, rc.fraction, rc.n_min)
    out = np.empty((mir.shape[0] + tail.shape[0], 3), dtype=np.int64)
    i, j = 0, 0
    for k in range(out.shape[0]):
        take_mir = j >= tail.shape[0] or (i < mir.shape[0] and (
            mir[i, 0] < tail[j, 0] or (mir[i, 0] == tail[j, 0] and mir[i, 1] <= tail[j, 1])))
        if take_mir:
            out[k, 0], out[k, 1], out[k, 2] = mir[i, 0], mir[i, 1], _MIR
            i += 1
        else:
            out[k, 0], out[k, 1], out[k, 2] = tail[j, 0], tail[j, 1], _TAIL
            j += 1
    return out


@jit
def _defense_rows(rows, n, rc):
    """The stall of Sec. IV.B: c > min_closing v_p while the radial flows open the gap at
    h >= cancel c (h = (D_p cos 2 Phi_e + D_e cos 2 Phi_p) / R), for >= defense_n rows, and R itself
    approaches at no more than (1 - cancel) of the mean c over the run."""
    closing = np.empty(n)
    mask = np.empty(n, dtype=np.bool_)
    for i in range(n):
        ce, cp = rows[i, _CPE], rows[i, _CPP]
        closing[i] = rc.v_p * ce + rc.v_e * cp
        mask[i] = False
        if closing[i] > rc.min_closing * rc.v_p:     # the opening flows only where the pair closes
            opening = (rc.D_p * (2 * ce * ce - 1) + rc.D_e * (2 * cp * cp - 1)) / rows[i, _R]   # cos 2 Phi
            mask[i] = opening >= rc.cancel * closing[i]
    spans = run_spans(mask, rc.defense_n, rc.gap)
    out = np.empty((spans.shape[0], 3), dtype=np.int64)
    k = 0
    for span in spans:
        a, b = span[0], span[1]
        b1 = min(b, n - 1)
        approach = (rows[a, _R] - rows[b1, _R]) / max(rows[b1, _T] - rows[a, _T], 1e-300)
        if approach <= (1.0 - rc.cancel) * np.mean(closing[a:b]):
            out[k, 0], out[k, 1], out[k, 2] = a, b, _DEF
            k += 1
    return out[:k]


@jit
def straightness_rows(rows, n, window):
    """Per start row k < n - window: the chord-to-arc ratio of the evader's path from k to
    k + window, and that of its own swimming path |mean exp(i theta_e)| over rows k .. k + window - 1
    (1 on a straight line, sin(a/2)/(a/2) on an arc turning by a)."""
    return (_chord_straightness(rows, n, window, np.ones(max(n - window, 0), dtype=np.bool_)),
            _swim_straightness(rows, n, window))


@jit
def _chord_straightness(rows, n, window, want):
    """The chord-to-arc ratios of :func:`straightness_rows` at the start rows k where ``want[k]``
    (0 elsewhere).  The path length is summed from the first row of each run of rows that a wanted
    window covers, so a game whose evader swims straight only now and then takes the square
    roots of those windows alone; with every k wanted the sum runs from row 0."""
    m = max(n - window, 0)
    chord = np.zeros(m)
    path = np.zeros(n)
    covered = -1                        # the last row whose path length is summed
    for k in range(m):
        if not want[k]:
            continue
        if k > covered:                 # a new run of covered rows starts at k
            path[k] = 0.0
            covered = k
        for i in range(covered + 1, k + window + 1):
            path[i] = path[i - 1] + math.hypot(rows[i, _XE] - rows[i - 1, _XE], rows[i, _YE] - rows[i - 1, _YE])
        covered = max(covered, k + window)
        chord[k] = (math.hypot(rows[k + window, _XE] - rows[k, _XE], rows[k + window, _YE] - rows[k, _YE])
                    / max(path[k + window] - path[k], 1e-300))
    return chord


@jit
def _swim_path(rows, n):
    """Prefix sums of exp(i theta_e) over the rows (the swimming path in units of v tau)."""
    swim = np.zeros(n, dtype=np.complex128)
    for i in range(1, n):       # exp(i theta) as cmath computes it for a real theta, without exp(0)
        swim[i] = swim[i - 1] + complex(rows[i - 1, _CE], rows[i - 1, _SE])
    return swim


@jit
def _swim_straightness(rows, n, window):
    """The swimming-path ratios |mean exp(i theta_e)| of :func:`straightness_rows`."""
    swim = _swim_path(rows, n)
    heading = np.empty(max(n - window, 0))
    for k in range(heading.shape[0]):
        heading[k] = abs(swim[k + window] - swim[k]) / window
    return heading


@jit
def _swims_straight(rows, n, window, threshold):
    """``_swim_straightness(rows, n, window) >= threshold``, the modulus taken only where the
    squared sum (which costs no square root) does not already fall short by far more than its
    rounding: the same booleans."""
    swim = _swim_path(rows, n)
    out = np.zeros(max(n - window, 0), dtype=np.bool_)
    floor = (threshold * window) ** 2 * (1.0 - 1e-9)
    for k in range(out.shape[0]):
        z = swim[k + window] - swim[k]
        if z.real * z.real + z.imag * z.imag >= floor:
            out[k] = abs(z) / window >= threshold
    return out


@jit
def _escape_rows(rows, n, rc):
    """Linear escape: both chord-to-arc ratios above their thresholds over >= escape_n rows.  The
    swimming path is tested first: the chord is needed only where the evader swims straight."""
    w = rc.escape_window
    straight = _swims_straight(rows, n, w, rc.swim_straightness)
    straight &= _chord_straightness(rows, n, w, straight) >= rc.straightness
    spans = run_spans(straight, max(1, rc.escape_n - w), rc.gap)   # k starts span k + w rows
    out = np.empty((spans.shape[0], 3), dtype=np.int64)
    for k in range(spans.shape[0]):
        out[k, 0], out[k, 1], out[k, 2] = spans[k, 0], min(spans[k, 1] + w, n), _ESC
    return out


@jit
def _unwrapped(rows, n):
    """theta_e unwrapped as :func:`numpy.unwrap` does (jumps of more than pi taken as 2 pi turns)."""
    out = np.empty(n)
    if n == 0:
        return out
    jumps = False                 # most games turn by less than pi per decision: theta itself
    for i in range(1, n):
        jumps = jumps or abs(rows[i, _THE] - rows[i - 1, _THE]) >= np.pi
    if not jumps:
        out[:] = rows[:n, _THE]
        return out
    out[0] = rows[0, _THE]
    correction = 0.0
    for i in range(1, n):
        d = rows[i, _THE] - rows[i - 1, _THE]
        y = d + np.pi
        if not (0.0 <= y < 2 * np.pi):                # floor modulo, as numpy's and Python's (exact,
            y = y % (2 * np.pi)                       # and y itself inside [0, 2 pi): same bits)
        dmod = y - np.pi
        if dmod == -np.pi and d > 0:
            dmod = np.pi
        if abs(d) >= np.pi:
            correction += dmod - d
        out[i] = rows[i, _THE] + correction
    return out


@jit
def _twirl_rows(rows, n, rc):
    """Runs turning one way (single other decisions bridged) whose own turns and heading both
    complete a loop, with that action on >= ``twirl_fraction`` of the run."""
    act = np.empty(n, dtype=np.int64)
    for i in range(n):
        act[i] = np.int64(rows[i, _AE])
    heading = _unwrapped(rows, n)
    out = np.empty((n // 2 + 1, 3), dtype=np.int64)
    k, last = 0, n - 1
    for code, sign in ((1, 1.0), (2, -1.0)):
        for span in run_spans(act == code, 2, 1):
            a, b = span[0], span[1]
            if rc.turn * (b - a) < 2 * np.pi:      # own turns <= turn (b - a): no loop (most runs)
                continue
            same, other = 0, 0
            for i in range(a, b):
                same += act[i] == code
                other += act[i] == 3 - code
            own = rc.turn * (same - other)
            looped = sign * (heading[min(b, last)] - heading[a]) >= 2 * np.pi
            if looped and own >= 2 * np.pi and same / (b - a) >= rc.twirl_fraction:
                out[k, 0], out[k, 1], out[k, 2] = a, b, _TWI
                k += 1
    return out[:k]


# -- a game's segments and labels ---------------------------------------------------------------
@jit
def segment_rows(rows, n, rc):
    """Every segment of the first ``n`` label rows of a pair's game: (k, 3) rows (start, end, code),
    end exclusive, code the index in :data:`LABELS`; pursuer segments first, sorted."""
    parts = (pursuer_rows(rows, n, rc), _defense_rows(rows, n, rc), _escape_rows(rows, n, rc),
             _twirl_rows(rows, n, rc))
    total = 0
    for p in parts:
        total += p.shape[0]
    out = np.empty((total, 3), dtype=np.int64)
    k = 0
    for p in parts:
        out[k:k + p.shape[0]] = p
        k += p.shape[0]
    return out


@jit
def switch_rows(pursuer, gap):
    """Indices into the sorted pursuer segments ``pursuer`` of each segment that starts a switch:
    the label changes and it starts at most ``gap`` rows after the previous one ends."""
    out = np.empty(max(pursuer.shape[0] - 1, 0), dtype=np.int64)
    k = 0
    for i in range(1, pursuer.shape[0]):
        if pursuer[i, 2] != pursuer[i - 1, 2] and pursuer[i, 0] - pursuer[i - 1, 1] <= gap:
            out[k] = i
            k += 1
    return out[:k]


@jit
def episode_labels(rows, n, rc):
    """The labels of a game (bits of :data:`LABELS`) from its first ``n`` label rows."""
    pursuer = pursuer_rows(rows, n, rc)
    bits = 0
    for part in (pursuer, _defense_rows(rows, n, rc), _escape_rows(rows, n, rc), _twirl_rows(rows, n, rc)):
        for s in part:
            bits |= 1 << s[2]
    if switch_rows(pursuer, rc.switch_gap).shape[0] > 0:
        bits |= 1 << _SW
    return bits


@jit
def trajectory_labels(traj, n, rc):
    """The labels of a game from the first ``n`` rows of its trajectory (:data:`TRAJECTORY_COLUMNS`
    of :mod:`hydrotheory.sim.step`): the labels its game found as it was played."""
    return episode_labels(label_rows_of(traj, n), n, rc)


def label_bits(names) -> int:
    """The bits of a set of label names."""
    return sum(1 << b for b, name in enumerate(LABELS) if name in names)


def label_names(bits: int) -> set:
    """The label names of ``bits`` (empty for :data:`UNLABELLED`)."""
    return set() if bits < 0 else {name for b, name in enumerate(LABELS) if (bits >> b) & 1}
