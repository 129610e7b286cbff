r"""Numerical functions generated from the derivations.

Each function is :func:`sympy.lambdify` of a *derived* expression -- the first
order of the Stokeslet pair with :math:`F = 2\pi\nu D/\epsilon`, its vorticity and
gradient, the observer-frame rotation of the gradient, the observables, the
bearing and relative-heading angles, and the reduced mirroring/tailgating
dynamics -- with the same call signatures as the simulator's compiled kernels
(``hydrotheory.physics.dipole``, ``hydrotheory.physics.sensing``, ``hydrotheory.physics.geometry``).
They accept floats or NumPy arrays and return tuples.

Angles come from ``atan2`` of rotated components, so they lie in ``(-pi, pi]``
without any wrapping:

.. math::

    \Phi = \operatorname{atan2}(\bm n^\perp_\alpha\cdot\bm d, \bm n_\alpha\cdot\bm d),
    \quad \bm d = \bm x_{tgt} - \bm x_{obs}; \qquad
    \Theta = \operatorname{atan2}(\sin(\theta_t - \theta_o), \cos(\theta_t - \theta_o)).
"""
from functools import lru_cache

import sympy as sp

from hydrotheory.symbolic import cues, dipole as dp, mirroring as mr
from hydrotheory.symbolic.flow import X, Y, gradient_tensor, to_frame, vorticity
from hydrotheory.symbolic.stokeslet import F

__all__ = ["derived_field", "dipole_velocity", "dipole_vorticity", "dipole_gradient",
           "frame_cues", "closed_form_cues", "observables", "bearing_angle",
           "relative_heading", "reduced_rhs"]

_DX, _DY, _TH, _D = sp.symbols("dx dy theta D", real=True)


@lru_cache(maxsize=None)
def derived_field():
    """Velocity of the dipole in ``(dx, dy, theta, D)`` from the Stokeslet pair (A4 -> A5)."""
    (force,) = sp.solve(sp.Eq(dp.D, dp.dipole_strength()), F)
    u = dp.pair_leading_order().subs(F, force)
    return sp.simplify(u.subs({X: _DX, Y: _DY, dp.THETA: _TH, dp.D: _D}, simultaneous=True))


def _lambdify(args, exprs):
    f = sp.lambdify(args, exprs, modules="numpy", cse=True)
    return lambda *a: tuple(f(*a))


@lru_cache(maxsize=None)
def _velocity():
    return _lambdify((_DX, _DY, _TH, _D), list(derived_field()))


@lru_cache(maxsize=None)
def _gradient_matrix():
    return gradient_tensor(derived_field(), _DX, _DY)


@lru_cache(maxsize=None)
def _vorticity():
    f = sp.lambdify((_DX, _DY, _TH, _D), vorticity(derived_field(), _DX, _DY), "numpy", cse=True)
    return f


@lru_cache(maxsize=None)
def _gradient():
    return _lambdify((_DX, _DY, _TH, _D), list(_gradient_matrix()))


@lru_cache(maxsize=None)
def _frame_cues():
    xo, yo, tho, xs, ys, ths, ds = sp.symbols("x_obs y_obs theta_obs x_src y_src theta_src D_src",
                                              real=True)
    g = _gradient_matrix().subs({_DX: xo - xs, _DY: yo - ys, _TH: ths, _D: ds}, simultaneous=True)
    gp = to_frame(g, tho)
    return _lambdify((xo, yo, tho, xs, ys, ths, ds),
                     [gp[1, 0] - gp[0, 1], gp[0, 0], (gp[0, 1] + gp[1, 0]) / 2])


@lru_cache(maxsize=None)
def _closed_form():
    exprs = [e.subs(dp.D, _D) for e in cues.closed_form_cues()]
    return _lambdify((cues.R, cues.PHI, cues.THETA, _D), exprs)


@lru_cache(maxsize=None)
def _observables():
    w, L, S = sp.symbols("omega L S", real=True)
    return _lambdify((w, L, S), list(cues.observables(w, L, S)))


@lru_cache(maxsize=None)
def _angles():
    xo, yo, tho, xt, yt, tht = sp.symbols("x_obs y_obs theta_obs x_tgt y_tgt theta_tgt", real=True)
    d = sp.Matrix([xt - xo, yt - yo])
    along = sp.cos(tho) * d[0] + sp.sin(tho) * d[1]
    across = -sp.sin(tho) * d[0] + sp.cos(tho) * d[1]
    bearing = sp.lambdify((xo, yo, tho, xt, yt), sp.atan2(across, along), "numpy")
    rel = sp.lambdify((tho, tht), sp.atan2(sp.sin(tht - tho), sp.cos(tht - tho)), "numpy")
    return bearing, rel


@lru_cache(maxsize=None)
def _reduced():
    return _lambdify((mr.R, mr.PHI_E_BEARING, mr.V_P, mr.V_E, mr.OMEGA_E, mr.GAMMA),
                     list(mr.reduced_dynamics()))


def dipole_velocity(dx, dy, theta, D):
    """``(ux, uy)`` at displacement ``(dx, dy)`` from a dipole of heading ``theta`` (A5)."""
    return _velocity()(dx, dy, theta, D)


def dipole_vorticity(dx, dy, theta, D):
    """Vorticity ``d_x u_y - d_y u_x`` of the derived field (A7)."""
    return _vorticity()(dx, dy, theta, D)


def dipole_gradient(dx, dy, theta, D):
    """``(g_xx, g_xy, g_yx, g_yy)`` with ``g_ij = d u_i / d x_j``."""
    return _gradient()(dx, dy, theta, D)


def frame_cues(x_obs, y_obs, theta_obs, x_src, y_src, theta_src, D_src):
    """``(omega, L, S)`` of the source's field at the observer, in its frame (Eqs. 3-5)."""
    return _frame_cues()(x_obs, y_obs, theta_obs, x_src, y_src, theta_src, D_src)


def closed_form_cues(R, Phi, Theta, D):
    """``(omega, L, S)`` from the closed forms in ``R``, bearing ``Phi``, heading ``Theta``."""
    return _closed_form()(R, Phi, Theta, D)


def observables(omega, L, S):
    """``(omega, Rhat, gamma)`` of Appendix B."""
    return _observables()(omega, L, S)


def bearing_angle(x_obs, y_obs, theta_obs, x_tgt, y_tgt):
    """Bearing of the target from the observer's heading, in ``(-pi, pi]``."""
    return _angles()[0](x_obs, y_obs, theta_obs, x_tgt, y_tgt)


def relative_heading(theta_obs, theta_tgt):
    """``theta_tgt - theta_obs`` in ``(-pi, pi]``."""
    return _angles()[1](theta_obs, theta_tgt)


def reduced_rhs(R, Phi_e, v_p, v_e, Omega_e, Gamma):
    """``(R', Phi_e')`` of the reduced dynamics for constraint angle ``Gamma`` (Eqs. 6-7)."""
    return _reduced()(R, Phi_e, v_p, v_e, Omega_e, Gamma)
