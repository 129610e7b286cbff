"""Each swimmer senses the summed gradient of every other swimmer's flow (Stokes linearity),
checked against the lambdified sympy cues, with unequal dipoles so that a swimmer sensing its
own strength, or the wrong source, fails."""
import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as hs

from hydrotheory.physics.sensing import N_FEATURES, total_cues
from hydrotheory.sim.step import sense_all
from hydrotheory.symbolic import codegen

D = np.array([0.05, -0.02, 0.01])
TABLE = np.array([[0.15, 3.0, D[0], 0.0, 0.0, 0.0], [0.1, 2.5, D[1], 1.0, 0.0, 0.0], [0.1, 3.0, D[2], 1.0, 0.0, 0.0]])
coord = hs.floats(-2.0, 2.0)
angle = hs.floats(-math.pi, math.pi)


@settings(max_examples=200, deadline=None)
@given(hs.lists(hs.tuples(coord, coord, angle), min_size=3, max_size=3))
def test_total_cues_are_the_sum_of_the_derived_cues_of_each_source(rows):
    st = np.array(rows)
    d = np.hypot(*(st[:, None, :2] - st[None, :, :2]).transpose(2, 0, 1)) + np.eye(3)
    if d.min() < 0.05:
        return
    alive = np.ones(3, dtype=np.int64)
    for i in range(3):
        ref = sum(np.array(codegen.frame_cues(*st[i], *st[j], D[j]), dtype=float) for j in range(3) if j != i)
        got = np.array(total_cues(st, alive, TABLE, i, (0.0, 0.0)))
        assert np.allclose(got, ref, rtol=1e-10, atol=1e-10 * np.abs(ref).max())


def test_in_the_pair_each_swimmer_feels_the_other_ones_strength():
    """Rhat = |D_source| / R^2 (Appendix B): the pursuer reads |D_e|, the evader |D_p|."""
    R = 0.7
    st = np.array([[0.0, 0.0, 0.4], [R * math.cos(1.0), R * math.sin(1.0), -2.0]])
    F = np.zeros((2, N_FEATURES))
    sense_all(F, st, np.ones(2, dtype=np.int64), TABLE[:2], np.ones(2, dtype=np.bool_), 0.1, True, (0.0, 0.0))
    rhat = (F[0, 0], F[1, 0])
    assert math.isclose(rhat[0], abs(D[1]) / R**2, rel_tol=1e-12)
    assert math.isclose(rhat[1], abs(D[0]) / R**2, rel_tol=1e-12)


def test_a_captured_swimmer_no_longer_stirs_the_fluid():
    st = np.array([[0.0, 0.0, 0.4], [0.5, 0.1, -2.0], [-0.3, 0.6, 1.0]])
    alive = np.array([1, 1, 0])
    pair = total_cues(st[:2], np.ones(2, dtype=np.int64), TABLE[:2], 0, (0.0, 0.0))
    assert np.allclose(total_cues(st, alive, TABLE, 0, (0.0, 0.0)), pair, rtol=0, atol=0)
