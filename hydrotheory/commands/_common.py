"""What several commands share at run time: the parameters of ``--config`` / ``--set``, and the
checks of output locations (with the light checks of :mod:`hydrotheory.commands.parsers.common`)."""
from __future__ import annotations

import tomllib

import numpy as np

from hydrotheory.commands.parsers.common import (MAX_EPISODES, MAX_SEED, MAX_WORKERS, add_param_options,
                                                 add_role_swap_option, check_int, check_seed, check_workers,
                                                 default_workers)
from hydrotheory.core.errors import ParameterError
from hydrotheory.core.io import check_output_dir, check_output_file, read_text
from hydrotheory.core.params import Params
from hydrotheory.sim.game import team_start

__all__ = ["add_param_options", "params_from_args", "default_workers", "check_int", "check_seed", "check_workers",
           "check_output_file", "check_output_dir", "add_role_swap_option", "MAX_EPISODES", "MAX_SEED",
           "MAX_WORKERS", "check_teams_fit"]


def params_from_args(args) -> Params:
    """The paper's parameters, or those of ``--config``, with the ``--set`` overrides applied; teams
    that no random start can seat (:func:`check_teams_fit`) are refused here, before any output."""
    params = _from_config(args.config) if args.config else Params()
    params = params.with_overrides(args.overrides) if args.overrides else params
    check_teams_fit(params)
    return params


def check_teams_fit(params: Params) -> None:
    """Refuse in one line teams whose random starts cannot keep every two swimmers Rc apart (too
    many swimmers for game.Rc_over_R0), by drawing one start as the games do, from a fixed stream:
    otherwise the refusal would come from the first game, after the progress bar and the outputs
    had started."""
    n_p, n_e = params.game.n_pursuers, params.game.n_evaders
    if n_p + n_e > 2:
        team_start(params, n_p, n_e, np.random.default_rng(0))


def _from_config(path) -> Params:
    text = read_text(path, "config file")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"config file {str(path)!r} is not valid TOML: {exc}") from None
    return Params.from_dict(data)
