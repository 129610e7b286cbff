r"""Fig. 3: a pursuer switching from tailgating to mirroring.

(a) The bearing sum :math:`\Phi_e + \Phi_p` against :math:`t/T_{max}`: it sits
near :math:`\pi` while the pursuer tailgates and near 0 while it mirrors
(Eq. C1); the switch, found by :func:`hydrotheory.analysis.switching.tail_to_mirror_switch` and
given to the figure, is marked.  (b) Inset: the trajectory, time from lighter to darker colour, the
position at the switch marked.  The sum is wrapped to
:math:`(-\pi/2, 3\pi/2]` so that both 0 and :math:`\pi` lie away from the cut.
"""
from __future__ import annotations

import math

import numpy as np

from hydrotheory.figures import style
from hydrotheory.figures.tracks import draw_game

__all__ = ["bearing_sum_shifted", "fig3_switching"]

_T, _XP, _YP, _XE, _YE, _PHI_E, _PHI_P = 0, 1, 2, 4, 5, 8, 9


def bearing_sum_shifted(traj) -> np.ndarray:
    """Phi_e + Phi_p wrapped to (-pi/2, 3pi/2]."""
    arr = np.asarray(traj, dtype=float)
    s = arr[:, _PHI_E] + arr[:, _PHI_P]
    return 1.5 * math.pi - np.mod(1.5 * math.pi - s, 2.0 * math.pi)


def fig3_switching(traj, params, switch=None, label=""):
    """Fig. 3 from one trajectory (rows of ``TRAJECTORY_COLUMNS``); ``switch``: its
    :func:`hydrotheory.analysis.switching.tail_to_mirror_switch` (None: none marked)."""
    arr = np.asarray(traj, dtype=float)
    t = arr[:, _T] / params.Tmax
    fig = style.figure("one", aspect=0.62)
    ax = fig.add_subplot(1, 1, 1)
    ax.set_gid("panel:a")
    ax.plot(t, bearing_sum_shifted(arr), color="k", lw=0.6, gid="bearing-sum")
    for level, name in ((0.0, "mirroring"), (math.pi, "tailgating")):
        ax.axhline(level, color="0.6", ls="--", lw=0.6)
        ax.text(1.0, level, f" {name}", transform=ax.get_yaxis_transform(), fontsize=6, va="center",
                color="0.4")
    if switch is not None:
        ax.axvline(switch.t / params.Tmax, color=style.PURSUER, lw=0.8, ls=":", gid="switch")
    ax.set_xlabel(r"$t/T_{max}$")
    ax.set_ylabel(r"$\Phi_e+\Phi_p$")
    ax.set_yticks([-math.pi / 2, 0, math.pi / 2, math.pi, 3 * math.pi / 2],
                  [r"$-\pi/2$", "0", r"$\pi/2$", r"$\pi$", r"$3\pi/2$"])
    ax.set_ylim(-math.pi / 2, 3 * math.pi / 2)
    ax.set_xlim(0, max(t[-1], 1e-9))
    ax.set_title("(a)", loc="left", fontsize=8)
    inset = ax.inset_axes([0.52, 0.5, 0.3, 0.45])
    inset.set_gid("panel:b")
    draw_game(inset, arr, lw=0.6)
    if switch is not None:
        i = switch.index
        inset.plot([arr[i, _XP], arr[i, _XE]], [arr[i, _YP], arr[i, _YE]], color="k", lw=0.5,
                   marker="x", ms=3, gid="switch-position")
    inset.set_xticks([])
    inset.set_yticks([])
    inset.set_title("(b)", loc="left", fontsize=6, pad=1)
    if label:
        ax.text(0.01, 0.02, label, transform=ax.transAxes, fontsize=5, color="0.4")
    fig.tight_layout(pad=0.3)
    return fig
