"""Sec. II.C and App. B: cues in the observer frame, observables and the 180-degree symmetries."""
import pytest
import sympy as sp

from hydrotheory.symbolic import cues
from hydrotheory.symbolic.dipole import D, dipole_velocity
from hydrotheory.symbolic.identities import check_equal
from hydrotheory.symbolic.swimmers import force_dipole, source_dipole, superpose

R, PHI, THETA = cues.R, cues.PHI, cues.THETA


def test_field_is_rotation_covariant():
    assert cues.is_rotation_covariant()


def test_cues_do_not_depend_on_observer_heading():
    assert check_equal(cues.frame_cues(theta_obs=cues.THETA_OBS), cues.frame_cues())


def test_closed_forms_eqs_3_to_5():
    w, L, S = cues.closed_form_cues()
    assert sp.simplify(w - 2 * D / R**2 * sp.sin(2 * PHI - 2 * THETA)) == 0
    assert sp.simplify(L + D / R**2 * sp.cos(4 * PHI - 2 * THETA)) == 0
    assert sp.simplify(S + D / R**2 * sp.sin(4 * PHI - 2 * THETA)) == 0
    assert check_equal(cues.closed_form_cues(), cues.frame_cues())


def test_complex_strain():
    z = cues.complex_strain()
    assert sp.simplify(z + D / R**2 * sp.exp(sp.I * (4 * PHI - 2 * THETA))) == 0


def test_rhat_is_abs_D_over_R2():
    _, L, S = cues.closed_form_cues()
    assert sp.simplify(sp.sqrt(L**2 + S**2) - sp.Abs(D) / R**2) == 0


@pytest.mark.parametrize("sign, offset", [(1, sp.pi), (-1, 0)])
def test_gamma_offset(sign, offset):
    strength = sp.Symbol("D", positive=True) if sign > 0 else sp.Symbol("D", negative=True)
    assert cues.gamma_offset(strength) == offset


def test_observables_invert_to_strains():
    w, L, S = cues.closed_form_cues()
    _, rhat, gamma = cues.observables(w, L, S)
    assert check_equal([rhat * sp.cos(gamma), rhat * sp.sin(gamma)], [L, S])


@pytest.mark.parametrize("name", ["fore-aft flip", "bearing flip", "parity", "mirror"])
def test_dipole_symmetries(name):
    assert cues.is_invariant(cues.frame_cues(), name)


def test_source_dipole_breaks_fore_aft_but_keeps_parity():
    squirmer = superpose(force_dipole(), source_dipole())
    c = cues.frame_cues(squirmer)
    assert cues.is_rotation_covariant(squirmer)
    assert cues.is_invariant(c, "parity")
    assert not cues.is_invariant(c, "fore-aft flip")
    assert not cues.is_invariant(c, "bearing flip")


def test_ambiguity_four_configurations_same_observation():
    c = cues.closed_form_cues()
    images = [cues.transform(c, n) for n in ("fore-aft flip", "bearing flip", "parity")]
    assert all(check_equal(i, c) for i in images)


def test_puller_cues_are_minus_pusher_cues():
    pull = cues.frame_cues(lambda th: dipole_velocity(-D, th))
    assert check_equal(pull, [-e for e in cues.frame_cues()])
