"""Flow of the images of a force dipole inside the no-slip circle |x| = a: generated, do not edit.

Written by :func:`hydrotheory.symbolic.arena.kernel_source` from the sympy derivation of
:mod:`hydrotheory.symbolic.arena` (complex Goursat functions, evaluated in complex arithmetic);
``tests/test_arena.py`` checks that this file is what the derivation generates and compares the
kernel with the lambdified expressions.
"""
from cmath import log  # noqa: F401  (used by the generated code, if at all)

from hydrotheory.core.jit import jit

__all__ = ["arena_image_flow"]


@jit
def arena_image_flow(x, y, x_0, y_0, nx, ny, D, a):
    """(u_x, u_y, g_xx, g_xy, g_yx, g_yy) at (x, y) of the images of the dipole (x0, y0, nx, ny, D) in the arena a."""
    z, zb = complex(x, y), complex(x, -y)
    z0, zb0 = complex(x_0, y_0), complex(x_0, -y_0)
    n, nb = complex(nx, ny), complex(nx, -ny)
    t0 = a**2
    t1 = 1/t0
    t2 = z0*zb
    t3 = -t2
    t4 = t0 + t3
    t5 = t4**3
    t6 = 1/t5
    t7 = z**3
    t8 = z0*zb0
    t9 = t0 - t8
    t10 = t4**2
    t11 = nb*t10
    t12 = t11*t9
    t13 = z*zb0
    t14 = t0 - t13
    t15 = n*t14
    t16 = t0*t10
    t17 = t15*t16
    t18 = t14*z0
    t19 = z**2
    t20 = t11*t19
    t21 = t14**2
    t22 = n*t21
    t23 = 2*t0
    t24 = t23 + t3
    t25 = t2*t24
    t26 = t22*t25
    t27 = -t0*t22*t24*z0 + t12*t7 + t17*z - t18*t20 + t26*z
    t28 = nb*t4
    t29 = nb*t5
    t30 = t11*t23
    t31 = n*t9
    t32 = t31*zb
    t33 = t23*t24
    t34 = t14*t4
    t35 = z0**2
    t36 = nb*t35
    t37 = t36*zb
    t38 = n*zb0
    t39 = t24*t38 + t32 - t37
    t40 = 2*t10*t38
    t41 = t0*t28
    t42 = zb**2
    t43 = 3*t0 - 4*t8
    t44 = n*t42*t43
    t45 = t0*t11 + t2*t41 + 2*t31*z0*zb**3 + t4*t44 - t40*zb
    t46 = t14*t45
    t47 = -t0*t34*t39 + t14*t32*t33 + t17*zb + t18*t30 - t19*t29*zb0 - t46*z
    t48 = t15*t47 + t27*t28
    t49 = D*t1*t48*t6
    t50 = 1/t21
    t51 = (1/2)*t50
    t52 = t14*z
    t53 = 2*z0
    t54 = 2*t13
    t55 = D*t1
    t56 = t51*t55*t6
    t57 = t56*(t15*(t0*t39*t4*zb0 - t16*t38*zb - t29*t54 - t30*t8 - t32*t33*zb0 + t45*z*zb0 - t46) + t28*(-n*t13*t16 - t11*t52*t53 + 3*t12*t19 - t15*t25*t54 + t15*t33*t8 + t17 + t20*t8 + t26) - t38*t47)
    t58 = t49*zb0/t14**3
    t59 = t15*t23
    t60 = t0*t34
    t61 = t56*(-nb*t27*z0 + t15*(n*t0*t10*t14 + 2*n*t0*t14*t24*t9 + 3*nb*t10*t19*z0*zb0 + t0*t14*t39*z0 - t14*t2*t23*t31 - t2*t4*t59 - 4*t36*t60 - t52*(2*n*t4*t43*zb + 4*n*t4*z0*zb*zb0 + 6*n*t42*t9*z0 - t0*t37 - t40 - t41*z0 - t44*z0) - t60*(-n*t8 + n*t9 - t36)) + t28*(n*t0*t21*t35 + n*t21*t24*z*z0 + 2*nb*t14*t19*t35*t4 - t22*t35*z*zb - t28*t53*t7*t9 - t4*t59*z*z0)) + (3/2)*t48*t50*t55*z0/t4**4
    U = -t49*t51
    Ux = -t57 - t58 - t61
    Uy = 1j*(-t57 - t58 + t61)
    return U.real, U.imag, Ux.real, Uy.real, Ux.imag, Uy.imag
