"""Every cache repairs itself: a damaged file a command reuses is recomputed with one line saying
so, or refused in one line naming the repair when the command does not own it."""
from __future__ import annotations

import numpy as np
import pytest

from hydrotheory.analysis import tournament as tour
from hydrotheory.core.io import array_checksum, read_sealed_npz, sealed_savez
from hydrotheory.core.params import Params

# Unequal speeds and dipoles: a swapped role anywhere would change the games.
PARAMS = ["pursuer.D=0.045", "evader.D=0.02", "pursuer.v=0.2", "game.Tmax_over_T0=2"]
SEED = 7


def _damage(path, how: str) -> None:
    data = bytearray(path.read_bytes())
    if how == "truncate":
        path.write_bytes(bytes(data[: len(data) // 2]))
    elif how == "truncate-last":
        path.write_bytes(bytes(data[:-1]))
    elif how.startswith("flip"):
        at = {"flip-head": 40, "flip-middle": len(data) // 2, "flip-tail": len(data) - 30}[how]
        data[at] ^= 0x10
        path.write_bytes(bytes(data))
    elif how == "reseal":          # valid archive, T changed, checksum left: what a silent bit rot would be
        with np.load(path) as z:
            arrays = {k: z[k] for k in z.files}
        arrays["T"] = arrays["T"] + 1
        np.savez(path, **arrays)


def test_sealed_npz_tells_when_it_is_damaged(tmp_path):
    p = tmp_path / "a.npz"
    sealed_savez(p, x=np.arange(5.0), name=np.array("n"))
    arrays, problem = read_sealed_npz(p)
    assert problem is None and set(arrays) == {"x", "name"}
    np.savez(p, x=np.arange(5.0), name=np.array("n"), checksum=np.array(array_checksum({"x": np.zeros(5)})))
    assert "checksum" in read_sealed_npz(p)[1]
    np.savez(p, x=np.arange(5.0))
    assert read_sealed_npz(p)[1] is not None and read_sealed_npz(p, unsealed_ok=True)[1] is None
    assert read_sealed_npz(tmp_path / "none.npz") == (None, "missing")


@pytest.mark.parametrize("how", ["truncate", "truncate-last", "flip-head", "flip-middle", "flip-tail", "reseal"])
def test_a_damaged_tournament_pair_is_played_again_with_one_line(tmp_path, monkeypatch, capsys, how):
    params = Params().with_overrides(PARAMS)
    pop = tour.Population().add(*tour.baseline_members(params, ["actions:+"]))
    out = tmp_path / "out"
    first = tour.run_tournament(pop, params, 3, SEED, out)
    (path,) = (out / "pairs").glob("*.npz")
    good = path.read_bytes()
    _damage(path, how)
    capsys.readouterr()
    played = []
    real = tour.play_labelled
    monkeypatch.setattr(tour, "play_labelled", lambda *a: played.append(a) or real(*a))
    again = tour.run_tournament(pop, params, 3, SEED, out)
    err = capsys.readouterr().err.strip().splitlines()
    assert len(played) == 1 and again.equals(first)
    assert len(err) == 1 and str(path) in err[0] and "playing it again" in err[0], err
    assert path.read_bytes() == good                     # repaired: the same bytes as before the damage
    tour.run_tournament(pop, params, 3, SEED, out)       # and quiet from then on
    assert len(played) == 1 and capsys.readouterr().err == ""


# -- PSRO checkpoint --------------------------------------------------------------------------------
def _cli(argv):
    import contextlib
    import io

    from hydrotheory.cli import main

    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        rc = main(list(argv))
    return rc, err.getvalue()


def _files(out):
    return {str(p.relative_to(out)): p.read_bytes() for p in sorted(out.rglob("*"))
            if p.is_file() and p.name not in ("manifest.json", "run.lock")}


QUICK = [a for s in PARAMS for a in ("--set", s)]


@pytest.mark.parametrize("how", ["flip-middle", "truncate", "reseal-psro"])
def test_psro_resume_rebuilds_a_damaged_checkpoint(tmp_path, how):
    out = tmp_path / "r"
    common = ["--scheme", "psro", "--runs", "1", "--seed", "5", "--psro-iterations", "1", "--psro-episodes", "2",
              "--psro-eval-episodes", "2", *QUICK]
    assert _cli(["train", "--out", str(out), *common])[0] == 0
    good = _files(out)
    ckpt = out / "run0" / "checkpoint.npz"
    if how == "reseal-psro":
        with np.load(ckpt) as z:
            arrays = {k: z[k] for k in z.files}
        arrays["matrix"] = arrays["matrix"] + 0.25
        np.savez(ckpt, **arrays)
    else:
        _damage(ckpt, how)
    rc, err = _cli(["train", "--out", str(out), "--resume"])
    assert rc == 0, err
    notes = [ln for ln in err.splitlines() if "checkpoint" in ln]
    assert len(notes) == 1 and str(ckpt) in notes[0] and "rebuilding" in notes[0], err
    assert "Traceback" not in err and _files(out) == good


# -- exploit on a run whose log it does not own -----------------------------------------------------
@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    out = tmp_path_factory.mktemp("exploit") / "runs"
    rc, err = _cli(["train", "--out", str(out), "--runs", "1", "--phases", "2", "--episodes-per-phase", "4",
                    "--workers", "1", *QUICK])
    assert rc == 0, err
    return out


@pytest.mark.parametrize("how", ["truncate", "flip-middle", "delete"])
def test_exploit_refuses_a_damaged_log_naming_the_repair(trained, tmp_path, how):
    import shutil

    out = tmp_path / "runs"
    shutil.copytree(trained, out)
    log = out / "run0" / "episodes.parquet"
    if how == "delete":
        log.unlink()
    else:
        _damage(log, how)
    before = _files(out)
    js = tmp_path / "x.json"
    rc, err = _cli(["exploit", str(out / "run0" / "policies" / "phase01_pursuer.npz"), "--episodes", "2",
                    "--eval-episodes", "2", "--last", "2", "--workers", "1", "--json", str(js)])
    lines = err.strip().splitlines()
    assert rc == 2 and len(lines) == 1 and "Traceback" not in err, err
    assert str(log) in lines[0] and f"hydrotheory train --out {out.resolve()} --resume" in lines[0]
    assert _files(out) == before and not js.exists()
    # the named repair works, and exploit then runs
    assert _cli(["train", "--out", str(out), "--resume"])[0] == 0
    rc, err = _cli(["exploit", str(out / "run0" / "policies" / "phase01_pursuer.npz"), "--episodes", "2",
                    "--eval-episodes", "2", "--last", "2", "--workers", "1"])
    assert rc == 0, err
