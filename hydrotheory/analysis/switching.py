r"""The switch of Fig. 3: a pursuer that tailgates and then mirrors.

:func:`hydrotheory.analysis.strategies.find_switch` finds every switch between mirroring
(:math:`\Sigma = \Phi_e + \Phi_p \approx 0`) and tailgating (:math:`\Sigma \approx \pi`, Eq. C1);
Fig. 3 shows the first from tailgating to mirroring.  The search lives here, below the figures,
so that the episode is chosen with the data and :mod:`hydrotheory.figures.fig3_switching` only
draws it.
"""
from __future__ import annotations

import numpy as np

from hydrotheory.analysis.strategies import Switch, find_switch

__all__ = ["tail_to_mirror_switch"]


def tail_to_mirror_switch(traj, params) -> Switch | None:
    """The first tailgating -> mirroring switch of the trajectory, or ``None``."""
    for sw in find_switch(np.asarray(traj, dtype=float), params):
        if sw.before == "tailgating" and sw.after == "mirroring":
            return sw
    return None
