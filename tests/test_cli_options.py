"""One command line: every option has help that shows its default, an option name means one thing in
every command, ``--version``, and every policy kind is accepted wherever a policy is."""
import argparse
import re

import pytest

from hydrotheory import __version__
from hydrotheory import cli


def _commands():
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices


def _options(parser):
    return [a for a in parser._actions if not isinstance(a, (argparse._HelpAction, argparse._VersionAction))]


def _rendered(parser, action) -> str:
    """The help entry of ``action`` exactly as ``COMMAND --help`` prints it, on one line."""
    formatter = parser._get_formatter()
    formatter.add_argument(action)
    return " ".join(formatter.format_help().split())


def _hidden(action) -> bool:
    return action.help == argparse.SUPPRESS


def test_every_command_is_listed():
    assert set(_commands()) == set(cli.COMMANDS)


@pytest.mark.parametrize("command", cli.COMMANDS)
def test_every_option_has_help_that_states_its_default(command):
    parser = _commands()[command]
    for action in _options(parser):
        if _hidden(action):
            continue
        name = "/".join(action.option_strings) or action.dest
        text = _rendered(parser, action)
        invocation = " ".join(parser._get_formatter()._format_action_invocation(action).split())
        assert text.startswith(invocation) and text[len(invocation):].strip(), f"{command} {name}: no help text"
        default = action.default
        if default not in (None, False, []) and action.option_strings:
            shown = " ".join(map(str, default)) if isinstance(default, (list, tuple)) else str(default)
            assert "default" in text and shown in text, f"{command} {name}: default {shown!r} not in {text!r}"


def _signature(action):
    return (type(action).__name__, getattr(action.type, "__name__", action.type), action.nargs)


def test_one_meaning_per_option_name():
    seen = {}
    for command, parser in _commands().items():
        for action in _options(parser):
            if _hidden(action):
                continue
            for opt in action.option_strings:
                seen.setdefault(opt, {}).setdefault(_signature(action), []).append(command)
    mixed = {opt: sigs for opt, sigs in seen.items() if len(sigs) > 1}
    assert not mixed, mixed
    runs = [s for s in seen["--runs"]]
    assert runs == [("_StoreAction", "int", None)]          # a count wherever it appears


def test_the_tournament_reads_run_folders_by_another_name_and_refuses_the_old_one(capsys):
    args = cli.build_parser(["tournament"]).parse_args(
        ["tournament", "--run-dirs", "a", "b", "--episodes", "2", "--out", "o"])
    assert args.runs == ["a", "b"]
    with pytest.raises(SystemExit) as e:
        cli.build_parser(["tournament"]).parse_args(["tournament", "--runs", "a", "--episodes", "2", "--out", "o"])
    err = capsys.readouterr().err.strip()
    assert e.value.code == 2 and len(err.splitlines()) == 1 and "--run-dirs" in err


def test_version(capsys):
    with pytest.raises(SystemExit) as e:
        cli.build_parser().parse_args(["--version"])
    assert e.value.code == 0
    out = capsys.readouterr().out.strip()
    assert out == f"hydrotheory {__version__}" and re.fullmatch(r"hydrotheory \d+\.\d+\.\d+\S*", out)


KINDS = ("random", "straight", "actions:0,+,-", "pure-pursuit:20", "mirroring", "tailgating")


@pytest.mark.parametrize("kind", KINDS)
def test_every_policy_kind_is_a_policy_of_the_library(kind):
    from hydrotheory.agents.policies import CONTROLLER, parse_policy

    policy = parse_policy(kind)
    assert (policy.kind == CONTROLLER) == (kind in ("mirroring", "tailgating"))


def test_controllers_from_the_command_line_are_the_library_controllers():
    import numpy as np

    from hydrotheory.agents.policies import parse_policy
    from hydrotheory.sim.kinematic import controller

    for kind in ("mirroring", "tailgating"):
        a, b = parse_policy(kind), controller(kind)
        assert (a.kind, a.law, a.name) == (b.kind, b.law, b.name)
        np.testing.assert_array_equal(a.Gammas, b.Gammas)


@pytest.mark.parametrize("kind", ("mirroring", "tailgating"))
def test_simulate_plays_a_controller_pursuer(kind, tmp_path):
    out = tmp_path / "g.csv"
    assert cli.main(["simulate", "--pursuer", kind, "--evader", "random", "--episodes", "2", "--seed", "1",
                     "--set", "game.Tmax_over_T0=2", "--workers", "1", "--out", str(out)]) == 0
    assert len(out.read_text().splitlines()) == 3


@pytest.mark.parametrize("argv, made", [
    (["simulate", "--pursuer", "random", "--evader", "random", "--episodes", "2", "--out", "{d}/games.csv"], "games.csv"),
    (["simulate", "--pursuer", "random", "--evader", "random", "--init", "0,0,0,0.5,0,1",
      "--trajectory", "{d}/traj.csv"], "traj.csv"),
    (["baseline", "--np", "1", "--episodes", "2", "--out", "{d}/scan"], "scan"),
    (["train", "--runs", "1", "--phases", "1", "--episodes-per-phase", "2", "--workers", "1", "--out", "{d}/runs"],
     "runs"),
    (["verify", "--json", "{d}/audit.json"], "audit.json"),
])
def test_every_output_location_is_created_with_its_missing_parents(argv, made, tmp_path):
    """--out (and --trajectory, --json) may name a folder that does not exist yet, parents included;
    a refused command still creates nothing."""
    from hydrotheory import cli
    d = tmp_path / "a" / "b"
    assert cli.main([a.format(d=d) for a in argv]) == 0
    assert (d / made).exists()


def test_a_refused_command_creates_no_parent_folder(tmp_path, capsys):
    from hydrotheory import cli
    d = tmp_path / "a" / "b"
    assert cli.main(["simulate", "--pursuer", "nonsense", "--evader", "random", "--episodes", "2",
                     "--out", str(d / "games.csv")]) != 0
    assert not (tmp_path / "a").exists()
