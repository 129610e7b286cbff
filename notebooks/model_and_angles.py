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
# # The model: Figs. 1 and 5, Table I
#
# Borra, Biferale, Cencini, Celani, *Phys. Rev. Fluids* **7**, 023103 (2022), Sec. II.
# Fig. 1(a) draws the force-dipole flow (Eq. A5) and its vorticity (Eq. A7) from the
# simulator's own field functions; (b) is a real simulated game (randomized pure
# pursuit with $N_p = 400$ against a random evader) with the start distance $R_0$
# and capture radius $R_c$; (c)-(d) and Fig. 5 show the angles of one state of that game.

# %% tags=["parameters"]
# Parameters: change and rerun the notebook
import os

QUICK = os.environ.get("HYDROTHEORY_QUICK", "0") == "1"   # small sizes (tests); False: the paper's
SEED = 0              # seed of the sketched game
OVERRIDES = []        # parameter overrides, e.g. ["pursuer.D=0.05"]

# %%
# %matplotlib inline
from IPython.display import Markdown, display

from hydrotheory.core.params import Params

params = Params().with_overrides(OVERRIDES) if OVERRIDES else Params()
print("parameter hash", params.digest())

# %%
from hydrotheory.analysis.model_games import model_flow, sketch_game
from hydrotheory.figures.fig1_model import fig1_model
from hydrotheory.physics.geometry import angle_sketch, trajectory_sketch

k, res = sketch_game(params, seed=SEED)
print(f"episode {k}: T = {res.T} decisions, T/Tmax = {res.T_over_Tmax:.3f}, captured = {res.captured}")
sketch = trajectory_sketch(res.trajectory)
fig1 = fig1_model(params, res.trajectory, model_flow(params), sketch, label=f"seed {SEED}, episode {k}")

# %% [markdown]
# Fig. 5: the angles in the fixed frame and the relative headings, from the same game.

# %%
from hydrotheory.figures.fig5_angles import fig5_angles

fig5 = fig5_angles(angle_sketch(sketch["state"]))

# %% [markdown]
# Table I: the features, generated from `hydrotheory.physics.sensing`'s definitions.

# %%
from hydrotheory.analysis.tables import table1_markdown

display(Markdown(table1_markdown(params.features.mu)))
