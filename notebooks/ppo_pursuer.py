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
# # A PPO pursuer against a saved evader (Stable-Baselines3)
#
# The Gymnasium view of the game (`hydrotheory.sim.envs.MicroswimmerEnv`) lets any
# off-the-shelf learner play one side against a frozen opponent, the setting of one training
# phase of Sec. III.B.  Here an evader is trained with the package's own learner and saved to a
# policy file; that file is read back and frozen, and
# [Stable-Baselines3](https://stable-baselines3.readthedocs.io)'s PPO learns to pursue it.
#
# PPO sees what the paper's pursuer sees: the 13 features of Table I ($\hat R$, $\sin\gamma$,
# $\cos\gamma$, $\sin 2\gamma$, $\cos 2\gamma$ and $\omega$ from the flow the evader stirs, their
# memories and the bias), scaled as the package's learner scales them; the environment's three raw cues ($\omega$, $L$, $S$) are dropped, so both learners
# have the same information.  Its actions are the same three (straight, '+', '-'), its reward
# $-1$ per decision.  This is **not** the paper's learner: the paper trains a softmax-linear
# policy by natural actor-critic (Sec. III), PPO a small neural network by clipped policy
# gradients.  The two are compared below against the same evader, each trained for about the
# same number of decisions, with the uniform random pursuer as the floor.
#
# PPO needs the `rl` extra (`pip install -e ".[rl]"`: PyTorch); without it the PPO cells are
# skipped and only the package's learners are shown.

# %% tags=["parameters"]
# Parameters: change and rerun the notebook
import os

QUICK = os.environ.get("HYDROTHEORY_QUICK", "0") == "1"   # small sizes (tests); False: the paper's game
SEED = 0
TMAX_OVER_T0 = 10 if QUICK else 50      # game length; the paper: Tmax = 50 T0
EVADER_EPISODES = 100 if QUICK else 1000  # the evader's training games (against the random pursuer)
PPO_TIMESTEPS = 20_000 if QUICK else 200_000   # PPO's decisions; the natural actor-critic gets as many
EVAL_GAMES = 20 if QUICK else 50        # evaluation games per pursuer
EVAL_SEED = 1000 + SEED                 # evaluation games' seed (other games than in training)
POLICY_DIR = None   # None: a temporary folder (quick) or ../data; an existing evader file is reused
OVERRIDES = []

# %%
# %matplotlib inline
import numpy as np

from hydrotheory.core.params import Params

params = Params().with_overrides([*OVERRIDES, f"game.Tmax_over_T0={TMAX_OVER_T0}"])
print("parameter hash", params.digest())
print(f"Tmax = {params.game.Tmax_over_T0:g} T0 = {params.max_decisions} decisions")

try:
    import stable_baselines3
    import torch
except ImportError:
    HAVE_SB3 = False
    print('stable_baselines3 is not importable (pip install -e ".[rl]"): the PPO cells are skipped')
else:
    HAVE_SB3 = True
    torch.set_num_threads(1)      # one core: small networks gain nothing from threads
    print("stable_baselines3", stable_baselines3.__version__, "torch", torch.__version__)

# %% [markdown]
# ## The saved evader
#
# A natural actor-critic evader trained against the uniform random pursuer, written as a policy
# file with `save_policy` and read back with `load_policy`: the file is the opponent from here on.

# %%
import tempfile
from pathlib import Path

from hydrotheory.agents.policies import load_policy, random_policy, save_policy
from hydrotheory.learning.training import train_learner

if POLICY_DIR is None:
    POLICY_DIR = Path(tempfile.mkdtemp()) if QUICK else Path("..") / "data" / "ppo-pursuer"
POLICY_DIR = Path(POLICY_DIR)
POLICY_DIR.mkdir(parents=True, exist_ok=True)
evader_file = POLICY_DIR / f"evader-{params.digest()[:12]}-{SEED}-{EVADER_EPISODES}.npz"
if not evader_file.exists():
    trained = train_learner(params, "evader", random_policy(), EVADER_EPISODES, seed=SEED, progress=True)
    save_policy(evader_file, trained.xi, role="evader", feature_set=params.features.set,
                episodes=EVADER_EPISODES)
evader = load_policy(evader_file, seat="evader")
print(f"evader: {evader_file.name}, trained for the {evader.role}'s seat on the {evader.features} features")

# %% [markdown]
# ## The environment PPO sees
#
# `MicroswimmerEnv(role="pursuer", opponent=evader)` with a thin wrapper that keeps the 13
# features of Table I, multiplied by the natural actor-critic's own feature scales
# (`feature_scale`), so that the network's inputs are of order one.

# %%
import gymnasium as gym

from hydrotheory.learning.training import feature_scale
from hydrotheory.sim.envs import MicroswimmerEnv

RAW_CUES = 3     # omega, L, S lead the observation; the Table I features follow


class TableIFeatures(gym.ObservationWrapper):
    """The scaled Table I features of the environment's observation, as float32 for the network."""

    def __init__(self, env, scale):
        super().__init__(env)
        self.scale = np.asarray(scale)
        box = env.observation_space
        self.observation_space = gym.spaces.Box((box.low[RAW_CUES:] * self.scale).astype(np.float32),
                                                (box.high[RAW_CUES:] * self.scale).astype(np.float32),
                                                dtype=np.float32)

    def observation(self, observation):
        return (observation[RAW_CUES:] * self.scale).astype(np.float32)


def pursuer_env(render_mode=None):
    return TableIFeatures(MicroswimmerEnv(role="pursuer", opponent=evader, params=params, render_mode=render_mode),
                          feature_scale(params))


env = pursuer_env()
print("observation", env.observation_space.shape, "actions", env.action_space)

# %% [markdown]
# ## Training PPO
#
# Default PPO hyperparameters except a longer rollout and a discount closer to one, since a
# game lasts hundreds to thousands of decisions.  `Monitor` records each training game's length.

# %%
import time

if HAVE_SB3:
    from stable_baselines3 import PPO
    from stable_baselines3.common.monitor import Monitor

    train_env = Monitor(pursuer_env())
    model = PPO("MlpPolicy", train_env, n_steps=1024, batch_size=64, gamma=0.995, seed=SEED, device="cpu",
                verbose=0)
    start = time.perf_counter()
    model.learn(total_timesteps=PPO_TIMESTEPS)
    ppo_T = np.array(train_env.get_episode_lengths()) / params.max_decisions
    print(f"PPO: {model.num_timesteps} decisions, {len(ppo_T)} training games in "
          f"{time.perf_counter() - start:.1f} s")

# %% [markdown]
# ## The paper's learner for comparison
#
# The natural actor-critic pursuer (Sec. III) trained against the same evader file, game after
# game until it has made as many decisions as PPO.

# %%
nac_T, state, decisions, chunk = [], None, 0, 0
while decisions < PPO_TIMESTEPS:
    result = train_learner(params, "pursuer", evader, 5, seed=SEED, key=(chunk,), state=state)
    state, chunk = result.state, chunk + 1
    decisions += int(result.T.sum())
    nac_T.extend(result.T / params.max_decisions)
nac_T = np.array(nac_T)
nac = result.policy
print(f"natural actor-critic: {decisions} decisions, {len(nac_T)} training games")

# %% [markdown]
# ## Evaluation
#
# Fresh games (seed `EVAL_SEED`) against the saved evader.  PPO plays through the environment,
# its most likely action (deterministic) or a sampled one (stochastic); the random and natural
# actor-critic pursuers play in the package's `play_episodes`.  Game k starts from the same
# positions in both (`episode_rng(EVAL_SEED, k)`).

# %%
import pandas as pd

from hydrotheory.sim.game import play_episodes


def play_ppo(deterministic):
    """T/Tmax and capture of the EVAL_GAMES games of the trained PPO pursuer, played side by side
    so that the network decides for all live games at once."""
    games, obs = [], []
    for k in range(EVAL_GAMES):
        game = pursuer_env()
        o, _ = game.reset(seed=EVAL_SEED)
        for _ in range(k):          # each reset moves to the next game: game k starts as play_episodes' k
            o, _ = game.reset()
        games.append(game)
        obs.append(o)
    obs = np.array(obs)
    T, caught = np.ones(EVAL_GAMES), np.zeros(EVAL_GAMES, dtype=bool)
    live = np.ones(EVAL_GAMES, dtype=bool)
    while live.any():
        actions, _ = model.predict(obs[live], deterministic=deterministic)
        for k, action in zip(np.flatnonzero(live), actions):
            obs[k], _, terminated, truncated, info = games[k].step(int(action))
            if terminated or truncated:
                live[k], T[k], caught[k] = False, info["T_over_Tmax"], info["captured"]
    return T, caught


scores = {}
for name, pursuer in (("random", random_policy()), ("natural actor-critic", nac)):
    T, caught = play_episodes(params, pursuer, evader, EVAL_GAMES, seed=EVAL_SEED)
    scores[name] = (T / params.max_decisions, caught)
if HAVE_SB3:
    model.set_random_seed(SEED)     # the stochastic games' action samples
    scores["PPO deterministic"] = play_ppo(True)
    scores["PPO stochastic"] = play_ppo(False)

for name, (T, caught) in scores.items():
    print(f"{name} pursuer vs saved evader: capture fraction = {caught.mean():.2f}, "
          f"<T>/Tmax = {T.mean():.3f} +- {T.std(ddof=1) / np.sqrt(len(T)):.3f}")
summary = pd.DataFrame({"capture fraction": [c.mean() for _, c in scores.values()],
                        "<T>/Tmax": [T.mean() for T, _ in scores.values()]}, index=list(scores))
summary

# %% [markdown]
# Left: each training game's $T/T_{max}$ (running mean) against the decisions trained so far;
# right: the evaluation games, $\langle T\rangle/T_{max}$ with its standard error and the
# fraction captured above each bar.  Lower is a better pursuer; 1 is never caught.

# %%
import matplotlib.pyplot as plt


WINDOW = 10      # training games in the running mean


fig, (curve, bars) = plt.subplots(1, 2, figsize=(10, 3.8), constrained_layout=True)
curves = [("natural actor-critic", nac_T, "C1")] + ([("PPO", ppo_T, "C2")] if HAVE_SB3 else [])
for name, T, colour in curves:
    mean = pd.Series(T).rolling(WINDOW, min_periods=1).mean()
    curve.plot(np.cumsum(T * params.max_decisions), mean, color=colour, label=f"{name} (last {WINDOW} games)")
curve.axhline(scores["random"][0].mean(), color="C0", ls="--", label="random (evaluation)")
curve.set(xlabel="decisions trained", ylabel=r"$T/T_{max}$", ylim=(0, 1.05), title="training against the saved evader")
curve.legend(fontsize=8)

names = list(scores)
means = [scores[n][0].mean() for n in names]
sems = [scores[n][0].std(ddof=1) / np.sqrt(len(scores[n][0])) for n in names]
colours = ["C0", "C1", "C2", "C2"][:len(names)]
drawn = bars.bar(range(len(names)), means, yerr=sems, color=colours, capsize=3)
for i, rect in enumerate(drawn):
    if "stochastic" in names[i]:
        rect.set_hatch("//")
    bars.text(rect.get_x() + rect.get_width() / 2, min(means[i] + sems[i], 1.0) + 0.02,
              f"{scores[names[i]][1].mean():.0%} caught", ha="center", fontsize=8)
bars.set_xticks(range(len(names)), [n.replace(" ", "\n", 1) for n in names], fontsize=8)
bars.set(ylabel=r"$\langle T\rangle/T_{max}$", ylim=(0, 1.15), title=f"{EVAL_GAMES} evaluation games")
plt.show()

# %% [markdown]
# One evaluation game of the PPO pursuer (red) against the saved evader (blue), the first it
# caught if any, replayed and drawn by the environment (`render_mode="rgb_array"`): the speed of
# the swimmers' flow, their headings and recent trails, at the start, halfway and at the end.

# %%
if HAVE_SB3:
    T, caught = scores["PPO deterministic"]
    k = int(np.argmax(caught)) if caught.any() else 0
    play = pursuer_env(render_mode="rgb_array")
    obs, _ = play.reset(seed=EVAL_SEED)
    for _ in range(k):          # each reset moves to the next evaluation game
        obs, _ = play.reset()
    halfway = round(T[k] * params.max_decisions) // 2
    frames, done = [("start", play.render())], False
    while not done:
        action, _ = model.predict(obs, deterministic=True)
        obs, _, terminated, truncated, info = play.step(int(action))
        done = terminated or truncated
        if info["decisions"] == halfway:
            frames.append(("halfway", play.render()))
    outcome = "captured" if info["captured"] else "escaped"
    frames.append((f"end: T/Tmax = {info['T_over_Tmax']:.3f}, {outcome}", play.render()))
    fig, axes = plt.subplots(1, len(frames), figsize=(4 * len(frames), 4.3), constrained_layout=True)
    for ax, (title, frame) in zip(axes, frames):
        ax.imshow(frame)
        ax.set_title(f"game {k}, {title}", fontsize=9)
        ax.axis("off")
    plt.show()
