"""Lambdified derivations versus the simulator's compiled kernels, on random configurations.

Errors are relative to the natural scale of each quantity (|D|/R for the
velocity, |D|/R^2 for gradients), so configurations near a nodal line of the
field are not penalised for a zero they share; angles are compared absolutely.
"""
import numpy as np
import pytest

from hydrotheory.physics import dipole as fields, geometry, sensing
from hydrotheory.symbolic import codegen

N = 1000
TOL = 1e-12


@pytest.fixture(scope="module")
def configs():
    rng = np.random.default_rng(20220223)
    R = np.exp(rng.uniform(np.log(0.02), np.log(10.0), N))
    phi, th_src, th_obs = rng.uniform(-np.pi, np.pi, (3, N))
    D = rng.choice([-1.0, 1.0], N) * rng.uniform(0.005, 0.1, N)
    x_src, y_src = rng.uniform(-5, 5, (2, N))
    x_obs, y_obs = x_src + R * np.cos(phi), y_src + R * np.sin(phi)
    return dict(R=R, dx=R * np.cos(phi), dy=R * np.sin(phi), th_src=th_src, th_obs=th_obs, D=D,
                x_src=x_src, y_src=y_src, x_obs=x_obs, y_obs=y_obs)


def _worst(kernel, derived, scale, cfg, args):
    err = 0.0
    for i in range(N):
        a = np.atleast_1d(kernel(*(float(cfg[k][i]) for k in args)))
        b = np.atleast_1d(derived(*(float(cfg[k][i]) for k in args)))
        err = max(err, np.max(np.abs(a - b)) / scale[i])
    return err


@pytest.mark.parametrize("name, power", [("dipole_velocity", 1), ("dipole_vorticity", 2),
                                         ("dipole_gradient", 2)])
def test_field_kernels(configs, name, power):
    scale = np.abs(configs["D"]) / configs["R"] ** power
    err = _worst(getattr(fields, name), getattr(codegen, name), scale, configs,
                 ("dx", "dy", "th_src", "D"))
    assert err <= TOL


def test_frame_cues_kernel(configs):
    args = ("x_obs", "y_obs", "th_obs", "x_src", "y_src", "th_src", "D")
    scale = np.abs(configs["D"]) / configs["R"] ** 2
    assert _worst(sensing.frame_cues, codegen.frame_cues, scale, configs, args) <= TOL


def test_frame_cues_kernel_against_closed_forms(configs):
    """Eqs. (3)-(5) in R, bearing and relative heading, with the geometry kernels' angles."""
    c = configs
    err = 0.0
    for i in range(N):
        obs = (c["x_obs"][i], c["y_obs"][i], c["th_obs"][i])
        kern = sensing.frame_cues(*obs, c["x_src"][i], c["y_src"][i], c["th_src"][i], c["D"][i])
        Phi = geometry.bearing_angle(*obs, c["x_src"][i], c["y_src"][i])
        Theta = geometry.relative_heading(c["th_obs"][i], c["th_src"][i])
        ref = codegen.closed_form_cues(c["R"][i], Phi, Theta, c["D"][i])
        err = max(err, np.max(np.abs(np.subtract(kern, ref))) * c["R"][i] ** 2 / abs(c["D"][i]))
    assert err <= TOL


def test_observables_kernel(configs):
    c = configs
    for i in range(N):
        cue = sensing.frame_cues(c["x_obs"][i], c["y_obs"][i], c["th_obs"][i], c["x_src"][i],
                                 c["y_src"][i], c["th_src"][i], c["D"][i])
        w1, r1, g1 = sensing.observables(*cue)
        w2, r2, g2 = codegen.observables(*cue)
        assert abs(w1 - w2) <= TOL * abs(w2) and abs(r1 - r2) <= TOL * r2
        assert abs(np.angle(np.exp(1j * (g1 - g2)))) <= TOL


def test_angle_kernels(configs):
    c = configs
    for i in range(N):
        obs = (c["x_obs"][i], c["y_obs"][i], c["th_obs"][i])
        b1 = geometry.bearing_angle(*obs, c["x_src"][i], c["y_src"][i])
        b2 = codegen.bearing_angle(*obs, c["x_src"][i], c["y_src"][i])
        h1 = geometry.relative_heading(c["th_obs"][i], c["th_src"][i])
        h2 = codegen.relative_heading(c["th_obs"][i], c["th_src"][i])
        assert -np.pi < b1 <= np.pi and -np.pi < h1 <= np.pi
        assert abs(b1 - b2) <= TOL and abs(h1 - h2) <= TOL
