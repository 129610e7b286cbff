"""What several commands share at run time: the parameters of ``--config`` / ``--set``, and the
checks of output locations (with the light checks of :mod:`hydrotheory.commands.parsers.common`)."""
from __future__ import annotations

import tomllib

from hydrotheory.commands.parsers.common import (MAX_EPISODES, MAX_SEED, MAX_WORKERS, add_param_options,
                                                 add_role_swap_option, check_int, check_seed, check_workers,
                                                 default_workers)
from hydrotheory.core.errors import ParameterError
from hydrotheory.core.io import check_output_dir, check_output_file, read_text
from hydrotheory.core.params import Params

__all__ = ["add_param_options", "params_from_args", "default_workers", "check_int", "check_seed", "check_workers",
           "check_output_file", "check_output_dir", "add_role_swap_option", "MAX_EPISODES", "MAX_SEED",
           "MAX_WORKERS"]


def params_from_args(args) -> Params:
    """The paper's parameters, or those of ``--config``, with the ``--set`` overrides applied."""
    params = _from_config(args.config) if args.config else Params()
    return params.with_overrides(args.overrides) if args.overrides else params


def _from_config(path) -> Params:
    text = read_text(path, "config file")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ParameterError(f"config file {str(path)!r} is not valid TOML: {exc}") from None
    return Params.from_dict(data)
