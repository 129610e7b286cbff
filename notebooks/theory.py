# ---
# jupyter:
#   jupytext:
#     formats: ipynb//ipynb,py:percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # The theory behind the simulator, derived with sympy
#
# Every formula below is computed by `hydrotheory.symbolic` (nothing is typed by hand):
# the 2D Stokeslet (Appendix A, Eqs. A1-A3), the force-dipole limit (A4-A5), its
# stream function and vorticity (A6-A7), the cues in the observer's frame (Eqs. 3-5,
# Appendix B), the relation of $\gamma$ to the bearing, the 180-degree symmetries,
# the mirroring / tailgating reduction (Eqs. 6-7, Appendix C) and the audit of the
# equations as printed.  The last section extends the analysis to a puller and to a
# different swimmer field.

# %% tags=["parameters"]
# Parameters: change and rerun the notebook
import os

QUICK = os.environ.get("HYDROTHEORY_QUICK", "0") == "1"   # small sizes (tests); False: the paper's
AUDIT_EQUATIONS = ["(A5)", "(A7)", "(4)", "(5)", "(C1)", "(C2)"] if QUICK else None   # None: every equation

# %%
import sympy as sp
from IPython.display import Markdown, display

from hydrotheory.symbolic import cues, dipole, flow, mirroring, stokeslet, swimmers


def show(label, expr):
    display(Markdown(f"**{label}**: $" + sp.latex(expr) + "$"))


# %% [markdown]
# ## The 2D Stokeslet (A1-A3)

# %%
G = stokeslet.greens_tensor()
show("Green's tensor $G_{ij}$", G)
u_s = stokeslet.stokeslet_velocity()
show("Stokeslet velocity", sp.simplify(u_s))
show("pressure", stokeslet.stokeslet_pressure())
show("incompressible", stokeslet.is_incompressible())
show("forcing coefficient", stokeslet.forcing_coefficient())

# %% [markdown]
# ## The force-dipole limit (A4-A5)

# %%
show("pair of opposite Stokeslets, first order in $\\epsilon$", sp.simplify(dipole.pair_leading_order()))
show("dipole velocity (Cartesian)", sp.simplify(dipole.dipole_velocity()))
show("dipole velocity (polar)", dipole.dipole_velocity_polar())
show("dipole strength $D$", dipole.dipole_strength())

# %% [markdown]
# ## Stream function and vorticity (A6-A7)

# %%
show("stream function $\\Psi$", dipole.stream_function_polar())
show("vorticity $\\omega$", dipole.vorticity_polar())
show("check $\\omega = -\\Delta\\Psi$",
     sp.simplify(dipole.dipole_vorticity() + flow.laplacian(dipole.stream_function())))

# %% [markdown]
# ## Cues in the observer's frame (Eqs. 3-5, Appendix B)

# %%
print("rotation covariant:", cues.is_rotation_covariant())
omega, L, S = cues.closed_form_cues()
show("vorticity $\\omega$", omega)
show("strain $\\mathcal{L}$", L)
show("strain $\\mathcal{S}$", S)
w, Rhat, gamma = cues.observables(omega, L, S)
show("$\\hat R$", sp.simplify(Rhat))

# %% [markdown]
# ## The $\gamma$ relation: $\gamma = 4\Phi - 2\Theta + \delta$

# %%
D = dipole.D
pusher, puller = sp.Symbol("D", positive=True), sp.Symbol("D", negative=True)
show("$\\delta$ for a pusher ($D>0$)", cues.gamma_offset(pusher))
show("$\\delta$ for a puller ($D<0$)", cues.gamma_offset(puller))

# %% [markdown]
# ## Symmetries: which transformations leave the cues unchanged

# %%
for name in cues.TRANSFORMS:
    print(f"{name:>20}: {cues.TRANSFORMS[name]} -> invariant: {bool(cues.is_invariant([omega, L, S], name))}")

# %% [markdown]
# ## Mirroring and tailgating (Appendix C, Eqs. C1-C10, 6-7)

# %%
for strategy in ("mirroring", "tailgating"):
    show(f"{strategy}: $\\Phi_p + \\Phi_e$ (C1)", sp.simplify(mirroring.bearing_sum(strategy)))
left, right = mirroring.identity_sides()
show("(C2) $2\\Phi_e - \\Theta_e - (\\Phi_p + \\Phi_e - \\pi)$", sp.simplify(left - right))
show("(C4) $\\theta_e$", mirroring.constraint_theta_e())
for sign, name in ((1, "mirroring"), (-1, "tailgating")):
    Rdot, Phidot = mirroring.signed_dynamics(sign)
    show(f"{name}: $\\dot R$ (Eq. 6)", Rdot)
    show(f"{name}: $\\dot\\Phi_e$ (Eq. 7)", Phidot)

# %% [markdown]
# ## Audit of the equations as printed (`hydrotheory verify`)

# %%
from hydrotheory.symbolic.audit import render_markdown, run_audit

entries = run_audit(AUDIT_EQUATIONS)
display(Markdown(render_markdown(entries)))

# %% [markdown]
# ## Extending: a puller, and another swimmer field
#
# Every function of `hydrotheory.symbolic.cues` takes a *field*, a function
# `theta -> u(x, y)`.  `swimmers.force_dipole(strength)` with a negative strength is a
# puller; `swimmers.source_dipole()` is the potential dipole of a squirmer-like body
# (polar, $1/r^2$); `swimmers.superpose` adds fields.  The cues, their closed form and
# the symmetry checks then follow exactly as above.

# %%
puller_field = swimmers.force_dipole(sp.Symbol("D", negative=True))
p_omega, p_L, p_S = cues.closed_form_cues(cues.frame_cues(puller_field))
show("puller: $\\omega$", p_omega)
show("puller: $\\mathcal{L}$", p_L)

source = swimmers.source_dipole()
print("source dipole rotation covariant:", cues.is_rotation_covariant(source))
s_omega, s_L, s_S = (sp.simplify(c) for c in cues.frame_cues(source))
show("source dipole: $\\omega$ (irrotational)", s_omega)
show("source dipole: $\\mathcal{L}$", s_L)
show("source dipole: $\\mathcal{S}$", s_S)
for name in cues.TRANSFORMS:
    print(f"source dipole, {name:>20}: invariant: {bool(cues.is_invariant([s_omega, s_L, s_S], name))}")

mixed = swimmers.superpose(swimmers.force_dipole(), source)
excess = [sp.simplify(m - a - b) for m, a, b in zip(cues.frame_cues(mixed), cues.frame_cues(), cues.frame_cues(source))]
show("pusher + source dipole: cues minus the sum of both (Stokes flow is linear)", sp.Matrix(excess))
