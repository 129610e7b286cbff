"""The identity judge: exact, sampled, counterexample and modulo-period verdicts."""
import sympy as sp

from hydrotheory.symbolic.identities import check_equal, check_zero, is_equal

x, y = sp.symbols("x y", real=True)
r = sp.Symbol("r", positive=True)


def test_exact_trig_identity():
    v = check_equal(sp.sin(2 * x), 2 * sp.sin(x) * sp.cos(x))
    assert v.holds and v.method == "exact"


def test_small_difference_is_caught():
    v = check_equal(sp.sin(x) ** 2 + sp.cos(x) ** 2, 1 + sp.Rational(1, 10**25))
    assert not v.holds and v.method == "counterexample"


def test_angle_modulo_period():
    assert is_equal(x + 2 * sp.pi, x, period=2 * sp.pi)
    assert not is_equal(x + sp.pi, x, period=2 * sp.pi)
    assert is_equal(sp.atan2(sp.sin(x), sp.cos(x)), x, period=2 * sp.pi)


def test_positive_symbols_sampled_positive():
    assert is_equal(sp.sqrt(r**2), r)
    assert not is_equal(sp.sqrt(x**2), x)  # x may be negative


def test_components_and_shape_mismatch():
    assert check_zero(sp.Matrix([0, sp.cos(x) ** 2 - (1 + sp.cos(2 * x)) / 2]))
    assert not check_equal([x, y], [x])
