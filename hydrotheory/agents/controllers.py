r"""The full-information pursuers of Appendix C: mirroring and tailgating as heading laws.

A controller is a policy of kind ``CONTROLLER`` (:func:`hydrotheory.agents.policies.controller_policy`)
that names a heading law of :mod:`hydrotheory.physics.constraints` and a Gamma per decision:
``LAW_CONSTRAINT`` with :math:`\Gamma_+ = \pi` is mirroring and :math:`\Gamma_- = 0`
tailgating (Eq. C3); the sign of Eqs. (6)-(7) is + for mirroring and - for tailgating.
"""
import math

from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.physics.constraints import LAW_CONSTRAINT, LAW_PURSUIT, NO_LAW

__all__ = ["NO_LAW", "LAW_CONSTRAINT", "LAW_PURSUIT", "GAMMA", "SIGN", "strategy_gamma"]

#: Gamma of Eq. (C3) and the sign of Eqs. (6)-(7): + mirroring, - tailgating.
GAMMA = {"mirroring": math.pi, "tailgating": 0.0}
SIGN = {"mirroring": 1.0, "tailgating": -1.0}


def strategy_gamma(strategy: str) -> float:
    """Gamma of a named strategy (Eq. C3)."""
    if strategy not in GAMMA:
        raise HydrotheoryError(f"strategy must be 'mirroring' or 'tailgating', got {strategy!r}")
    return GAMMA[strategy]
