"""The audit of the printed equations: coverage, findings, and that statuses follow the checks."""
import dataclasses
import pathlib
import re

import pytest
import sympy as sp

from hydrotheory.symbolic import audit, cues
from hydrotheory.symbolic.claims import judge
from hydrotheory.symbolic.dipole import D

PAPER = pathlib.Path(__file__).resolve().parents[2] / "shared/paper/borra2022-pursuit-evasion-microswimmers.tex"
NUMBERED = [f"({i})" for i in range(1, 8)] + [f"(A{i})" for i in range(1, 8)] + [
    f"(C{i})" for i in range(1, 11)]


@pytest.fixture(scope="module")
def entries():
    return audit.run_audit()


def _claim(label):
    (c,) = [c for c in audit.all_claims() if c.equation == label]
    return c


def test_every_numbered_equation_is_audited(entries):
    labels = {e.equation for e in entries}
    assert set(NUMBERED) <= labels
    assert len(labels) == len(entries)


@pytest.mark.skipif(not PAPER.exists(), reason="paper source not available")
def test_numbering_matches_the_latex():
    """revtex numbers each equation and each eqnarray line: 7 in the main text, A7, C10."""
    tex = PAPER.read_text()
    body, appendix = tex.split(r"\appendix", 1)
    appendix_a, rest = appendix.split(r"\section{Choice of observables", 1)
    _, appendix_c = rest.split(r"\section{Analytical description", 1)

    def count(text):
        n = 0
        for env in re.findall(r"\\begin\{(equation|eqnarray)\}(.*?)\\end\{\1\}", text, re.S):
            n += env[1].count(r"\\") + 1 if env[0] == "eqnarray" else 1
        return n

    assert (count(body), count(appendix_a), count(appendix_c)) == (7, 7, 10)


def test_findings(entries):
    status = {e.equation: e.status for e in entries}
    errata = sorted(k for k, v in status.items() if v == "erratum")
    conventions = sorted(k for k, v in status.items() if v == "convention")
    assert errata == ["(A1)", "(A3) pressure", "(A4)", "(C8)"]
    assert conventions == ["Sec. III.A text (gamma)"]


def test_errata_corrections_are_verified(entries):
    for e in entries:
        if e.status == "erratum":
            assert e.corrected and e.extra["fixed_verified"] is True, e.equation
        else:
            assert (e.corrected is None) == (e.status == "holds")


def test_a4_both_sides_wrong():
    e = judge(_claim("(A4)"))
    assert e.extra["failing_components"] == [0, 1, 2, 3]


def test_perturbing_a_holding_equation_flips_it():
    eq4 = _claim("(4)")
    assert judge(eq4).status == "holds"
    flipped = dataclasses.replace(
        eq4, printed=lambda: [+D / cues.R**2 * sp.cos(4 * cues.PHI - 2 * cues.THETA)] * 2)
    assert judge(flipped).status == "erratum"


def test_printing_the_correction_makes_an_erratum_hold():
    c8 = _claim("(C8)")
    assert judge(c8).status == "erratum"
    assert judge(dataclasses.replace(c8, printed=c8.fixed)).status == "holds"


def test_convention_flips_with_the_printed_angle():
    gamma = _claim("Sec. III.A text (gamma)")
    shifted = dataclasses.replace(gamma, printed=lambda: 4 * cues.PHI - 2 * cues.THETA + sp.pi)
    assert judge(shifted).status == "holds"
    wrong = dataclasses.replace(gamma, printed=lambda: 4 * cues.PHI - cues.THETA)
    assert judge(wrong).status == "erratum"


def test_records_and_markdown(entries):
    records = audit.as_records(entries)
    assert all(set(r) == {"equation", "status", "statement", "corrected"} for r in records)
    md = audit.render_markdown(entries)
    assert md.count("\n| ") == len(entries) + 1  # header + one row each
    assert "**erratum**" in md and "(C8)" in md
    assert "(A1)" in audit.render_table(entries)
