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
# # Co-evolution, strategy gallery and a switch: Figs. 2 and 3
#
# Sec. III.B: alternating phases train the pursuer (odd phases) and the evader
# (even phases) with natural actor-critic.  Runs are written to `RUN_DIR` and
# resumed when rerun with the same parameters (a finished run is only read).
# Fig. 2(b)-(m) episodes are picked by strategy recognition
# (`hydrotheory.analysis.strategies`), Fig. 3 is an episode whose pursuer switches from
# tailgating to mirroring.

# %% tags=["parameters"]
# Parameters: change and rerun the notebook
import os

QUICK = os.environ.get("HYDROTHEORY_QUICK", "0") == "1"   # small sizes (tests); False: the paper's
SEED = 0
RUNS = 1 if QUICK else 3
PHASES = 2 if QUICK else 6
EPISODES_PER_PHASE = 100 if QUICK else 5000     # the paper: M = 5000
SWITCH_SEARCH = 20 if QUICK else 400             # fresh games searched for Fig. 3 if no stored one switches
EXPLOIT_EPISODES = 20 if QUICK else 500          # best-response training games per policy of run0
WORKERS = 2
RUN_DIR = None      # None: a folder under ../data named by the parameters and sizes
OVERRIDES = []

# %%
# %matplotlib inline
from IPython.display import Markdown, display

from hydrotheory.core.params import Params

params = Params().with_overrides(OVERRIDES) if OVERRIDES else Params()
print("parameter hash", params.digest())

# %%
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

# %%
import pandas as pd

from hydrotheory.reproduce.runs import learned_phase1
from hydrotheory.learning.runs import load_runs

runs = load_runs(RUN_DIR)
episodes = pd.concat([r.episodes for r in runs], ignore_index=True)
mean, sem = learned_phase1(episodes, EPISODES_PER_PHASE)
print(f"phase-1 pursuer, last {min(500, EPISODES_PER_PHASE)} episodes: <T>/Tmax = {mean:.3f} +- {sem:.3f} "
      "(paper: ~0.19)")
episodes.groupby(["phase", "learner"])["T_over_Tmax"].mean()

# %% [markdown]
# Fig. 2(a): $\langle T\rangle/T_{max}$ along the phases (`hydrotheory.figures.fig2_coevolution`).

# %%
from hydrotheory.figures.fig2_coevolution import fig2a_coevolution

fig2a = fig2a_coevolution(episodes, episodes_per_phase=EPISODES_PER_PHASE,
                          window=max(1, min(100, EPISODES_PER_PHASE // 5)))

# %% [markdown]
# Fig. 2(b)-(m): one stored episode per strategy, chosen by recognition (empty panels: none found).

# %%
from hydrotheory.analysis.designed_games import GALLERY_LAYOUT
from hydrotheory.figures.fig2_gallery import fig2_gallery
from hydrotheory.reproduce.runs import gallery_from_runs

picks, n = gallery_from_runs(runs, params)
print(f"{n} stored trajectories labelled")
for letter, pick in sorted(picks.items()):
    print(letter, "-" if pick is None else pick[0].caption())
fig2 = fig2_gallery(picks, GALLERY_LAYOUT, unit=params.game.R0)

# %% [markdown]
# Fig. 3: $\Phi_e + \Phi_p$ of an episode switching from tailgating ($\pi$) to mirroring (0).

# %%
from hydrotheory.analysis.switching import tail_to_mirror_switch
from hydrotheory.figures.fig3_switching import fig3_switching
from hydrotheory.analysis.switching import switching_episode

traj, label, info = switching_episode(runs, params, search=SWITCH_SEARCH, seed=SEED, progress=True)
print(info)
if traj is not None:
    fig3 = fig3_switching(traj, params, tail_to_mirror_switch(traj, params), label=label)

# %% [markdown]
# Exploitability: each phase's policies of run0 against a freshly trained best response.

# %%
from hydrotheory.learning.exploitability import run_exploitability
from hydrotheory.figures.exploitability import exploitability_figure
from hydrotheory.learning.runs import run_dir

table = run_exploitability(run_dir(RUN_DIR, 0), episodes=EXPLOIT_EPISODES, eval_episodes=EXPLOIT_EPISODES,
                           seed=SEED, last=min(500, EPISODES_PER_PHASE), workers=WORKERS, progress=True)
fig = exploitability_figure(table, title="run0")
table[["phase", "role", "reference_T", "br_T", "gap", "gap_sem"]]
