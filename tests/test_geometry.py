"""The angle wrap of the kernels: the branch that skips the library mod gives the bits of the formula."""
import math
import struct

import numpy as np
from hypothesis import given, settings, strategies as st

from hydrotheory.physics.geometry import wrap_angle, wrap_angles


def _formula(a: float) -> float:
    """pi - (pi - a) mod 2 pi with Python's float mod (the sign of the divisor)."""
    return math.pi - (math.pi - a) % (2.0 * math.pi)


def _bits(x: float) -> bytes:
    return struct.pack("<d", x)


EDGES = [0.0, -0.0, math.pi, -math.pi, 2 * math.pi, -2 * math.pi, 3 * math.pi, -3 * math.pi,
         math.nextafter(math.pi, 0), math.nextafter(-math.pi, 0), math.nextafter(math.pi, 4),
         math.nextafter(-math.pi, -4), 1e-300, -1e-300, 1e6, -1e6, 123.456, -7.0]


@settings(max_examples=500, deadline=None)
@given(st.one_of(st.floats(-20.0, 20.0), st.floats(-1e12, 1e12), st.sampled_from(EDGES)))
def test_wrap_angle_has_the_bits_of_the_mod_formula(a):
    assert _bits(wrap_angle(a)) == _bits(_formula(a))


def test_wrap_angle_lands_in_minus_pi_to_pi():
    for a in EDGES + list(np.linspace(-40, 40, 1001)):
        w = wrap_angle(a)
        assert -math.pi <= w <= math.pi   # -pi only where (pi - a) mod 2 pi rounds up to 2 pi
        assert math.isclose(math.cos(w), math.cos(a), abs_tol=1e-9)


def test_wrap_angles_is_wrap_angle_per_element_on_a_strided_column():
    rows = np.random.default_rng(3).uniform(-30, 30, size=(200, 3))
    out = wrap_angles(rows[:, 1])
    assert [_bits(x) for x in out] == [_bits(_formula(a)) for a in rows[:, 1]]
