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
# # Randomized pure pursuit: Fig. 4
#
# Sec. IV.A.1: the pursuer heads for the evader or for its image, redrawing the
# target every $N_p$ decisions; the evader is uniform random.  The paper finds the
# minimum $\langle T\rangle/T_{max} \approx 0.4$ near $N_p = 400$, against about 0.19
# for the learned phase-1 pursuer (red dashed line).

# %% tags=["parameters"]
# Parameters: change and rerun the notebook
import os

QUICK = os.environ.get("HYDROTHEORY_QUICK", "0") == "1"   # small sizes (tests); False: the paper's
SEED = 0
N_P = (1, 20, 400, 5000) if QUICK else (1, 5, 20, 50, 100, 200, 400, 800, 1600, 5000)
EPISODES = 30 if QUICK else 2000     # games per N_p (the paper's figure: 2000)
WORKERS = 2
LEARNED = None       # a learned pursuer's <T>/Tmax (or (mean, sem)) to draw, e.g. 0.19
OVERRIDES = []

# %%
# %matplotlib inline
from IPython.display import Markdown, display

from hydrotheory.core.params import Params

params = Params().with_overrides(OVERRIDES) if OVERRIDES else Params()
print("parameter hash", params.digest())

# %%
from hydrotheory.analysis.baseline import best_persistency, pure_pursuit_scan
from hydrotheory.figures.fig4_pure_pursuit import fig4_pure_pursuit_scan

scan = pure_pursuit_scan(params, N_P, EPISODES, seed=SEED, workers=WORKERS, progress=True)
best = best_persistency(scan)
print(f"best N_p = {int(best['N_p'])}: <T>/Tmax = {best['mean_T_over_Tmax']:.3f} +- {best['sem']:.3f} "
      "(paper: ~0.4 at N_p ~ 400)")
scan

# %%
fig4 = fig4_pure_pursuit_scan(scan, LEARNED, best=best_persistency(scan))
