r"""Heading laws: kinematic constraints that impose a swimmer's heading (Appendix C).

A swimmer under a heading law has its heading set at every RK4 stage, with unbounded turning
rate, from its own position and its target's state (:mod:`hydrotheory.physics.dynamics`):

* ``LAW_CONSTRAINT``: :math:`\theta_p = 2\phi_e - \Gamma - \theta_e` (Eq. C4),
  :math:`\Gamma = \pi` mirroring, :math:`\Gamma = 0` tailgating;
* ``LAW_PURSUIT``: :math:`\theta_p = \phi_e + \Gamma`, ideal pure pursuit of the
  evader (:math:`\Gamma = 0`) or of its image (:math:`\Gamma = \pi`).

``phi_e`` is the direction from the controlled swimmer to its target.  The named strategies
built on these laws are in :mod:`hydrotheory.agents.controllers`.
"""
import math

from hydrotheory.core.jit import leaf_jit

__all__ = ["NO_LAW", "LAW_CONSTRAINT", "LAW_PURSUIT", "imposed_heading"]

NO_LAW, LAW_CONSTRAINT, LAW_PURSUIT = -1, 0, 1


@leaf_jit
def imposed_heading(xp, yp, xe, ye, te, law, Gamma):
    """The imposed theta_p (Eq. C4 or ideal pure pursuit) of a swimmer at (xp, yp) chasing (xe, ye, te)."""
    phi_e = math.atan2(ye - yp, xe - xp)
    if law == LAW_CONSTRAINT:
        return 2.0 * phi_e - Gamma - te
    return phi_e + Gamma
