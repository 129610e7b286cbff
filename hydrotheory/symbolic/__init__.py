r"""Symbolic theory of the model (sympy only; nothing numeric from ``hydrotheory``).

Derivations, in the paper's order:

==============================  ==================================================================
:mod:`.flow`                    stream function, vorticity, gradient tensor, observer frame
:mod:`.stokeslet`               2D Stokeslet, its pressure and the sign of the point force (A1-A3)
:mod:`.dipole`                  force-dipole limit, velocity, stream function, vorticity (A4-A7)
:mod:`.swimmers`                other far fields (puller, source dipole) for extensions
:mod:`.cues`                    vorticity and strains in the observer frame, observables,
                                the 180-degree symmetries (Eqs. 3-5, App. B)
:mod:`.mirroring`               mirroring / tailgating reduction (App. C, Eqs. 6-7, C1-C10)
:mod:`.identities`              the one judge of every identity (exact, then 50-digit sampling)
:mod:`.claims`, :mod:`.audit`   each printed equation against the derivations (``hydrotheory verify``)
:mod:`.printed_main`,           the paper's equations encoded as printed
:mod:`.printed_appendix`
:mod:`.codegen`                 lambdified derived expressions, same signatures as the kernels
==============================  ==================================================================

>>> from hydrotheory.symbolic import cues
>>> cues.closed_form_cues()[1]
-D*cos(4*Phi - 2*Theta)/R**2
"""

__all__ = ["flow", "stokeslet", "dipole", "swimmers", "cues", "mirroring", "identities",
           "claims", "audit", "printed_main", "printed_appendix", "codegen"]
