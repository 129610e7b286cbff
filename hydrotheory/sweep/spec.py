"""Sweep specifications: a TOML grid over any parameter, expanded into keyed tasks.

A spec (see ``hydrotheory/studies/*.toml``) reads::

    name = "rotational-noise"
    root_seed = 2022
    replicates = 4                      # independent seeds per grid point
    tasks = ["pure_pursuit_phase", "learned_pursuer_phase1"]

    [base]                              # Params sections shared by every task
    game = { Tmax_over_T0 = 50.0 }

    [grid]                              # independent axes: every combination runs
    "game.D_r" = [0.0, 0.01, 0.1]

    [[linked]]                          # parameters varied together along one axis
    "pursuer.v"     = [0.10, 0.15, 0.20]
    "pursuer.varpi" = [3.00, 4.50, 6.00]

    [args.pure_pursuit_phase]           # keyword arguments of one task
    episodes = 1000

Tasks are the Cartesian product tasks x axes x replicates.  A task's **key**
is its name, replicate and a hash of everything that defines it (task, its
arguments, the full parameter set, the replicate), so equal work has equal
keys whatever the spec it came from.  Its **seed** derives from
``(root_seed, key)`` through ``numpy.random.SeedSequence``: results do not
depend on worker count or execution order.  Every grid point is validated
through :class:`hydrotheory.core.params.Params` when the spec is expanded, before
anything is written.
"""
from __future__ import annotations

import hashlib
import itertools
import json
import tomllib
from dataclasses import dataclass
from pathlib import Path

from hydrotheory.core.errors import HydrotheoryError, ParameterError
from hydrotheory.core.io import read_text
from hydrotheory.core.params import Params
from hydrotheory.core.seeding import keyed_seed
from hydrotheory.sweep.tasks import TASKS, check_task_args

__all__ = ["SweepSpec", "Task", "load_spec", "parse_spec", "expand", "task_seed", "STUDIES_DIR"]

STUDIES_DIR = Path(__file__).resolve().parents[1] / "studies"
_TOP_KEYS = {"name", "root_seed", "replicates", "tasks", "base", "grid", "linked", "args", "description"}


@dataclass(frozen=True)
class SweepSpec:
    name: str
    root_seed: int
    replicates: int
    tasks: tuple[str, ...]
    base: Params
    axes: tuple[tuple[tuple[str, tuple], ...], ...]   # per axis: ((param, values), ...)
    args: dict                                       # task -> full keyword arguments
    source: str = ""                                 # the TOML text, kept with the results

    @property
    def varied(self) -> tuple[str, ...]:
        return tuple(name for axis in self.axes for name, _ in axis)


@dataclass(frozen=True)
class Task:
    key: str
    task: str
    replicate: int
    seed: int
    params: Params
    args: dict
    point: dict          # the varied parameters of this task, by dotted name


def load_spec(path) -> SweepSpec:
    """Read a spec file; a bare name (``"noise_small"``) means a packaged study."""
    path = Path(path)
    if not path.exists() and path.suffix == "" and (STUDIES_DIR / f"{path.name}.toml").exists():
        path = STUDIES_DIR / f"{path.name}.toml"
    if not path.exists():
        names = ", ".join(sorted(p.stem for p in STUDIES_DIR.glob("*.toml")))
        raise HydrotheoryError(f"sweep spec {str(path)!r} does not exist (packaged studies: {names})")
    return parse_spec(read_text(path, "sweep spec"), origin=str(path))


def parse_spec(text: str, origin: str = "<spec>") -> SweepSpec:
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise HydrotheoryError(f"{origin}: not valid TOML: {exc}") from None
    bad = sorted(set(data) - _TOP_KEYS)
    if bad:
        raise HydrotheoryError(f"{origin}: unknown key {bad[0]!r}; allowed: {', '.join(sorted(_TOP_KEYS))}")
    name = data.get("name", Path(origin).stem)
    if not isinstance(name, str) or not name:
        raise HydrotheoryError(f"{origin}: name must be a non-empty string")
    root_seed = _integer(data.get("root_seed", 0), "root_seed", 0, 2**63 - 1, origin)
    replicates = _integer(data.get("replicates", 1), "replicates", 1, 10_000, origin)
    tasks = data.get("tasks", ["pure_pursuit_phase"])
    tasks = [tasks] if isinstance(tasks, str) else tasks
    if (not isinstance(tasks, list) or not tasks or not all(isinstance(t, str) for t in tasks)
            or len(set(tasks)) != len(tasks)):
        raise HydrotheoryError(f"{origin}: tasks must be a non-empty list of distinct task names, got {tasks!r}")
    for t in tasks:
        if t not in TASKS:
            raise HydrotheoryError(f"{origin}: unknown task {t!r}; allowed: {', '.join(sorted(TASKS))}")
    base = data.get("base", {})
    try:
        base = Params.from_dict(base)
    except ParameterError as exc:
        raise ParameterError(f"{origin}: [base]: {exc}") from None
    axes = _axes(data.get("grid", {}), data.get("linked", []), origin)
    args = _task_args(data.get("args", {}), tasks, origin)
    spec = SweepSpec(name, root_seed, replicates, tuple(tasks), base, axes, args, text)
    expand(spec, origin)   # validates every grid point now
    return spec


def _integer(value, field, lo, hi, origin):
    if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
        raise HydrotheoryError(f"{origin}: {field} must be an integer in [{lo}, {hi}], got {value!r}")
    return value


def _param_name(name, origin):
    section, dot, field = name.partition(".")
    defaults = Params().to_full_dict()
    if not dot or section not in defaults or field not in defaults[section]:
        raise HydrotheoryError(f"{origin}: grid key {name!r} is not a parameter SECTION.FIELD "
                               f"(sections: {', '.join(defaults)})")
    return name


def _values(name, values, origin, distinct=True):
    """The values of one key; a [[linked]] key may repeat values (``distinct=False``): its points are
    the tuples across the keys of the table, checked distinct by :func:`_axes`."""
    if not isinstance(values, list) or not values:
        raise HydrotheoryError(f"{origin}: grid values of {name!r} must be a non-empty list")
    if distinct and len(set(map(repr, values))) != len(values):
        raise HydrotheoryError(f"{origin}: grid values of {name!r} repeat")
    return tuple(values)


def _axes(grid, linked, origin):
    if not isinstance(grid, dict) or not isinstance(linked, list):
        raise HydrotheoryError(f"{origin}: [grid] must be a table and [[linked]] an array of tables")
    axes = [((_param_name(k, origin), _values(k, v, origin)),) for k, v in grid.items()]
    for group in linked:
        if not isinstance(group, dict) or not group:
            raise HydrotheoryError(f"{origin}: each [[linked]] entry must be a non-empty table")
        axis = tuple((_param_name(k, origin), _values(k, v, origin, distinct=False)) for k, v in group.items())
        if len({len(v) for _, v in axis}) != 1:
            raise HydrotheoryError(f"{origin}: the lists of one [[linked]] table must have equal lengths "
                                   f"({', '.join(f'{k}: {len(v)}' for k, v in axis)})")
        points = [repr(p) for p in zip(*(v for _, v in axis))]
        if len(set(points)) != len(points):
            raise HydrotheoryError(f"{origin}: the points of a [[linked]] table repeat "
                                   f"({', '.join(k for k, _ in axis)})")
        axes.append(axis)
    names = [name for axis in axes for name, _ in axis]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise HydrotheoryError(f"{origin}: parameter {dup[0]!r} is varied on more than one axis")
    return tuple(axes)


def _task_args(args, tasks, origin):
    if not isinstance(args, dict):
        raise HydrotheoryError(f"{origin}: [args] must be a table of tables, one per task")
    stray = sorted(set(args) - set(tasks))
    if stray:
        raise HydrotheoryError(f"{origin}: [args.{stray[0]}] given but {stray[0]!r} is not in tasks")
    return {t: check_task_args(t, args.get(t, {}), f"{origin}: [args.{t}]") for t in tasks}


def _canonical(obj):
    """Numbers as floats so that 0 and 0.0 hash alike; bools stay bools."""
    if isinstance(obj, dict):
        return {k: _canonical(v) for k, v in obj.items()}
    if isinstance(obj, bool) or not isinstance(obj, (int, float)):
        return obj
    return float(obj)


def task_key(task: str, args: dict, params: Params, replicate: int) -> str:
    blob = json.dumps(_canonical({"task": task, "args": args, "params": params.to_dict(),
                                  "replicate": replicate}), sort_keys=True)
    return f"{task}-r{replicate:03d}-{hashlib.sha256(blob.encode()).hexdigest()[:16]}"


def task_seed(root_seed: int, key: str) -> int:
    """Seed of a task from (root seed, key): SeedSequence over both, 63 bits."""
    return keyed_seed(root_seed, key.encode())


def _point_params(base: Params, point: dict, origin: str) -> Params:
    data = base.to_full_dict()
    for name, value in point.items():
        section, _, field = name.partition(".")
        data[section][field] = value
    try:
        return Params.from_dict(data)
    except ParameterError as exc:
        shown = ", ".join(f"{k}={v!r}" for k, v in point.items())
        raise ParameterError(f"{origin}: grid point ({shown}): {exc}") from None


def expand(spec: SweepSpec, origin: str = "<spec>") -> list[Task]:
    """All tasks of a spec, in a fixed order (task, grid point, replicate)."""
    points = [{}]
    for axis in spec.axes:
        n = len(axis[0][1])
        points = [{**p, **{name: vals[i] for name, vals in axis}} for p in points for i in range(n)]
    grid = [(point, _point_params(spec.base, point, origin)) for point in points]
    out = []
    for task, (point, params), rep in itertools.product(spec.tasks, grid, range(spec.replicates)):
        key = task_key(task, spec.args[task], params, rep)
        out.append(Task(key, task, rep, task_seed(spec.root_seed, key), params, spec.args[task], point))
    return out
