"""Write the notebooks of this folder (nbformat v4, no outputs): ``python notebooks/build_notebooks.py``.

Every notebook only calls library functions of :mod:`hydrotheory`, and starts
with a parameters cell (tagged ``parameters``) holding a ``QUICK`` flag read
from the environment variable ``HYDROTHEORY_QUICK`` (``1``: small sizes, for
tests) and the sizes and seeds a user may change before rerunning.
"""
from __future__ import annotations

from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

HERE = Path(__file__).resolve().parent

QUICK_LINE = 'QUICK = os.environ.get("HYDROTHEORY_QUICK", "0") == "1"   # small sizes (tests); False: the paper\'s'


def params_cell(body: str):
    src = "# Parameters: change and rerun the notebook\nimport os\n\n" + QUICK_LINE + "\n" + body.strip()
    return new_code_cell(src, metadata={"tags": ["parameters"]})


def md(text: str):
    return new_markdown_cell(text.strip())


def code(text: str):
    return new_code_cell(text.strip())


SETUP = """
%matplotlib inline
from IPython.display import Markdown, display

from hydrotheory.core.params import Params

params = Params().with_overrides(OVERRIDES) if OVERRIDES else Params()
print("parameter hash", params.digest())
"""

# -- model + angles: Figs. 1 and 5, Table I ------------------------------------------------------
MODEL = [
    md("""
# The model: Figs. 1 and 5, Table I

Borra, Biferale, Cencini, Celani, *Phys. Rev. Fluids* **7**, 023103 (2022), Sec. II.
Fig. 1(a) draws the force-dipole flow (Eq. A5) and its vorticity (Eq. A7) from the
simulator's own field functions; (b) is a real simulated game (randomized pure
pursuit with $N_p = 400$ against a random evader) with the start distance $R_0$
and capture radius $R_c$; (c)-(d) and Fig. 5 show the angles of one state of that game.
"""),
    params_cell("""
SEED = 0              # seed of the sketched game
OVERRIDES = []        # parameter overrides, e.g. ["pursuer.D=0.05"]
"""),
    code(SETUP),
    code("""
from hydrotheory.figures.angle_sketch import legible_state
from hydrotheory.figures.fig1_model import fig1_model, sketch_game

k, res = sketch_game(params, seed=SEED)
print(f"episode {k}: T = {res.T} decisions, T/Tmax = {res.T_over_Tmax:.3f}, captured = {res.captured}")
fig1 = fig1_model(params, res.trajectory, label=f"seed {SEED}, episode {k}")
"""),
    md("Fig. 5: the angles in the fixed frame and the relative headings, from the same game."),
    code("""
from hydrotheory.figures.fig5_angles import fig5_angles

fig5 = fig5_angles(legible_state(res.trajectory))
"""),
    md("Table I: the features, generated from `hydrotheory.physics.sensing`'s definitions."),
    code("""
from hydrotheory.analysis.tables import table1_markdown

display(Markdown(table1_markdown(params.features.mu)))
"""),
]

# -- pure-pursuit scan: Fig. 4 ------------------------------------------------------------------
SCAN = [
    md("""
# Randomized pure pursuit: Fig. 4

Sec. III.A.1: the pursuer heads for the evader or for its image, redrawing the
target every $N_p$ decisions; the evader is uniform random.  The paper finds the
minimum $\\langle T\\rangle/T_{max} \\approx 0.4$ near $N_p = 400$, against about 0.19
for the learned phase-1 pursuer (red dashed line).
"""),
    params_cell("""
SEED = 0
N_P = (1, 20, 400, 5000) if QUICK else (1, 5, 20, 50, 100, 200, 400, 800, 1600, 5000)
EPISODES = 30 if QUICK else 2000     # games per N_p (the paper's figure: 2000)
WORKERS = 2
LEARNED = None       # a learned pursuer's <T>/Tmax (or (mean, sem)) to draw, e.g. 0.19
OVERRIDES = []
"""),
    code(SETUP),
    code("""
from hydrotheory.analysis.baseline import best_persistency, pure_pursuit_scan
from hydrotheory.figures.fig4_pure_pursuit import fig4_pure_pursuit_scan

scan = pure_pursuit_scan(params, N_P, EPISODES, seed=SEED, workers=WORKERS, progress=True)
best = best_persistency(scan)
print(f"best N_p = {int(best['N_p'])}: <T>/Tmax = {best['mean_T_over_Tmax']:.3f} +- {best['sem']:.3f} "
      "(paper: ~0.4 at N_p ~ 400)")
scan
"""),
    code("fig4 = fig4_pure_pursuit_scan(scan, LEARNED)"),
]

# -- training: Figs. 2 and 3 --------------------------------------------------------------------
TRAINING = [
    md("""
# Co-evolution, strategy gallery and a switch: Figs. 2 and 3

Sec. III.B: alternating phases train the pursuer (odd phases) and the evader
(even phases) with natural actor-critic.  Runs are written to `RUN_DIR` and
resumed when rerun with the same parameters (a finished run is only read).
Fig. 2(b)-(m) episodes are picked by strategy recognition
(`hydrotheory.analysis.strategies`), Fig. 3 is an episode whose pursuer switches from
tailgating to mirroring.
"""),
    params_cell("""
SEED = 0
RUNS = 1 if QUICK else 3
PHASES = 2 if QUICK else 6
EPISODES_PER_PHASE = 100 if QUICK else 5000     # the paper: M = 5000
SWITCH_SEARCH = 20 if QUICK else 400             # fresh games searched for Fig. 3 if no stored one switches
EXPLOIT_EPISODES = 20 if QUICK else 500          # best-response training games per policy of run 1
WORKERS = 2
RUN_DIR = None      # None: a folder under ../data named by the parameters and sizes
OVERRIDES = []
"""),
    code(SETUP),
    code("""
import tempfile
from pathlib import Path

from hydrotheory.learning.phases import train_runs

if RUN_DIR is None:
    root = Path(tempfile.mkdtemp()) if QUICK else Path("..") / "data"
    RUN_DIR = root / f"notebook-runs-{params.digest()[:12]}-{SEED}-{RUNS}x{PHASES}x{EPISODES_PER_PHASE}"
RUN_DIR = Path(RUN_DIR)
RUN_DIR.parent.mkdir(parents=True, exist_ok=True)
train_runs(params, RUN_DIR, runs_=RUNS, seed=SEED, phases=PHASES, episodes_per_phase=EPISODES_PER_PHASE,
           resume=True, workers=WORKERS, progress=True)
"""),
    code("""
import pandas as pd

from hydrotheory.reproduce.runs import learned_phase1
from hydrotheory.learning.runs import load_runs

runs = load_runs(RUN_DIR)
episodes = pd.concat([r.episodes for r in runs], ignore_index=True)
mean, sem = learned_phase1(episodes, EPISODES_PER_PHASE)
print(f"phase-1 pursuer, last {min(500, EPISODES_PER_PHASE)} episodes: <T>/Tmax = {mean:.3f} +- {sem:.3f} "
      "(paper: ~0.19)")
episodes.groupby(["phase", "learner"])["T_over_Tmax"].mean()
"""),
    md("Fig. 2(a): $\\langle T\\rangle/T_{max}$ along the phases (`hydrotheory.figures.fig2_coevolution`)."),
    code("""
from hydrotheory.figures.fig2_coevolution import fig2a_coevolution

fig2a = fig2a_coevolution(episodes, episodes_per_phase=EPISODES_PER_PHASE,
                          window=max(1, min(100, EPISODES_PER_PHASE // 5)))
"""),
    md("Fig. 2(b)-(m): one stored episode per strategy, chosen by recognition (empty panels: none found)."),
    code("""
from hydrotheory.figures.fig2_gallery import fig2_gallery
from hydrotheory.reproduce.runs import gallery_from_runs

picks, n = gallery_from_runs(runs, params)
print(f"{n} stored trajectories labelled")
for letter, pick in sorted(picks.items()):
    print(letter, "-" if pick is None else pick[0].caption())
fig2 = fig2_gallery(picks, unit=params.game.R0)
"""),
    md("Fig. 3: $\\Phi_e + \\Phi_p$ of an episode switching from tailgating ($\\pi$) to mirroring (0)."),
    code("""
from hydrotheory.figures.fig3_switching import fig3_switching, tail_to_mirror_switch
from hydrotheory.reproduce.runs import switching_episode

traj, label, info = switching_episode(runs, params, search=SWITCH_SEARCH, seed=SEED, progress=True)
print(info)
if traj is not None:
    fig3 = fig3_switching(traj, params, tail_to_mirror_switch(traj, params), label=label)
"""),
    md("Exploitability: each phase's policies of run 1 against a freshly trained best response."),
    code("""
from hydrotheory.learning.exploit import run_exploitability
from hydrotheory.figures.exploitability import exploitability_figure
from hydrotheory.learning.runs import run_dir

table = run_exploitability(run_dir(RUN_DIR, 0), episodes=EXPLOIT_EPISODES, eval_episodes=EXPLOIT_EPISODES,
                           seed=SEED, last=min(500, EPISODES_PER_PHASE), workers=WORKERS, progress=True)
fig = exploitability_figure(table, title="run 1")
table[["phase", "role", "reference_T", "br_T", "gap", "gap_sem"]]
"""),
]

# -- reduced model ------------------------------------------------------------------------------
REDUCED = [
    md("""
# The reduced model of mirroring and tailgating (Eqs. 6-7, Appendix C)

A kinematic pursuer that enforces mirroring or tailgating exactly, played in the
full simulator, against the $(R, \\Phi_e)$ ODEs of Eqs. (6)-(7), without and with
the dipole terms, driven by the same evader actions (`hydrotheory.theory.reduced`); then
the survival of mirroring against the random evader (`hydrotheory.theory.first_passage`).
"""),
    params_cell("""
SEED = 0
STRATEGY = "mirroring"          # or "tailgating"
GAMES = 20 if QUICK else 300    # games per survival curve
WORKERS = 2
OVERRIDES = []                   # e.g. ["pursuer.v=0.15", "pursuer.varpi=4.5"] for v_p > v_e
"""),
    code(SETUP),
    code("""
from hydrotheory.figures.reduced_model import fig_reduced_model, reduced_comparison_data
from hydrotheory.theory.reduced import departure

data = reduced_comparison_data(params, seed=SEED, strategy=STRATEGY)
for case in ("no_flow", "flow"):
    for model in ("paper", "dipole"):
        print(case, model, departure(data[case], model))
fig = fig_reduced_model(data)
"""),
    code("""
from hydrotheory.figures.reduced_model import fig_first_passage, first_passage_data

survival = first_passage_data(params, GAMES, seed=SEED, workers=WORKERS)
fig = fig_first_passage(survival)
"""),
]

# -- supplementary studies ----------------------------------------------------------------------
SUPPLEMENTARY = [
    md("""
# Supplementary studies: rotational noise, speed ratio, dipole strength

Each study is a sweep spec (`hydrotheory/studies/*_small.toml`) run on Dask
(`hydrotheory.sweep.dask_sweep.run_studies`): randomized pure pursuit and a freshly trained
phase-1 pursuer over a parameter grid.  With `QUICK` a one-point spec written
below replaces them.
"""),
    params_cell("""
STUDIES = ["noise_small", "speed_ratio_small", "dipole_small"]
WORKERS = 2
OUT_DIR = None          # None: a temporary folder (QUICK) or ../data/notebook-studies
QUICK_SPEC = '''
name = "noise_small"
root_seed = 2022
replicates = 1
tasks = ["pure_pursuit_phase"]
[grid]
"game.D_r" = [0.0, 1.0]
[args.pure_pursuit_phase]
episodes = 10
N_p = 400
'''
"""),
    code("""
%matplotlib inline
import tempfile
from pathlib import Path

from hydrotheory.sweep.dask_sweep import run_studies
from hydrotheory.sweep.spec import load_spec, parse_spec

specs = [parse_spec(QUICK_SPEC)] if QUICK else [load_spec(s) for s in STUDIES]
if OUT_DIR is None:
    OUT_DIR = Path(tempfile.mkdtemp()) if QUICK else Path("..") / "data" / "notebook-studies"
tables = run_studies(specs, OUT_DIR, workers=WORKERS, progress=True)
for name, table in tables.items():
    print(name, len(table), "tasks")
"""),
    code("""
from hydrotheory.figures.supplementary import study_summary, supplementary_figure

for name, table in tables.items():
    display(study_summary(name, table))
    fig = supplementary_figure(name, table)
"""),
]

# -- theory (issue 3) ---------------------------------------------------------------------------
THEORY = [
    md("""
# The theory behind the simulator, derived with sympy

Every formula below is computed by `hydrotheory.symbolic` (nothing is typed by hand):
the 2D Stokeslet (Appendix A, Eqs. A1-A3), the force-dipole limit (A4-A5), its
stream function and vorticity (A6-A7), the cues in the observer's frame (Eqs. 3-5,
Appendix B), the relation of $\\gamma$ to the bearing, the 180-degree symmetries,
the mirroring / tailgating reduction (Eqs. 6-7, Appendix C) and the audit of the
equations as printed.  The last section extends the analysis to a puller and to a
different swimmer field.
"""),
    params_cell("""
AUDIT_EQUATIONS = ["(A5)", "(A7)", "(4)", "(5)", "(C1)", "(C2)"] if QUICK else None   # None: every equation
"""),
    code("""
import sympy as sp
from IPython.display import Markdown, display

from hydrotheory.symbolic import cues, dipole, flow, mirroring, stokeslet, swimmers


def show(label, expr):
    display(Markdown(f"**{label}**: $" + sp.latex(expr) + "$"))
"""),
    md("## The 2D Stokeslet (A1-A3)"),
    code("""
G = stokeslet.greens_tensor()
show("Green's tensor $G_{ij}$", G)
u_s = stokeslet.stokeslet_velocity()
show("Stokeslet velocity", sp.simplify(u_s))
show("pressure", stokeslet.stokeslet_pressure())
show("incompressible", stokeslet.is_incompressible())
show("forcing coefficient", stokeslet.forcing_coefficient())
"""),
    md("## The force-dipole limit (A4-A5)"),
    code("""
show("pair of opposite Stokeslets, first order in $\\\\epsilon$", sp.simplify(dipole.pair_leading_order()))
show("dipole velocity (Cartesian)", sp.simplify(dipole.dipole_velocity()))
show("dipole velocity (polar)", dipole.dipole_velocity_polar())
show("dipole strength $D$", dipole.dipole_strength())
"""),
    md("## Stream function and vorticity (A6-A7)"),
    code("""
show("stream function $\\\\Psi$", dipole.stream_function_polar())
show("vorticity $\\\\omega$", dipole.vorticity_polar())
show("check $\\\\omega = -\\\\Delta\\\\Psi$",
     sp.simplify(dipole.dipole_vorticity() + flow.laplacian(dipole.stream_function())))
"""),
    md("## Cues in the observer's frame (Eqs. 3-5, Appendix B)"),
    code("""
print("rotation covariant:", cues.is_rotation_covariant())
omega, L, S = cues.closed_form_cues()
show("vorticity $\\\\omega$", omega)
show("strain $\\\\mathcal{L}$", L)
show("strain $\\\\mathcal{S}$", S)
w, Rhat, gamma = cues.observables(omega, L, S)
show("$\\\\hat R$", sp.simplify(Rhat))
"""),
    md("## The $\\gamma$ relation: $\\gamma = 4\\Phi - 2\\Theta + \\delta$"),
    code("""
D = dipole.D
pusher, puller = sp.Symbol("D", positive=True), sp.Symbol("D", negative=True)
show("$\\\\delta$ for a pusher ($D>0$)", cues.gamma_offset(pusher))
show("$\\\\delta$ for a puller ($D<0$)", cues.gamma_offset(puller))
"""),
    md("## Symmetries: which transformations leave the cues unchanged"),
    code("""
for name in cues.TRANSFORMS:
    print(f"{name:>20}: {cues.TRANSFORMS[name]} -> invariant: {bool(cues.is_invariant([omega, L, S], name))}")
"""),
    md("## Mirroring and tailgating (Appendix C, Eqs. C1-C10, 6-7)"),
    code("""
for strategy in ("mirroring", "tailgating"):
    show(f"{strategy}: $\\\\Phi_p + \\\\Phi_e$ (C1)", sp.simplify(mirroring.bearing_sum(strategy)))
left, right = mirroring.identity_sides()
show("(C2) $2\\\\Phi_e - \\\\Theta_e - (\\\\Phi_p + \\\\Phi_e - \\\\pi)$", sp.simplify(left - right))
show("(C4) $\\\\theta_e$", mirroring.constraint_theta_e())
for sign, name in ((1, "mirroring"), (-1, "tailgating")):
    Rdot, Phidot = mirroring.signed_dynamics(sign)
    show(f"{name}: $\\\\dot R$ (Eq. 6)", Rdot)
    show(f"{name}: $\\\\dot\\\\Phi_e$ (Eq. 7)", Phidot)
"""),
    md("## Audit of the equations as printed (`hydrotheory verify`)"),
    code("""
from hydrotheory.symbolic.audit import render_markdown, run_audit

entries = run_audit(AUDIT_EQUATIONS)
display(Markdown(render_markdown(entries)))
"""),
    md("""
## Extending: a puller, and another swimmer field

Every function of `hydrotheory.symbolic.cues` takes a *field*, a function
`theta -> u(x, y)`.  `swimmers.force_dipole(strength)` with a negative strength is a
puller; `swimmers.source_dipole()` is the potential dipole of a squirmer-like body
(polar, $1/r^2$); `swimmers.superpose` adds fields.  The cues, their closed form and
the symmetry checks then follow exactly as above.
"""),
    code("""
puller_field = swimmers.force_dipole(sp.Symbol("D", negative=True))
p_omega, p_L, p_S = cues.closed_form_cues(cues.frame_cues(puller_field))
show("puller: $\\\\omega$", p_omega)
show("puller: $\\\\mathcal{L}$", p_L)

source = swimmers.source_dipole()
print("source dipole rotation covariant:", cues.is_rotation_covariant(source))
s_omega, s_L, s_S = (sp.simplify(c) for c in cues.frame_cues(source))
show("source dipole: $\\\\omega$ (irrotational)", s_omega)
show("source dipole: $\\\\mathcal{L}$", s_L)
show("source dipole: $\\\\mathcal{S}$", s_S)
for name in cues.TRANSFORMS:
    print(f"source dipole, {name:>20}: invariant: {bool(cues.is_invariant([s_omega, s_L, s_S], name))}")

mixed = swimmers.superpose(swimmers.force_dipole(), source)
excess = [sp.simplify(m - a - b) for m, a, b in zip(cues.frame_cues(mixed), cues.frame_cues(), cues.frame_cues(source))]
show("pusher + source dipole: cues minus the sum of both (Stokes flow is linear)", sp.Matrix(excess))
"""),
]

NOTEBOOKS = {
    "model_and_angles.ipynb": MODEL,
    "coevolution_gallery_switching.ipynb": TRAINING,
    "pure_pursuit_scan.ipynb": SCAN,
    "reduced_model.ipynb": REDUCED,
    "supplementary.ipynb": SUPPLEMENTARY,
    "theory.ipynb": THEORY,
}


def build(folder=HERE) -> list[Path]:
    """Write every notebook into ``folder`` (no outputs, no execution counts)."""
    paths = []
    for name, cells in NOTEBOOKS.items():
        for i, cell in enumerate(cells):  # stable ids: rebuilding gives the same bytes
            cell["id"] = f"{Path(name).stem.replace('_', '-')}-{i:02d}"
        nb = new_notebook(cells=cells, metadata={
            "kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"},
            "language_info": {"name": "python"}})
        nbformat.validate(nb)
        path = Path(folder) / name
        text = nbformat.writes(nb)
        path.write_text(text if text.endswith("\n") else text + "\n")
        paths.append(path)
    return paths


if __name__ == "__main__":
    for p in build():
        print(p)
