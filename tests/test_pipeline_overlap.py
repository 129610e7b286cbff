"""The training runs beside the other steps of ``reproduce`` (a thread of their own): the steps that
read them wait, an error on either side reaches the caller, and nothing is left running."""
from __future__ import annotations

import threading
import time

import pytest

from hydrotheory.core.errors import HydrotheoryError
from hydrotheory.core.params import Params
from hydrotheory.reproduce import pipeline
from hydrotheory.reproduce.pipeline import PAPER, Context, plan_with


class _Bar:
    def set_description(self, _):
        pass

    def update(self, _):
        pass


def _ctx(tmp_path, workers=2, runs=3):
    return Context(Params(), plan_with(PAPER, runs=runs, tournament_targets=()), tmp_path / "data", tmp_path / "out", "test",
                   workers=workers, progress=False, log=lambda m: None)


def _training(log, seconds=0.3):
    """A training step that takes ``seconds`` unless stopped, noting where it ran."""
    def step(ctx):
        log.append(("training starts", threading.current_thread() is threading.main_thread()))
        deadline = time.time() + seconds
        while time.time() < deadline:
            if ctx.stop is not None and ctx.stop.is_set():
                log.append(("training stopped", None))
                raise KeyboardInterrupt
            time.sleep(0.01)
        ctx.work["training"] = "runs"
        log.append(("training done", None))
    return step


def _other(name, log):
    def step(ctx):
        log.append((name, "training" in ctx.work))
    return step


def test_steps_that_read_the_runs_wait_for_them_and_the_others_do_not(tmp_path):
    log = []
    steps = [("training", _training(log)), ("audit", _other("audit", log)), ("scan", _other("scan", log)),
             ("switching", _other("switching", log)), ("tournament", _other("tournament", log))]
    pipeline._run_steps(_ctx(tmp_path), steps, _Bar())
    assert log[0] == ("training starts", False)                     # in a thread of its own
    assert ("audit", False) in log and ("scan", False) in log       # beside the runs, before they end
    assert log.index(("training done", None)) < log.index(("switching", True)) < log.index(("tournament", True))


@pytest.mark.parametrize("workers, runs", [(1, 3), (2, 1)])
def test_one_core_or_one_run_trains_in_order(tmp_path, workers, runs):
    log = []
    steps = [("training", _training(log, 0.05)), ("audit", _other("audit", log))]
    pipeline._run_steps(_ctx(tmp_path, workers, runs), steps, _Bar())
    assert log == [("training starts", True), ("training done", None), ("audit", True)]


def test_an_error_beside_reaches_the_caller(tmp_path):
    def broken(ctx):
        raise HydrotheoryError("runs of another plan")

    log = []
    steps = [("training", broken), ("audit", _other("audit", log)), ("switching", _other("switching", log))]
    with pytest.raises(HydrotheoryError, match="another plan"):
        pipeline._run_steps(_ctx(tmp_path), steps, _Bar())
    assert ("switching", True) not in log and ("switching", False) not in log


@pytest.mark.parametrize("error", [HydrotheoryError("disk full"), KeyboardInterrupt()])
def test_an_error_here_stops_the_runs_beside(tmp_path, error):
    def fails(ctx):
        raise error

    log = []
    steps = [("training", _training(log, 30.0)), ("audit", fails)]
    t0 = time.time()
    with pytest.raises(type(error)):
        pipeline._run_steps(_ctx(tmp_path), steps, _Bar())
    assert time.time() - t0 < 5.0
    assert ("training stopped", None) in log
    assert not [t for t in threading.enumerate() if t.name.startswith("reproduce ")]
