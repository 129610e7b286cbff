"""Regression: the paper's game, its controllers, the stepped pair and a short training run give
the same bytes as the two-swimmer code that preceded the N-swimmer step kernel.

``tests/golden/sha256.txt`` holds the SHA-256 of every file written by
``tests/golden/make_golden.py``; the small files themselves are kept beside it to show a diff.
"""
import hashlib
import subprocess
import sys
from pathlib import Path

import pytest

GOLDEN = Path(__file__).parent / "golden"


@pytest.mark.slow
def test_golden_files_are_byte_identical(tmp_path):
    subprocess.run([sys.executable, str(GOLDEN / "make_golden.py"), str(tmp_path)], check=True)
    expected = dict(line.split()[::-1] for line in (GOLDEN / "sha256.txt").read_text().splitlines())
    assert len(expected) == 14
    changed = [name for name, digest in expected.items()
               if hashlib.sha256((tmp_path / name).read_bytes()).hexdigest() != digest]
    assert not changed, f"differ from the golden files: {changed}"
