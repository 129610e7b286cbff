"""Default hyperparameters of the MMD and PSRO training schemes.

Plain constants (no learner), so that ``hydrotheory train --help`` shows them without loading
the learners; :class:`hydrotheory.learning.mmd.MmdConfig` and
:class:`hydrotheory.learning.psro.PsroPlan` take their defaults from here.
"""

MMD_ETA = 1e-4              # actor step per decision: learner.alpha_actor's default
MMD_ALPHA = 0.1             # pull toward the magnet (a guess at the scale, not tuned)
MMD_MAGNET_RATE = 0.0       # the uniform magnet stays
PSRO_ITERATIONS = 15
PSRO_EPISODES = 1000
PSRO_EVAL_EPISODES = 200
