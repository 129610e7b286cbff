"""Sweeps on Dask: results equal direct computation, reruns skip, a killed worker changes nothing."""
import logging
import os
import signal
import subprocess
import sys
import threading
import time

import pandas as pd
import pytest

pytest.importorskip("distributed")

from hydrotheory.core.errors import HydrotheoryError  # noqa: E402
from hydrotheory.sweep.dask_sweep import run_sweep  # noqa: E402
from hydrotheory.sweep.spec import expand, load_spec, parse_spec  # noqa: E402
from hydrotheory.sweep.tasks import pure_pursuit_phase  # noqa: E402

# Four tiny tasks: 2 noise levels x 2 replicates of a few short pure-pursuit games.
TINY = """
name = "tiny"
root_seed = 11
replicates = 2
tasks = ["pure_pursuit_phase"]
[base]
game = {{ Tmax_over_T0 = {tmax} }}
[grid]
"game.D_r" = [0.0, 0.2]
[args.pure_pursuit_phase]
episodes = {episodes}
N_p = 40
"""


@pytest.fixture(scope="module")
def cluster():
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                      silence_logs=logging.ERROR) as lc, Client(lc) as client:
        yield lc, client


def direct(spec):
    """Each task computed in this process, without Dask: the reference."""
    return {t.key: pure_pursuit_phase(t.params, t.seed, **t.args)["T_over_Tmax"] for t in expand(spec)}


@pytest.mark.slow
def test_sweep_equals_direct_and_rerun_skips(cluster, tmp_path, monkeypatch):
    lc, _ = cluster
    spec = parse_spec(TINY.format(tmax=2.0, episodes=6))
    table = run_sweep(spec, tmp_path, scheduler=lc.scheduler_address, progress=False)
    assert len(table) == 4 and table["key"].is_unique and table["seed"].is_unique
    ref = direct(spec)
    assert dict(zip(table["key"], table["T_over_Tmax"])) == ref
    assert pd.read_parquet(tmp_path / "results.parquet").equals(table)
    first_bytes = (tmp_path / "results.parquet").read_bytes()

    import hydrotheory.sweep.dask_sweep as sweep_mod
    submitted = []
    real = sweep_mod._compute

    def spy(todo, *args, **kwargs):
        submitted.append([t.key for t in todo])
        return real(todo, *args, **kwargs)

    monkeypatch.setattr(sweep_mod, "_compute", spy)
    again = run_sweep(spec, tmp_path, scheduler=lc.scheduler_address, progress=False)
    assert submitted == [] and (tmp_path / "results.parquet").read_bytes() == first_bytes
    assert again.equals(table)

    victim = table["key"][2]
    (tmp_path / "tasks" / f"{victim}.json").unlink()
    again = run_sweep(spec, tmp_path, scheduler=lc.scheduler_address, progress=False)
    assert submitted == [[victim]] and again.equals(table)


@pytest.mark.slow
def test_killed_worker_changes_nothing(cluster, tmp_path):
    lc, client = cluster
    spec = parse_spec(TINY.format(tmax=50.0, episodes=400))   # about a second per task
    clean = run_sweep(spec, tmp_path / "clean", scheduler=lc.scheduler_address, progress=False)

    killed = {}

    def kill_when_busy():
        deadline = time.time() + 30
        while time.time() < deadline and not killed:
            busy = {w: keys for w, keys in client.processing().items() if keys}
            if busy:
                worker, keys = next(iter(busy.items()))
                pid = client.run(os.getpid, workers=[worker])[worker]
                os.kill(pid, signal.SIGKILL)
                killed.update(worker=worker, keys=list(keys))
            time.sleep(0.05)

    killer = threading.Thread(target=kill_when_busy)
    killer.start()
    table = run_sweep(spec, tmp_path / "killed", scheduler=lc.scheduler_address, progress=False)
    killer.join()
    assert killed, "no worker was busy to kill"
    assert table.equals(clean)
    assert len(list((tmp_path / "killed" / "tasks").glob("*.json"))) == 4
    finished = set(table["key"])
    assert {k.removeprefix("hydrotheory-").rsplit("-s", 1)[0] for k in killed["keys"]} <= finished
    client.wait_for_workers(2, timeout=30)


def test_seeds_follow_keys_not_order():
    a = parse_spec(TINY.format(tmax=2.0, episodes=6))
    b = parse_spec(TINY.format(tmax=2.0, episodes=6).replace("[0.0, 0.2]", "[0.2, 0.0]"))
    seeds_a = {t.key: t.seed for t in expand(a)}
    seeds_b = {t.key: t.seed for t in expand(b)}
    assert seeds_a == seeds_b and len(set(seeds_a.values())) == 4
    c = parse_spec(TINY.format(tmax=2.0, episodes=6).replace("root_seed = 11", "root_seed = 12"))
    assert {t.key for t in expand(c)} == set(seeds_a)
    assert not set(t.seed for t in expand(c)) & set(seeds_a.values())


@pytest.mark.parametrize("edit, message", [
    (('"game.D_r" = [0.0, 0.2]', '"game.D_r" = [0.0, -0.2]'), "game.D_r = -0.2 is out of range"),
    (('"game.D_r"', '"game.nosuch"'), "is not a parameter"),
    (("episodes = 6", "episodes = 0"), "episodes must be an integer in [1"),
    (('tasks = ["pure_pursuit_phase"]', 'tasks = ["nosuch"]'), "unknown task 'nosuch'"),
    (("replicates = 2", "replicates = 0"), "replicates must be an integer"),
])
def test_bad_specs_are_refused(edit, message):
    with pytest.raises(HydrotheoryError) as err:
        parse_spec(TINY.format(tmax=2.0, episodes=6).replace(*edit))
    assert message in str(err.value)


def test_linked_axes_and_packaged_studies():
    spec = parse_spec(TINY.format(tmax=2.0, episodes=6) + """
[[linked]]
"pursuer.v" = [0.1, 0.2]
"pursuer.varpi" = [3.0, 6.0]
""")
    tasks = expand(spec)
    assert len(tasks) == 8
    assert all(t.params.pursuer.v / t.params.pursuer.varpi == pytest.approx(0.1 / 3.0) for t in tasks)
    with pytest.raises(HydrotheoryError, match="equal lengths"):
        parse_spec(TINY.format(tmax=2.0, episodes=6) + '[[linked]]\n"pursuer.v" = [0.1]\n"pursuer.D" = [0.0, 0.1]\n')
    for name in ("noise", "speed_ratio", "dipole", "noise_small", "speed_ratio_small", "dipole_small"):
        assert len(expand(load_spec(name))) > 0


def test_cli_refuses_bad_spec_before_writing(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(TINY.format(tmax=2.0, episodes=6).replace("[0.0, 0.2]", "[0.0, -1.0]"))
    out = tmp_path / "out"
    res = subprocess.run([sys.executable, "-m", "hydrotheory.cli", "sweep", str(bad), "--out", str(out)],
                         capture_output=True, text=True)
    assert res.returncode == 2 and "game.D_r" in res.stderr and len(res.stderr.strip().splitlines()) == 1
    assert not out.exists()


@pytest.mark.slow
def test_studies_share_common_tasks(cluster, tmp_path, monkeypatch):
    """Two specs with one grid point in common: it runs once, both tables hold it, as a lone sweep would."""
    import hydrotheory.sweep.dask_sweep as sweep_mod
    from hydrotheory.sweep.dask_sweep import run_studies

    a = parse_spec(TINY.format(tmax=2.0, episodes=6))
    b = parse_spec(TINY.format(tmax=2.0, episodes=6).replace("[0.0, 0.2]", "[0.2, 0.4]").replace("tiny", "tiny_b"))
    submitted = []
    real = sweep_mod._compute

    def spy(todo, *args, **kwargs):
        submitted.append(sorted(t.key for t in todo))
        return real(todo, *args, **kwargs)

    monkeypatch.setattr(sweep_mod, "_compute", spy)
    lc, _ = cluster
    tables = run_studies([a, b], tmp_path / "studies", scheduler=lc.scheduler_address, progress=False)
    keys_a, keys_b = set(tables["tiny"]["key"]), set(tables["tiny_b"]["key"])
    shared = keys_a & keys_b
    assert len(shared) == 2 and len(submitted) == 1 and submitted[0] == sorted(keys_a | keys_b)
    ref = direct(b)
    assert dict(zip(tables["tiny_b"]["key"], tables["tiny_b"]["T_over_Tmax"])) == ref
    for name in ("tiny", "tiny_b"):
        assert pd.read_parquet(tmp_path / "studies" / name / "results.parquet").equals(tables[name])
        assert len(list((tmp_path / "studies" / name / "tasks").glob("*.json"))) == 4


def test_unreachable_scheduler_fails_before_writing(tmp_path):
    spec = tmp_path / "tiny.toml"
    spec.write_text(TINY.format(tmax=2.0, episodes=6))
    out = tmp_path / "out"
    env = {**os.environ, "DASK_DISTRIBUTED__COMM__TIMEOUTS__CONNECT": "1s"}
    res = subprocess.run([sys.executable, "-m", "hydrotheory.cli", "sweep", str(spec), "--out", str(out),
                          "--scheduler", "tcp://127.0.0.1:9"], capture_output=True, text=True, env=env)
    assert res.returncode == 2 and "cannot connect" in res.stderr
    assert not out.exists()
