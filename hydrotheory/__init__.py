"""hydrotheory: reproduction toolkit for Borra, Biferale, Cencini & Celani,
"Reinforcement learning for pursuit and evasion of microswimmers at low
Reynolds number", Phys. Rev. Fluids 7, 023103 (2022)."""

__version__ = "0.1.0"
