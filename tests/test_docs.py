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
    movie = (site / "docs" / "api" / "analysis.html").read_text()     # the movies' frames are data
    assert "frame_coordinates" in movie and "hydrotheory.analysis.movie_frames" in movie
    assert "source_dipole_flow_n" in physics and "hydrotheory.physics.fields" in physics


def test_site_works_offline_no_page_loads_an_external_script_or_style(site):
    import re

    external = re.compile(r"<(?:script|link|img|iframe)\b[^>]*\b(?:src|href)=\"(?:https?:)?//", re.I)
    for page in site.rglob("*.html"):
        found = external.findall(page.read_text())
        assert not found, f"{page.relative_to(site)} loads {found[:2]}"
    for css in (site / "_static").glob("*.css"):
        assert not re.search(r"@import\s+url\(\s*['\"]?(?:https?:)?//", css.read_text()), css.name
    physics = (site / "docs" / "api" / "physics.html").read_text()
    src = re.search(r"<script[^>]*src=\"([^\"]*mathjax[^\"]*)\"", physics).group(1)
    assert (site / "docs" / "api" / src).resolve().is_file()          # MathJax is in the build


#: The HTML elements Sphinx, MyST and myst-nb write; any other tag is Markdown text read as HTML
#: (``<T>`` of ``<T>/Tmax`` would vanish from the page).
HTML_TAGS = {"a", "abbr", "blockquote", "body", "br", "caption", "code", "col", "colgroup", "dd", "details",
             "div", "dl", "dt", "em", "figcaption", "figure", "form", "h1", "h2", "h3", "h4", "h5", "h6", "head",
             "hr", "html", "img", "input", "kbd", "label", "li", "link", "meta", "nav", "noscript", "ol", "p",
             "pre", "script", "search", "section", "small", "span", "strong", "style", "sub", "summary", "sup",
             "svg", "table", "tbody", "td", "th", "thead", "title", "tr", "ul", "button", "aside", "main", "footer",
             "header", "dfn", "var", "samp", "cite", "q", "s", "u", "b", "i", "mark", "math", "object", "iframe"}


def test_angle_bracket_quantities_show_as_written(site):
    import re

    for page in site.rglob("*.html"):
        text = page.read_text()
        stray = {t for t in re.findall(r"<([A-Za-z][A-Za-z0-9_]*)", text) if t.lower() not in HTML_TAGS}
        assert not stray, f"{page.relative_to(site)}: text read as HTML tags {sorted(stray)}"
    for page in ("README.html", "paper_figures/README.html"):
        assert "&lt;T&gt;/Tmax" in (site / page).read_text(), page


def test_notebook_pages_are_executed_and_study_pages_are_in_the_site(site):
    for name in ("model_and_angles", "pure_pursuit_scan", "coevolution_gallery_switching", "supplementary"):
        page = (site / "notebooks" / f"{name}.html").read_text()
        assert "<img" in page, f"notebook page {name} shows no figure"
    for study in sorted((ROOT / "paper_figures" / "studies").glob("*/README.md")):
        assert (site / study.relative_to(ROOT).with_suffix(".html")).exists(), study
    assert (site / "docs" / "extending.html").exists()


def test_extending_page_runs_as_doctests():
    import doctest

    text = (ROOT / "docs" / "extending.md").read_text()
    # The examples sit in Markdown code fences; the fence lines end an example's expected output.
    text = "\n".join("" if line.startswith("```") else line for line in text.splitlines())
    test = doctest.DocTestParser().get_doctest(text, {}, "extending.md", str(ROOT / "docs" / "extending.md"), 0)
    assert len(test.examples) > 20
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    runner.run(test)
    assert runner.summarize(verbose=False).failed == 0
