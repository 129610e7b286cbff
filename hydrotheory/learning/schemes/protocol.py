"""The one interface every learning scheme offers: options, training of resumable runs, what a run
folder records.

The shape is OpenSpiel's: ``pyspiel.load_game(name)`` and the meta-solvers and oracles of
``python/algorithms/psro_v2`` are looked up by name in one dict, and their callers never ask which
one they hold.  A scheme here is a frozen record of a few functions (:class:`Scheme`), listed by
name in :data:`hydrotheory.learning.schemes.SCHEMES`; ``hydrotheory train``, the equal-budget
comparison and the pipeline go through it, so adding a scheme is one module and a registry entry.

Every scheme writes the same run folder shape (:mod:`hydrotheory.learning.runs`): ``run<r>/`` with a
``manifest.json`` that names the scheme (``"scheme"``), a sealed ``checkpoint.npz``
(:func:`hydrotheory.learning.runs.seal_checkpoint`) as the commit point, and resume that continues a
killed run to the same files.  Which scheme wrote a folder is read from its manifest, never guessed.
"""
from __future__ import annotations

import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from hydrotheory.core.params import Params

__all__ = ["Scheme", "Job", "Stored", "Budget"]


def _stderr(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


@dataclass(frozen=True)
class Job:
    """Runs 0 .. ``plan["runs"] - 1`` of one scheme, into ``out/run<r>``.

    Attributes
    ----------
    params : Params
        The game's parameters.
    out : Path
        Folder of the run directories.
    plan : dict
        ``runs``, ``seed``, ``phases``, ``episodes_per_phase``, ``checkpoint_every``,
        ``trajectory_every``, ``trajectory_last`` (a scheme reads those it uses).
    options : object
        The scheme's own options record (what :attr:`Scheme.options` returns).
    resume : bool
        Continue the runs in ``out`` from their checkpoints.
    workers : int or None
        Processes, for a scheme whose runs go in parallel.
    progress : bool
        Progress bars.
    say, note : callable
        One line of results (stdout) and one line of repairs or warnings (stderr).
    stop : threading.Event or None
        Set: stop as Ctrl-C does, every run resumable.
    """

    params: Params
    out: Path
    plan: dict
    options: object = None
    resume: bool = False
    workers: int | None = None
    progress: bool = True
    say: Callable[[str], None] = print
    note: Callable[[str], None] = _stderr
    stop: object = None


@dataclass(frozen=True)
class Stored:
    """What a run folder of a scheme records: its plan (the keys of :attr:`Job.plan` it keeps), its
    parameters, its option values by field (to fill in a ``--resume`` without them) and the identity
    of its options (:attr:`Scheme.identity`)."""

    plan: dict
    params: Params
    values: dict = field(default_factory=dict)
    identity: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Budget:
    """The budget of an equal-budget comparison, as a scheme reads it: ``chunks`` chunks (the
    paper's phases) of ``chunk_games`` games, snapshots at ``checkpoints`` equal steps of the run
    (step k after ``round(chunks * k / checkpoints)`` chunks, or as many of PSRO's iterations);
    PSRO's ``iterations`` of responses of ``response_games`` games and ``eval_episodes`` games per
    meta-game entry; ``resume_every``: at most so many games between checkpoints."""

    chunk_games: int
    chunks: int
    checkpoints: int
    iterations: int
    response_games: int
    eval_episodes: int
    resume_every: int


@dataclass(frozen=True)
class Scheme:
    """One learning scheme behind the common interface.

    Attributes
    ----------
    name : str
        Its name on the command line (``--scheme``) and in every manifest it writes.
    summary : str
        One line for ``--help``.
    flags : tuple of (str, str)
        ``(command-line option's dest, field)`` of its own options; given to another scheme, they
        are refused.
    options : callable
        ``options(values, params) -> record``: the options record from the field values given
        (missing ones take their defaults; on ``--resume`` the stored run's values fill in those
        not given); a bad value is refused naming its field.
    identity : callable
        ``identity(record) -> dict``: what differs between two runs of the scheme beyond plan and
        parameters, in the words of a refusal (``{"mmd": {"eta": ...}}``).
    train : callable
        ``train(job) -> list[Path]``: every run of the :class:`Job`, checkpointed and resumable.
    stored : callable
        ``stored(run_dir) -> Stored``: what a finished or killed run records.
    snapshots : callable
        ``snapshots(params, seed, budget, folder) -> [(games, pursuer, evader), ...]``: one run
        trained on the comparison's :class:`Budget` into ``folder`` (resumable), and its policies
        or mixtures at the budget's checkpoints.
    """

    name: str
    summary: str
    flags: tuple
    options: Callable
    identity: Callable
    train: Callable
    stored: Callable
    snapshots: Callable
