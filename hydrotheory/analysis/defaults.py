"""Names and default grids of the analyses that the command line shows in its help.

Plain constants (no compiled game), so that ``hydrotheory COMMAND --help`` need not load the
analyses; :mod:`hydrotheory.analysis.baseline` and :mod:`hydrotheory.analysis.tournament` use them.
"""

#: Persistencies N_p of the randomized pure-pursuit scan (Fig. 4).
DEFAULT_NP = (1, 5, 20, 50, 100, 200, 400, 800, 1600, 5000)
#: Games per N_p of the scan.
DEFAULT_EPISODES = 2000
ROLES = ("pursuer", "evader")
#: Baselines of a population; the last four only pursue.
BASELINES = ("random", "straight", "actions:+", "actions:-", "pure-pursuit:400", "cue", "mirroring", "tailgating")
