"""Parameters of the pursuit-evasion game as frozen, validated dataclasses.

Defaults are the paper's values (Sec. III.B): evader v_e = 0.1, varpi_e = 3;
pursuer v_p = 0.15, varpi_p = 4.5 (same curvature radius v/varpi); dipoles
D_p = D_e = 0.03 (pushers; D < 0 pullers and D = 0 no hydrodynamics are
allowed); R0 = 1, Rc = 0.05 R0, T0 = R0/v_e, Tmax = 50 T0, tau = 0.01 T0;
memory mu = 0.3 (Table I).

Times are stored in units of T0 = R0/v_e and the capture radius in units of
R0, exactly as the paper states them, so that derived quantities (``tau``,
``Tmax``, ``Rc``) follow when R0 or v_e change.

Every value is checked on construction; a bad one raises
:class:`ParameterError` naming the field and its allowed range.  Parameters
round-trip through TOML (``to_toml`` / ``from_toml``) and accept command-line
overrides ``section.field=value`` (``with_overrides``).

The ``[arena]`` section (a no-slip circular arena, :class:`ArenaParams`) is *optional*: it is
written (``to_dict``, ``to_toml``, ``digest``) only when an arena is set, so every file, digest
and cache key of a game without one is what it was before the arena existed.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import tomllib
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

import numpy as np

from hydrotheory.core.errors import ParameterError
import tomli_w

__all__ = [
    "ParameterError",
    "SwimmerParams",
    "GameParams",
    "FeatureParams",
    "FEATURE_SETS",
    "LearnerParams",
    "ArenaParams",
    "Params",
]


#: Bounds of the dimensional parameters.  Within them the farthest a swimmer gets in a game,
#: v_max Tmax <= 1e3 x 1e6 x R0 / 1e-6 = 1e15 R0, and the sharpest gradient, |D| / Rc^2, stay far from
#: overflow, so a game that passes validation never turns into inf or NaN.
MAX_SPEED, MIN_SPEED = 1e3, 1e-6
MAX_TURNING_RATE = 1e4
MIN_LENGTH, MAX_LENGTH = 1e-6, 1e6
MAX_TMAX_OVER_T0 = 1e6
MAX_DIFFUSION = 1e6
MAX_TEAM = 64
WALLS = ("none", "plane")
#: Flow models a swimmer can stir with (``pursuer.flow``, ``evader.flow``): the paper's force
#: dipole and the source dipole of a squirmer (:mod:`hydrotheory.physics.flows` gives each its kind).
FLOW_MODEL_NAMES = ("dipole", "source_dipole")
#: The flow models whose images each boundary has (the others are refused there).
FLOWS_WITH_IMAGES = {"plane": ("dipole", "source_dipole"), "arena": ("dipole",)}


def _check(name: str, value, lo=None, hi=None, lo_open=False, hi_open=False, integer=False):
    """Refuse ``value`` unless it is a finite number in the stated range."""
    kind = "an integer" if integer else "a finite number"
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ParameterError(f"{name} must be {kind}, got {value!r}")
    if integer and int(value) != value:
        raise ParameterError(f"{name} must be {kind}, got {value!r}")
    if not math.isfinite(float(value)):
        raise ParameterError(f"{name} must be {kind}, got {value!r}")
    lo_ok = lo is None or (value > lo if lo_open else value >= lo)
    hi_ok = hi is None or (value < hi if hi_open else value <= hi)
    if not (lo_ok and hi_ok):
        left = "(" if lo_open else "["
        right = ")" if hi_open else "]"
        lo_s = "-inf" if lo is None else f"{lo:g}"
        hi_s = "inf" if hi is None else f"{hi:g}"
        raise ParameterError(f"{name} = {value!r} is out of range; allowed {left}{lo_s}, {hi_s}{right}")


@dataclass(frozen=True)
class SwimmerParams:
    """One microswimmer (Eqs. 1-2): speed ``v``, turning rate ``varpi``, dipole ``D``, shape ``B``,
    flow model ``flow``.

    ``D > 0`` is a pusher, ``D < 0`` a puller, ``D = 0`` switches its flow off.  ``B`` in [-1, 1]
    is Jeffery's shape factor of an elongated swimmer, rotated by the strain rate as well as by
    the vorticity (:mod:`hydrotheory.physics.dynamics`); ``B = 0`` is the paper's disc-like swimmer.
    ``flow`` is one of :data:`FLOW_MODEL_NAMES`: the paper's force dipole of strength ``D``
    (Eq. A5), or ``source_dipole``, whose strength is then ``D`` too (u = D/r^2 [2 (n.x) x/r^2 - n]).
    """

    v: float = 0.1
    varpi: float = 3.0
    D: float = 0.03
    B: float = 0.0
    flow: str = "dipole"

    def validate(self, section: str) -> None:
        # bounds keep every intermediate of a game finite (no overflow to inf or NaN)
        _check(f"{section}.v", self.v, lo=0.0, hi=MAX_SPEED)
        if 0.0 < self.v < MIN_SPEED:   # an evader this slow makes T0 = R0 / v_e overflow
            raise ParameterError(f"{section}.v = {self.v!r} is out of range; allowed 0 or "
                                 f"[{MIN_SPEED:g}, {MAX_SPEED:g}]")
        _check(f"{section}.varpi", self.varpi, lo=0.0, hi=MAX_TURNING_RATE)
        _check(f"{section}.D", self.D, lo=-10.0, hi=10.0)
        _check(f"{section}.B", self.B, lo=-1.0, hi=1.0)
        if self.flow not in FLOW_MODEL_NAMES:
            raise ParameterError(f"{section}.flow must be one of {', '.join(FLOW_MODEL_NAMES)}, got {self.flow!r}")


@dataclass(frozen=True)
class GameParams:
    """Geometry, clock and integrator of one game (Sec. III.B).

    Attributes
    ----------
    R0 : initial separation.
    Rc_over_R0 : capture radius in units of R0 (capture when R <= Rc).
    Tmax_over_T0 : episode cap in units of T0 = R0 / v_e.
    tau_over_T0 : decision time in units of T0.
    substeps : RK4 substeps per decision time (the minimum when ``adaptive``).
    adaptive : refine the substeps near contact, where the dipole fields vary
        on the time scale R^2/|D| (see ``dynamics.substeps_for``).
    D_r : rotational diffusion coefficient of both headings (Euler-Maruyama).
    n_pursuers, n_evaders : team sizes (1 and 1: the paper's game); every swimmer is carried by
        and senses the summed flows of all the others (:mod:`hydrotheory.sim.step`).
    wall : ``"none"`` (the paper's unbounded plane) or ``"plane"``, a no-slip wall y = 0 with the
        fluid in y > 0 (:mod:`hydrotheory.symbolic.wall`).
    """

    R0: float = 1.0
    Rc_over_R0: float = 0.05
    Tmax_over_T0: float = 50.0
    tau_over_T0: float = 0.01
    substeps: int = 4
    adaptive: bool = True
    D_r: float = 0.0
    n_pursuers: int = 1
    n_evaders: int = 1
    wall: str = "none"

    def validate(self, section: str = "game") -> None:
        _check(f"{section}.n_pursuers", self.n_pursuers, lo=1, hi=MAX_TEAM, integer=True)
        _check(f"{section}.n_evaders", self.n_evaders, lo=1, hi=MAX_TEAM, integer=True)
        if self.wall not in WALLS:
            raise ParameterError(f"{section}.wall must be one of {', '.join(WALLS)}, got {self.wall!r}")
        _check(f"{section}.R0", self.R0, lo=MIN_LENGTH, hi=MAX_LENGTH)
        _check(f"{section}.Rc_over_R0", self.Rc_over_R0, lo=MIN_LENGTH, hi=1.0, hi_open=True)
        _check(f"{section}.Tmax_over_T0", self.Tmax_over_T0, lo=0.0, hi=MAX_TMAX_OVER_T0, lo_open=True)
        _check(f"{section}.tau_over_T0", self.tau_over_T0, lo=0.0, hi=self.Tmax_over_T0,
               lo_open=True, hi_open=True)
        _check(f"{section}.substeps", self.substeps, lo=1, hi=10_000, integer=True)
        if not isinstance(self.adaptive, bool):
            raise ParameterError(f"{section}.adaptive must be true or false, got {self.adaptive!r}")
        _check(f"{section}.D_r", self.D_r, lo=0.0, hi=MAX_DIFFUSION)
        n = self.Tmax_over_T0 / self.tau_over_T0
        if n > 10_000_000:
            raise ParameterError(
                f"{section}.Tmax_over_T0 / {section}.tau_over_T0 = {n:g} decisions per episode; "
                "allowed at most 1e7")


#: The feature sets a learner may read, by the Table I numbers of the features kept (F_1..F_13:
#: F1 Rhat, F2-F3 sin/cos gamma, F4-F5 sin/cos 2 gamma, F6 omega, F7-F12 their memories, F13 = 1).
#: Appendix B's ablations: without memory (F7-F12 dropped) mirroring and tailgating survive;
#: without the strain harmonics (F4-F5 and their memories F10-F11) they are lost.  A dropped
#: feature keeps its column, always zero for the learner (its scale is 0), so the arrays of these
#: sets keep the 13 columns of Table I.  ``extended``: Table I plus the 18 features Appendix B adds
#: in its robustness tests (higher harmonics of gamma, products of the percepts, |omega|,
#: Rhat^2, log Rhat), F14-F31, defined and numbered in
#: :data:`hydrotheory.physics.sensing.EXTENDED_FEATURES`; its arrays are 31 wide.
FEATURE_SETS = {
    "table1": tuple(range(1, 14)),
    "no_memory": (1, 2, 3, 4, 5, 6, 13),
    "no_strain_harmonics": (1, 2, 3, 6, 7, 8, 9, 12, 13),
    "extended": tuple(range(1, 32)),
}


@dataclass(frozen=True)
class FeatureParams:
    """What the learners sense: the memory of the features of Table I, F_i <- (1 - mu) F_i + mu F_{i-6},
    and the feature ``set`` (:data:`FEATURE_SETS`)."""

    mu: float = 0.3
    set: str = "table1"

    def validate(self, section: str = "features") -> None:
        _check(f"{section}.mu", self.mu, lo=0.0, hi=1.0)
        if self.set not in FEATURE_SETS:
            raise ParameterError(f"{section}.set must be one of {', '.join(FEATURE_SETS)}, got {self.set!r}")


@dataclass(frozen=True)
class LearnerParams:
    """Hyperparameters of the natural actor-critic (:mod:`hydrotheory.learning.nac`, :mod:`hydrotheory.learning.training`).

    The paper does not print its hyperparameters (they are in its
    supplementary material, not available to us); these defaults were chosen by
    short phase-1 experiments (pursuer against the uniform-random evader) so
    that the learned pursuer reaches the paper's <T>/Tmax ~ 0.19-0.22 within
    the 5000 episodes of a phase.  ``benchmarks/training.py --tune`` re-checks
    them one parameter at a time (3000 episodes, 3 seeds); its measured log is
    in that module's docstring: the defaults sit on a plateau (every single
    change within the seed-to-seed spread, 0.14-0.21, except ridge = 0, which
    fails at 0.79).  ``xi_bound`` was chosen afterwards from paper-sized runs
    (same docstring); with it the paper-sized run gives 0.165-0.173 in phase 1.

    Attributes
    ----------
    alpha_critic : float
        Step of the linear critic v (TD(lambda)); stable for
        alpha_critic |X|^2 / (1 - gamma lam) below about one.
    alpha_advantage : float
        Step of the compatible advantage weights w (Bhatnagar et
        al. 2009, algorithm 4).
    alpha_actor : float
        Step of the actor xi along w (the natural gradient).  Larger
        steps make the softmax deterministic before the advantage estimate is
        reliable and lock in poor policies (circling).
    lam : float
        Eligibility-trace decay lambda of both traces (critic and advantage).
    ridge : float
        Tikhonov damping eps of the Fisher matrix in the advantage fit
        (w solves (F + eps I) w = grad J instead of F w = grad J).  Rhat and
        its memory, omega and its memory are nearly collinear and Rhat is
        nearly constant far from contact, so F has near-null directions in
        which undamped w random-walks and the actor drifts into circling.
    gamma : float
        Discount per decision.  Must be < 1: Tmax is a truncation (the
        observation has no clock), so with gamma = 1 an evader that is never
        caught has an unbounded value.  0.99 is a horizon of 100 decisions = T0.
    scale_Rhat : float
        Scale c applied to F1 = Rhat and its memory F7 inside the
        learner (Rhat = |D|/R^2 reaches 12 at contact).
    scale_omega : float
        Scale c applied to F6 = omega and its memory F12 (omega
        reaches +-24 at contact).  Powers of two make the fold of the scales
        into the saved raw-feature weights exact in both directions.
    xi_bound : float
        Half-width B of the box |xi[b, j]| <= B (scaled features) onto
        which every actor step is projected: the projection Gamma of
        Bhatnagar et al.'s algorithm 4.  It keeps the softmax stochastic; without
        it (B = 0, off) policies turn deterministic within a phase and a pursuer
        trapped by a twirling evader never captures again (see
        :mod:`hydrotheory.learning.nac`).  B = 4 was chosen from paper-sized runs with
        B = 0, 2, 3, 4 (seed 0; log in benchmarks/training.py): B = 2 never
        traps but misses the phase-1 target (0.21-0.27), B = 4 keeps phase 1 at
        0.165-0.173 and the pursuer recovers in phase 3 in 2 of 3 runs.
    """

    alpha_critic: float = 0.01
    alpha_advantage: float = 0.01
    alpha_actor: float = 1e-4
    lam: float = 0.95
    gamma: float = 0.99
    ridge: float = 0.01
    scale_Rhat: float = 0.125
    scale_omega: float = 0.0625
    xi_bound: float = 4.0

    def validate(self, section: str = "learner") -> None:
        _check(f"{section}.alpha_critic", self.alpha_critic, lo=0.0, hi=1.0)
        _check(f"{section}.alpha_advantage", self.alpha_advantage, lo=0.0, hi=1.0)
        _check(f"{section}.alpha_actor", self.alpha_actor, lo=0.0, hi=1.0)
        _check(f"{section}.lam", self.lam, lo=0.0, hi=1.0)
        _check(f"{section}.gamma", self.gamma, lo=0.0, hi=1.0, hi_open=True)
        _check(f"{section}.ridge", self.ridge, lo=0.0, hi=1e3)
        _check(f"{section}.scale_Rhat", self.scale_Rhat, lo=0.0, hi=1e6, lo_open=True)
        _check(f"{section}.scale_omega", self.scale_omega, lo=0.0, hi=1e6, lo_open=True)
        _check(f"{section}.xi_bound", self.xi_bound, lo=0.0, hi=1e6)


@dataclass(frozen=True)
class ArenaParams:
    """A no-slip circular arena of radius ``radius`` (a length, in the units of ``game.R0``) centred
    at the origin, the fluid inside (:mod:`hydrotheory.symbolic.arena`): the paper's preliminary
    results in a circular arena (Sec. V).  ``radius = 0`` (the default) is no arena, the
    paper's unbounded plane.

    The random start (pursuer at the centre, evader at R0; :func:`hydrotheory.sim.game.team_start`)
    lies inside the arena, with the hard-wall margin Rc/2 of :mod:`hydrotheory.sim.step`, when
    ``radius > R0 + Rc/2`` (``1.5 R0 + Rc/2`` with several pursuers, whose circle of radius R0/2
    carries the evaders out to 1.5 R0); smaller arenas are refused, with ``--init`` too.
    """

    radius: float = 0.0

    def validate(self, section: str = "arena") -> None:
        if self.radius != 0:
            _check(f"{section}.radius", self.radius, lo=MIN_LENGTH, hi=MAX_LENGTH)

    @property
    def enabled(self) -> bool:
        return self.radius > 0


_SECTIONS = ("pursuer", "evader", "game", "features", "learner", "arena")
#: Sections left out of ``to_dict`` while they hold their defaults (module docstring).
_OPTIONAL = ("arena",)


@dataclass(frozen=True)
class Params:
    """All parameters; ``Params()`` is the paper's setting."""

    pursuer: SwimmerParams = field(default_factory=lambda: SwimmerParams(v=0.15, varpi=4.5, D=0.03))
    evader: SwimmerParams = field(default_factory=SwimmerParams)
    game: GameParams = field(default_factory=GameParams)
    features: FeatureParams = field(default_factory=FeatureParams)
    learner: LearnerParams = field(default_factory=LearnerParams)
    arena: ArenaParams = field(default_factory=ArenaParams)

    def __post_init__(self):
        for name in _SECTIONS:
            getattr(self, name).validate(name)
        self._validate_arena()
        self._validate_team_start()
        self._validate_images()

    def _validate_images(self) -> None:
        """A wall or the arena needs the images of every swimmer's flow model."""
        boundary = "arena" if self.arena.radius != 0 else self.game.wall
        for name in ("pursuer", "evader"):
            flow = getattr(self, name).flow
            if boundary != "none" and flow not in FLOWS_WITH_IMAGES[boundary]:
                raise ParameterError(f"{name}.flow = {flow} has no images for the {boundary}; allowed there: "
                                     f"{', '.join(FLOWS_WITH_IMAGES[boundary])}")

    def _validate_team_start(self) -> None:
        """The random start's pursuers (a circle of radius R0/2, :func:`hydrotheory.sim.game.team_start`)
        stand R0 sin(pi / n_pursuers) apart: at least Rc, the hard core between teammates."""
        n = self.game.n_pursuers
        if n > 1 and self.game.R0 * math.sin(math.pi / n) < self.Rc:
            raise ParameterError(f"game.Rc_over_R0 = {self.game.Rc_over_R0!r} with game.n_pursuers = {n}: the random "
                                 f"start's pursuers stand R0 sin(pi/{n}) = {self.game.R0 * math.sin(math.pi / n):g} "
                                 f"apart, closer than Rc = {self.Rc:g}; allowed Rc_over_R0 <= {math.sin(math.pi / n):g}")

    def _validate_arena(self) -> None:
        """An arena holds the capture disc and the random start, and is the game's only boundary."""
        a = self.arena.radius
        if a == 0:
            return
        if self.game.wall != "none":
            raise ParameterError(f"arena.radius = {a!r} with game.wall = {self.game.wall}: a game has one "
                                 "boundary; set game.wall = none for the arena")
        if a <= self.Rc:
            raise ParameterError(f"arena.radius = {a!r} is out of range; allowed 0 (no arena) or more than "
                                 f"the capture radius Rc = {self.Rc:g}")
        reach = (1.5 if self.game.n_pursuers > 1 else 1.0) * self.game.R0 + 0.5 * self.Rc
        if a <= reach:
            raise ParameterError(f"arena.radius = {a!r} is out of range; allowed 0 (no arena) or more than "
                                 f"{reach:g}, so that the random start (evaders up to "
                                 f"{'1.5 ' if self.game.n_pursuers > 1 else ''}R0 from the centre) lies "
                                 "Rc/2 inside the arena")

    # -- derived quantities -------------------------------------------------
    @property
    def T0(self) -> float:
        """T0 = R0 / v_e (Sec. III.B); for a motionless evader T0 = R0."""
        return self.game.R0 / self.evader.v if self.evader.v > 0 else self.game.R0

    @property
    def tau(self) -> float:
        return self.game.tau_over_T0 * self.T0

    @property
    def Tmax(self) -> float:
        return self.game.Tmax_over_T0 * self.T0

    @property
    def Rc(self) -> float:
        return self.game.Rc_over_R0 * self.game.R0

    @property
    def max_decisions(self) -> int:
        """Decisions in a game that reaches Tmax (5000 for the paper)."""
        return int(round(self.game.Tmax_over_T0 / self.game.tau_over_T0))

    # -- (de)serialisation --------------------------------------------------
    def to_dict(self) -> dict:
        """Nested dicts of every section; optional sections only when they differ from their defaults."""
        data = dataclasses.asdict(self)
        for name in ("pursuer", "evader"):          # the paper's flow is left out, so that digests
            if data[name]["flow"] == "dipole":      # made before swimmers had a flow model hold
                del data[name]["flow"]
        for name in _OPTIONAL:
            section = getattr(self, name)
            if section == type(section)():
                del data[name]
        return data

    def to_full_dict(self) -> dict:
        """Every section, the optional ones included: for code that sets values by SECTION.FIELD."""
        return dataclasses.asdict(self)

    @classmethod
    def from_dict(cls, data: dict) -> "Params":
        """Build from nested dicts; unknown sections or keys are refused."""
        if not isinstance(data, dict):
            raise ParameterError("parameters must be a table of sections")
        unknown = set(data) - set(_SECTIONS)
        if unknown:
            raise ParameterError(
                f"unknown section {sorted(unknown)[0]!r}; allowed sections: {', '.join(_SECTIONS)}")
        default = cls()
        parts = {}
        for name in _SECTIONS:
            sub = data.get(name, {})
            base = getattr(default, name)
            if not isinstance(sub, dict):
                raise ParameterError(f"section {name!r} must be a table")
            allowed = {f.name for f in fields(base)}
            bad = set(sub) - allowed
            if bad:
                raise ParameterError(
                    f"unknown key {name}.{sorted(bad)[0]}; allowed keys: {', '.join(sorted(allowed))}")
            parts[name] = replace(base, **{k: _as_field_type(getattr(base, k), v) for k, v in sub.items()})
        return cls(**parts)

    def to_toml(self) -> str:

        return tomli_w.dumps(self.to_dict())

    @classmethod
    def from_toml(cls, path: str | Path) -> "Params":
        path = Path(path)
        try:
            data = tomllib.loads(path.read_text())
        except FileNotFoundError:
            raise ParameterError(f"config file {str(path)!r} does not exist") from None
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
            raise ParameterError(f"config file {str(path)!r} is not valid TOML: {exc}") from None
        return cls.from_dict(data)

    def with_overrides(self, assignments: list[str]) -> "Params":
        """Apply ``section.field=value`` strings (values parsed as TOML scalars)."""
        data = self.to_full_dict()
        for item in assignments:
            key, sep, raw = item.partition("=")
            section, dot, name = key.strip().partition(".")
            if not sep or not dot or not name:
                raise ParameterError(f"--set expects section.field=value, got {item!r}")
            if section not in data:
                raise ParameterError(
                    f"unknown section {section!r} in --set {item!r}; allowed sections: {', '.join(_SECTIONS)}")
            if name not in data[section]:
                raise ParameterError(
                    f"unknown key {section}.{name}; allowed keys: {', '.join(sorted(data[section]))}")
            data[section][name] = _parse_scalar(raw.strip(), f"{section}.{name}")
        return Params.from_dict(data)

    def digest(self) -> str:
        """Stable hash of the parameter values (for manifests and caches)."""
        blob = json.dumps(self.to_dict(), sort_keys=True).encode()
        return hashlib.sha256(blob).hexdigest()[:16]


def _as_field_type(default, value):
    """An integer given for a float field becomes that float (TOML and --set write 4 for 4.0), and
    an integral float for an integer field that integer (4.0 for 4), so equal parameters have
    equal digests; anything else is left for validation to judge."""
    if isinstance(default, float) and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    if (isinstance(default, int) and not isinstance(default, bool) and isinstance(value, float)
            and math.isfinite(value) and value.is_integer()):
        return int(value)
    return value


def _parse_scalar(raw: str, name: str):
    low = raw.lower()
    if low in ("true", "false"):
        return low == "true"
    if low in ("nan", "+nan", "-nan", "inf", "+inf", "-inf"):
        return float(low)
    try:
        return tomllib.loads(f"x = {raw}")["x"]
    except tomllib.TOMLDecodeError:
        if raw.isidentifier():          # a bare word for a string field, e.g. game.wall=plane
            return raw
        raise ParameterError(f"{name}: cannot parse value {raw!r} as a number or boolean") from None
