"""The documentation site (``make docs``) builds with warnings as errors: every docstring, page and
notebook renders; the landing page, a layer page with its equations, and a notebook are there."""
import subprocess
import sys
from pathlib import Path

import pytest

#: Whole pipelines, real processes and interruptions: the slow tier (make test-all).
pytestmark = pytest.mark.slow

pytest.importorskip("sphinx")
pytest.importorskip("myst_nb")

ROOT = Path(__file__).resolve().parents[1]
LAYERS = ("core", "symbolic", "physics", "agents", "sim", "theory", "analysis", "learning", "figures", "sweep",
          "reproduce", "commands")


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    out = tmp_path_factory.mktemp("docs")
    proc = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-q", "-b", "html", "-c", "docs",
                           ".", str(out / "html"), "-d", str(out / "doctrees")],
                          cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0 and not proc.stderr.strip(), proc.stderr[-5000:]
    return out / "html"


def test_site_builds_without_warnings_and_has_its_pages(site):
    assert (site / "index.html").exists() and "README.html" in (site / "index.html").read_text()
    assert "hydrotheory" in (site / "README.html").read_text()
    for layer in LAYERS:
        assert (site / "docs" / "api" / f"{layer}.html").exists(), layer
    for page in ("paper_figures/README.html", "paper_figures/equation_audit.html", "notebooks/README.html",
                 "notebooks/model_and_angles.html", "docs/cluster.html"):
        assert (site / page).exists(), page


def test_api_pages_carry_docstrings_and_mathjax(site):
    physics = (site / "docs" / "api" / "physics.html").read_text()
    assert "dipole_velocity" in physics and "hydrotheory.physics.sensing" in physics
    assert "mathjax" in physics.lower() and r"\frac{D}{r}" in physics    # the .. math:: block of Eq. (A5)
    movie = (site / "docs" / "api" / "figures.html").read_text()
    assert "frame_coordinates" in movie
