"""The cross-play tournament: entries equal independent games of the pair, reruns reuse, bad input writes nothing."""
import json

import numpy as np
import pandas as pd
import pytest

from hydrotheory import cli
from hydrotheory.agents.policies import load_policy, parse_policy
from hydrotheory.analysis import tournament as tour
from hydrotheory.analysis.strategies import episode_strategies
from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.params import Params
from hydrotheory.learning.phases import train_run
from hydrotheory.sim.game import play_episode, play_episodes

# Unequal speeds and dipoles, so that swapping the roles anywhere would change the numbers.
SET = ["pursuer.D=0.045", "evader.D=0.02"]
BASE = ["straight", "actions:+", "mirroring"]
N, SEED = 4, 7


@pytest.fixture(scope="module")
def params():
    return Params().with_overrides(SET)


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory, params):
    d = tmp_path_factory.mktemp("runs") / "run0"
    train_run(params, d, run=0, seed=3, phases=2, episodes_per_phase=20, progress=False, checkpoint_every=20)
    return d


def _population(params, run_dir):
    members = [tour.phase_member("run0", 1, "pursuer", load_policy(run_dir / "policies/phase01_pursuer.npz")),
               tour.phase_member("run0", 2, "evader", load_policy(run_dir / "policies/phase02_evader.npz"))]
    return tour.Population().add(*members, *tour.baseline_members(params, BASE))


def test_population_names_roles_and_opponents(params, run_dir):
    pop = _population(params, run_dir)
    assert [m.name for m in pop.pursuers] == ["run0/phase01", "straight", "actions:+", "mirroring"]
    assert [m.name for m in pop.evaders] == ["run0/phase02", "straight", "actions:+"]
    assert pop.member("evader", "run0/phase02").opponent == "run0/phase01"
    assert pop.member("pursuer", "run0/phase01").opponent == "random"
    with pytest.raises(HydrotheoryError, match="two pursuers"):
        pop.add(pop.pursuers[0])
    with pytest.raises(HydrotheoryError, match="unknown baseline"):
        tour.baseline_members(params, ["pure-chase"])


def test_entries_equal_independent_games_of_the_pair(params, run_dir, tmp_path):
    pop = _population(params, run_dir)
    frame = tour.run_tournament(pop, params, N, SEED, tmp_path / "out")
    assert list(frame.columns) == list(tour.CROSSPLAY_COLUMNS) + list(tour.LABELS)
    assert len(frame) == 4 * 3
    pairs = [("run0/phase01", "actions:+", load_policy(run_dir / "policies/phase01_pursuer.npz"),
              parse_policy("actions:+")),
             ("mirroring", "run0/phase02", tour.kinematic.controller("mirroring"),
              load_policy(run_dir / "policies/phase02_evader.npz"))]
    for p_name, e_name, p, e in pairs:
        T, cap = play_episodes(params, p, e, N, seed=SEED)
        row = frame[(frame.pursuer == p_name) & (frame.evader == e_name)].iloc[0]
        x = T / params.max_decisions
        assert row.mean_T_over_Tmax == pytest.approx(x.mean(), rel=1e-15)
        assert row["sem"] == pytest.approx(x.std(ddof=1) / np.sqrt(N), rel=1e-12)
        assert row.capture_fraction == cap.mean()
        labels = [episode_strategies(play_episode(params, p, e, seed=SEED, episode=k, trajectory=True).trajectory,
                                     params) for k in range(N)]
        for label in tour.LABELS:
            assert row[label] == np.mean([label in s for s in labels]), label


def test_entry_equals_the_simulate_command(params, run_dir, tmp_path):
    out = tmp_path / "t"
    assert cli.main(["tournament", "--run-dirs", str(run_dir), "--episodes", str(N), "--seed", str(SEED), "--out",
                     str(out), "--workers", "1", "--baselines", "actions:+", *sum((["--set", s] for s in SET), [])]) == 0
    sim = tmp_path / "sim.csv"
    assert cli.main(["simulate", "--pursuer", str(run_dir / "policies/phase01_pursuer.npz"), "--evader",
                     "actions:+", "--episodes", str(N), "--seed", str(SEED), "--out", str(sim), "--workers", "1",
                     *sum((["--set", s] for s in SET), [])]) == 0
    games = pd.read_csv(sim)
    row = pd.read_csv(out / "crossplay.csv").set_index(["pursuer", "evader"]).loc[("run0/phase01", "actions:+")]
    assert row.mean_T_over_Tmax == pytest.approx(games.T_over_Tmax.mean(), rel=1e-15)
    assert row.capture_fraction == games.captured.mean()
    info = json.loads((out / "metagame.json").read_text())
    assert {"value", "pursuer_mixture", "evader_mixture", "pursuer_regret", "evader_regret"} <= set(info)
    assert set(info["pursuer_mixture"]) == {"run0/phase01", "actions:+"}
    assert sum(info["evader_mixture"].values()) == pytest.approx(1.0)
    census = pd.read_csv(out / "census.csv")
    # run0/phase02 learned against run0/phase01 (its census); run0/phase01 against the absent uniform evader
    assert set(census.member) == {"run0/phase02"} and set(census.opponent) == {"run0/phase01"}
    assert census.share.sum() == pytest.approx(1.0)


def test_a_rerun_reuses_finished_pairs_and_plays_only_missing_episodes(params, run_dir, tmp_path, monkeypatch):
    pop = _population(params, run_dir)
    out = tmp_path / "out"
    first = tour.run_tournament(pop, params, N, SEED, out)
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    played = []
    real = tour.play_labelled

    def counting(params_, p, e, start, n, seed):
        played.append((p.name, e.name, start, n))
        return real(params_, p, e, start, n, seed)

    monkeypatch.setattr(tour, "play_labelled", counting)
    again = tour.run_tournament(pop, params, N, SEED, out)
    assert played == [] and again.equals(first)
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before
    # more episodes: only the missing ones are played, and they equal a fresh tournament's
    more = tour.run_tournament(pop, params, N + 2, SEED, out)
    assert {(s, n) for *_, s, n in played} == {(N, 2)} and len(played) == 12
    fresh = tour.run_tournament(pop, params, N + 2, SEED, tmp_path / "fresh")
    pd.testing.assert_frame_equal(more, fresh)
    # a stored pair of another seed is not reused
    played.clear()
    tour.run_tournament(pop, params, N, SEED + 1, out)
    assert len(played) == 12 and all(s == 0 for *_, s, n in played)


def test_a_tampered_pair_file_is_played_again(params, run_dir, tmp_path, monkeypatch):
    pop = tour.Population().add(*tour.baseline_members(params, ["actions:+"]))
    out = tmp_path / "out"
    tour.run_tournament(pop, params, 2, SEED, out)
    (path,) = (out / "pairs").glob("*.npz")
    path.write_bytes(b"not a zip")
    played = []
    real = tour.play_labelled
    monkeypatch.setattr(tour, "play_labelled", lambda *a: played.append(a) or real(*a))
    tour.run_tournament(pop, params, 2, SEED, out)
    assert len(played) == 1


def test_results_do_not_depend_on_workers(params):
    pop = tour.Population().add(*tour.baseline_members(params, ["straight", "mirroring"]))
    one = tour.play_tournament(pop, params, 3, SEED, workers=1)
    two = tour.play_tournament(pop, params, 3, SEED, workers=2)
    assert one.keys() == two.keys()
    for key in one:
        assert np.array_equal(one[key].T, two[key].T) and np.array_equal(one[key].labels, two[key].labels)


def test_targeted_best_response_joins_the_other_side(params):
    pop = tour.Population().add(*tour.baseline_members(params, ["mirroring", "straight"]))
    calls = []

    def train(params_, policy, role, episodes, seed):
        calls.append((policy.name, role, episodes, seed))
        return parse_policy("actions:-")

    grown = tour.targeted_best_responses(params, pop, [("pursuer", "mirroring")], 5, SEED, train)
    br = grown.member("evader", "br:mirroring")
    assert br.opponent == "mirroring" and br.role == "evader" and calls[0][:3] == ("mirroring", "pursuer", 5)
    again = tour.targeted_best_responses(params, pop, [("pursuer", "straight"), ("pursuer", "mirroring")], 5, SEED,
                                         train)
    assert calls[-1][3] == calls[0][3]       # a response's seed does not depend on the other targets
    assert [m.name for m in again.evaders] == ["straight", "br:straight", "br:mirroring"]


def _files(d):
    return sorted(p for p in d.rglob("*")) if d.exists() else []


@pytest.mark.parametrize("extra, message", [
    (["--episodes", "0"], "--episodes must be an integer in [1,"),
    (["--episodes", str(10**23)], "--episodes must be an integer in [1,"),        # was an allocation traceback
    (["--episodes", "2", "--br-episodes", "0"], "--br-episodes must be an integer in [1,"),
    (["--episodes", "2", "--seed", "-1"], "--seed must be an integer in [0,"),
    (["--episodes", "2", "--baselines", "straight", "zig-zag"], "unknown baseline 'zig-zag'"),
    (["--episodes", "2", "--best-response", "evader:nobody"], "no evader named 'nobody'"),
])
def test_bad_input_gives_one_line_and_writes_nothing(run_dir, tmp_path, capsys, extra, message):
    out = tmp_path / "out"
    args = ["tournament", "--run-dirs", str(run_dir), "--seed", "0", "--out", str(out), *extra,
            *sum((["--set", s] for s in SET), [])]
    assert cli.main(args) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and len(err.splitlines()) == 1
    assert not out.exists()


def test_run_directory_without_policies_is_refused(run_dir, tmp_path, capsys):
    bare = tmp_path / "run5"
    bare.mkdir()
    (bare / "manifest.json").write_text((run_dir / "manifest.json").read_text())
    out = tmp_path / "out"
    assert cli.main(["tournament", "--run-dirs", str(bare), "--episodes", "2", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert "no policies" in err and len(err.splitlines()) == 1 and not out.exists()
    assert cli.main(["tournament", "--run-dirs", str(tmp_path / "nothing"), "--episodes", "2", "--out", str(out)]) == 2
    assert "not a training run directory" in capsys.readouterr().err and not out.exists()


def test_runs_trained_with_other_parameters_are_refused(run_dir, tmp_path, capsys):
    out = tmp_path / "out"
    assert cli.main(["tournament", "--run-dirs", str(run_dir), "--episodes", "2", "--out", str(out),
                     "--baselines", "actions:+", "--workers", "1"]) == 0
    out2 = tmp_path / "out2"
    assert cli.main(["tournament", "--run-dirs", str(run_dir), "--episodes", "2", "--out", str(out2),
                     "--set", "pursuer.D=0.03"]) == 2
    assert "other parameters" in capsys.readouterr().err and not out2.exists()
