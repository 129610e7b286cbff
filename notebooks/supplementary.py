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
# # Supplementary studies: rotational noise, speed ratio, dipole strength
#
# Each study is a sweep spec (`hydrotheory/studies/*_small.toml`) run on Dask
# (`hydrotheory.sweep.dask_sweep.run_studies`): randomized pure pursuit and a freshly trained
# phase-1 pursuer over a parameter grid.  With `QUICK` a one-point spec written
# below replaces them.

# %% tags=["parameters"]
# Parameters: change and rerun the notebook
import os

QUICK = os.environ.get("HYDROTHEORY_QUICK", "0") == "1"   # small sizes (tests); False: the paper's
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

# %%
# %matplotlib inline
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

# %%
from hydrotheory.figures.supplementary import study_summary, supplementary_figure

for name, table in tables.items():
    display(study_summary(name, table))
    fig = supplementary_figure(name, table)
