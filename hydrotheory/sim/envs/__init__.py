"""Environments for other learners (optional extra: ``pip install hydrotheory[envs]``).

* :func:`parallel_env` / :class:`~hydrotheory.sim.envs.pettingzoo_env.PursuitEvasionEnv`:
  a PettingZoo ``ParallelEnv`` with agents ``pursuer`` and ``evader``.
* :class:`~hydrotheory.sim.envs.gymnasium_env.MicroswimmerEnv`: a Gymnasium
  single-agent view with a frozen opponent, registered as
  ``hydrotheory/Pursuit-v0`` and ``hydrotheory/Evasion-v0``.

Both step the game with the package's compiled kernels
(:mod:`hydrotheory.sim.envs.swimmers`); ``render_mode="rgb_array"`` draws frames of the
swimmers over their flow (:mod:`hydrotheory.sim.envs.render`, matplotlib imported only then).  Nothing in the core imports this
package; PettingZoo and Gymnasium are imported only when an environment is
asked for.
"""
from __future__ import annotations

__all__ = ["parallel_env", "PursuitEvasionEnv", "MicroswimmerEnv", "register_gymnasium"]


def __getattr__(name):
    if name in ("parallel_env", "PursuitEvasionEnv"):
        from hydrotheory.sim.envs import pettingzoo_env
        return getattr(pettingzoo_env, name)
    if name == "MicroswimmerEnv":
        from hydrotheory.sim.envs.gymnasium_env import MicroswimmerEnv
        return MicroswimmerEnv
    raise AttributeError(f"module 'hydrotheory.sim.envs' has no attribute {name!r}")


def register_gymnasium() -> None:
    """Register ``hydrotheory/Pursuit-v0`` and ``hydrotheory/Evasion-v0`` with Gymnasium (idempotent)."""
    import gymnasium as gym

    for env_id, role in (("hydrotheory/Pursuit-v0", "pursuer"), ("hydrotheory/Evasion-v0", "evader")):
        if env_id not in gym.registry:
            gym.register(env_id, entry_point="hydrotheory.sim.envs.gymnasium_env:MicroswimmerEnv",
                         kwargs={"role": role}, nondeterministic=False)


try:  # make gymnasium.make("hydrotheory/Pursuit-v0") work after ``import hydrotheory.sim.envs``
    register_gymnasium()
except ImportError:
    pass
