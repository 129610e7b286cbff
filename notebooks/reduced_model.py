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
# # The reduced model of mirroring and tailgating (Eqs. 6-7, Appendix C)
#
# A kinematic pursuer that enforces mirroring or tailgating exactly, played in the
# full simulator, against the $(R, \Phi_e)$ ODEs of Eqs. (6)-(7), without and with
# the dipole terms, driven by the same evader actions (`hydrotheory.theory.reduced`); then
# the survival of mirroring against the random evader (`hydrotheory.theory.first_passage`).

# %% tags=["parameters"]
# Parameters: change and rerun the notebook
import os

QUICK = os.environ.get("HYDROTHEORY_QUICK", "0") == "1"   # small sizes (tests); False: the paper's
SEED = 0
STRATEGY = "mirroring"          # or "tailgating"
GAMES = 20 if QUICK else 300    # games per survival curve
WORKERS = 2
OVERRIDES = []                   # e.g. ["pursuer.v=0.15", "pursuer.varpi=4.5"] for v_p > v_e

# %%
# %matplotlib inline
from IPython.display import Markdown, display

from hydrotheory.core.params import Params

params = Params().with_overrides(OVERRIDES) if OVERRIDES else Params()
print("parameter hash", params.digest())

# %%
from hydrotheory.analysis.reduced_model import reduced_comparison_data
from hydrotheory.figures.reduced_model import fig_reduced_model
from hydrotheory.theory.reduced import departure

data = reduced_comparison_data(params, seed=SEED, strategy=STRATEGY)
for case in ("no_flow", "flow"):
    for model in ("paper", "dipole"):
        print(case, model, departure(data[case], model))
fig = fig_reduced_model(data)

# %%
from hydrotheory.analysis.reduced_model import first_passage_data
from hydrotheory.figures.reduced_model import fig_first_passage

survival = first_passage_data(params, GAMES, seed=SEED, workers=WORKERS)
fig = fig_first_passage(survival)
