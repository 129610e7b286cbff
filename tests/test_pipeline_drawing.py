"""Each figure of ``reproduce`` is drawn as soon as the data steps it reads are done: while the training
runs go on beside, the figures that do not read them are drawn; those that read them, and the README,
wait for them."""
from __future__ import annotations

import threading
import time

from hydrotheory.core.params import Params
from hydrotheory.reproduce import pipeline, render, steps
from hydrotheory.reproduce.pipeline import PAPER, Context, plan_with


class _Bar:
    def set_description(self, _):
        pass

    def update(self, _):
        pass


def _ctx(tmp_path):
    return Context(Params(), plan_with(PAPER, tournament_targets=()), tmp_path / "data", tmp_path / "out", "test",
                   workers=2, progress=False, log=lambda m: None)


def _training(log, release: threading.Event):
    def step(ctx):
        release.wait(5.0)                 # the runs end only once the test lets them
        ctx.work["training"] = "runs"
        log.append("training done")
    return step


def _step(name, log):
    def step(ctx):
        ctx.work[name] = name
    return step


def _renderer(name, log, release=None):
    def draw(ctx):
        log.append((name, "training" in ctx.work))
        if release is not None:
            release.set()
    return draw


def test_figures_without_the_runs_are_drawn_while_they_go_on(tmp_path):
    log, release = [], threading.Event()
    data = [("training", _training(log, release)), ("scan", _step("scan", log)),
            ("reduced", _step("reduced", log)), ("switching", _step("switching", log))]
    renderers = [("fig4", _renderer("fig4", log)), ("reduced model", _renderer("reduced model", log, release)),
                 ("fig3", _renderer("fig3", log)), ("README", _renderer("README", log))]
    reads = {"fig4": ("scan", "training"), "reduced model": ("reduced",), "fig3": ("switching", "training")}
    drawing = pipeline._Drawing(_ctx(tmp_path), renderers, reads, _Bar())
    pipeline._run_steps(drawing.ctx, data, _Bar(), drawing.ready)
    drawing.rest()
    # the reduced model is drawn before the runs end (it lets them end); Fig. 4 reads them and waits
    assert log[0] == ("reduced model", False)
    assert log.index("training done") < log.index(("fig4", True)) < log.index(("fig3", True))
    assert log[-1] == ("README", True) and len(log) == 5


def test_every_renderer_reads_steps_that_exist():
    names = {name for name, _ in steps.STEPS}
    assert set(render.READS) <= {name for name, _ in render.RENDERERS}
    assert all(set(reads) <= names for reads in render.READS.values())
    assert "README" not in render.READS            # it lists every file: drawn last


def test_a_renderer_that_reads_the_training_waits_for_it(tmp_path):
    """As drawn by the pipeline, every renderer that reads ``training`` sees it (none is drawn early)."""
    log = []
    data = [("training", lambda ctx: (time.sleep(0.05), ctx.work.__setitem__("training", "runs"))),
            ("audit", _step("audit", log))]
    renderers = [(name, _renderer(name, log)) for name, reads in render.READS.items()]
    drawing = pipeline._Drawing(_ctx(tmp_path), renderers, render.READS, _Bar())
    pipeline._run_steps(drawing.ctx, data, _Bar(), drawing.ready)
    drawing.rest()
    for name, saw_runs in log:
        if "training" in render.READS[name]:
            assert saw_runs, name
