"""Regression: the paper's game, its controllers, the stepped pair and a short training run give
the same results as the two-swimmer code that preceded the N-swimmer step kernel.

``tests/golden/sha256.txt`` holds the SHA-256 of the files written by
``tests/golden/make_golden.py`` that must be byte-identical (games, stepped pair, training log);
the small files themselves are kept beside it to show a diff.  The full-information
controllers now impose their heading inside the shared RK4 substep, whose free headings are
carried by exact angle addition rather than library cosines, so their trajectories agree with
the old ones to rounding (``*_controller_every50.csv``: every 50th row of the old files).
"""
import hashlib
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

GOLDEN = Path(__file__).parent / "golden"


@pytest.fixture(scope="module")
def regenerated(tmp_path_factory):
    out = tmp_path_factory.mktemp("golden")
    subprocess.run([sys.executable, str(GOLDEN / "make_golden.py"), str(out)], check=True)
    return out


def test_golden_files_are_byte_identical(regenerated):
    expected = dict(line.split()[::-1] for line in (GOLDEN / "sha256.txt").read_text().splitlines())
    assert len(expected) == 11
    changed = [name for name, digest in expected.items()
               if hashlib.sha256((regenerated / name).read_bytes()).hexdigest() != digest]
    assert not changed, f"differ from the golden files: {changed}"


@pytest.mark.parametrize("strategy", ["mirroring", "tailgating"])
def test_controllers_agree_with_the_old_trajectories_to_rounding(regenerated, strategy):
    old = np.loadtxt(GOLDEN / f"{strategy}_controller_every50.csv", delimiter=",")
    new = np.loadtxt(regenerated / f"{strategy}_controller_trajectory.csv", delimiter=",")[::50]
    assert new.shape == old.shape
    assert np.abs(new[:, :7] - old[:, :7]).max() < 1e-12
    assert np.array_equal(new[:, 10:], old[:, 10:])
