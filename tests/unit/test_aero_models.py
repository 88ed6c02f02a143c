"""Strip models: factory, steady states, and complex-step Jacobians = central differences.

The aeroelastic coupling takes every Jacobian (d/d states and d/d inputs) by complex step, so
each model function must be analytic in all of its arguments."""

from __future__ import annotations

import math

import numpy as np
import pytest

from flexwing.aero.models import IndicialConstants, StripInput, make_model, sqrt_reg
from flexwing.errors import InputError

MODELS = ("steady", "quasi-steady", "wagner", "riso")
FIELDS = ("U", "b", "alpha_34", "theta_dot", "theta_geo")


def strips(alpha_deg, *, U=30.0, b=0.25):
    a = np.radians(np.asarray(alpha_deg, dtype=float))
    n = a.size
    rng = np.random.default_rng(1)
    return StripInput(U=np.full(n, U) + rng.uniform(-3, 3, n), b=np.full(n, b), alpha_34=a,
                      theta_dot=rng.uniform(-2.0, 2.0, n), theta_geo=a - rng.uniform(-0.02, 0.02, n))


def test_factory_names_states_and_defaults():
    for name, n in zip(MODELS, (0, 0, 2, 4)):
        m = make_model(name, "naca6315")
        assert m.n_states == n and m.name == name
    c = make_model("riso", "naca6315").constants
    assert (c.A1, c.A2, c.b1, c.b2, c.tau_p, c.tau_f) == (0.165, 0.335, 0.0455, 0.3, 1.7, 3.0)
    assert c.pitch_rate_moment == pytest.approx(math.pi / 2)
    m = make_model("riso", "naca6315", tau_f=2.5, A1=0.2, pitch_rate_moment=math.pi / 4)
    assert (m.constants.tau_f, m.constants.A1) == (2.5, 0.2)


@pytest.mark.parametrize("kwargs,key", [
    ({"name": "riso2"}, "aero.model"),
    ({"name": "riso", "tauf": 3.0}, "aero.tauf"),
    ({"name": "riso", "tau_f": -1.0}, "aero.tau_f"),
    ({"name": "wagner", "A1": 0.7}, "aero.A1"),
    ({"name": "wagner", "b1": "fast"}, "aero.b1"),
])
def test_factory_errors(kwargs, key):
    name = kwargs.pop("name")
    with pytest.raises(InputError) as info:
        make_model(name, "naca6315", **kwargs)
    assert info.value.key == key


def test_riso_on_the_flat_plate_is_allowed_and_attached():
    m = make_model("riso", "flat_plate")
    inp = strips([5.0, 20.0])
    x = m.steady_state(inp)
    assert np.allclose(x[:, 3], 1.0)


@pytest.mark.parametrize("name", MODELS)
@pytest.mark.parametrize("airfoil", ["naca6315", "naca0012", "flat_plate"])
def test_steady_state_is_a_fixed_point(name, airfoil):
    m = make_model(name, airfoil)
    inp = strips([-8.0, 3.0, 12.0, 18.0, 30.0, 75.0, 170.0])
    x = m.steady_state(inp)
    assert x.shape == (7, m.n_states)
    assert np.max(np.abs(m.state_derivative(x, inp)), initial=0.0) < 1e-12


@pytest.mark.parametrize("airfoil", ["naca6315", "naca0012"])
def test_riso_steady_state_reproduces_the_polar(airfoil):
    """At rest (theta_dot = 0, theta_geo = alpha_34) the riso coefficients are the static polar."""
    m = make_model("riso", airfoil)
    a = np.radians(np.linspace(-179.0, 179.0, 359))
    inp = StripInput(U=np.full(a.size, 20.0), b=np.full(a.size, 0.3), alpha_34=a,
                     theta_dot=np.zeros(a.size), theta_geo=a)
    CL, CD, CM = m.coefficients(m.steady_state(inp), inp)
    p = m.polar
    assert np.max(np.abs(CL - p.cl(a))) < 1e-9
    assert np.max(np.abs(CD - p.cd(a))) < 1e-9
    assert np.max(np.abs(CM - p.cm(a))) < 1e-9


def _evaluate(m, x, inp):
    dx = m.state_derivative(x, inp)
    return np.concatenate([np.ravel(dx), np.concatenate(m.coefficients(x, inp))])


def _jacobians(m, x, inp, what):
    """(complex-step, central-difference) Jacobians of [dx/dt; CL; CD; CM] w.r.t. ``what``."""
    h = 1e-30
    if what == "x":
        cols = [(j, None) for j in range(m.n_states)]
    else:
        cols = [(None, f) for f in FIELDS]
    cs, fd = [], []
    for j, f in cols:
        if j is not None:
            base = x[:, j]
            e = 1e-7 * max(1.0, np.max(np.abs(base)))

            def at(d, j=j):
                xx = x.astype(np.result_type(x, d))
                xx[:, j] = xx[:, j] + d
                return _evaluate(m, xx, inp)
        else:
            base = getattr(inp, f)
            e = 1e-7 * max(1.0, np.max(np.abs(base)))

            def at(d, f=f):
                kw = {k: getattr(inp, k) for k in FIELDS}
                kw[f] = kw[f] + d
                return _evaluate(m, x, StripInput(**kw))
        cs.append(at(1j * h).imag / h)
        fd.append((at(e) - at(-e)) / (2 * e))
    return np.array(cs).T, np.array(fd).T


@pytest.mark.parametrize("name", MODELS)
@pytest.mark.parametrize("regime,alpha_deg", [("attached", [2.3, -4.1, 6.7]), ("stalled", [13.3, 17.9, 24.6]),
                                              ("deep stall", [41.3, -33.7, 95.2])])
def test_complex_step_jacobians_equal_central_differences(name, regime, alpha_deg):
    """rtol 1e-6: central differences with step 1e-7 have truncation error ~ h^2 C''' and rounding
    ~ eps/h ~ 1e-9; the angles keep the stencil inside one interval of the fine polar grid."""
    m = make_model(name, "naca6315")
    inp = strips(alpha_deg)
    x = m.steady_state(inp)
    if m.n_states:
        rng = np.random.default_rng(7)
        x = x + 0.02 * rng.standard_normal(x.shape)  # off the fixed point
        if m.n_states == 4:
            x[:, 3] = np.clip(m.steady_state(inp)[:, 3] + 0.1, 0.05, 0.95)
    for what in (["x"] if m.n_states else []) + ["inputs"]:
        cs, fd = _jacobians(m, x, inp, what)
        assert np.isfinite(cs).all()
        scale = 1.0 + np.max(np.abs(fd))
        np.testing.assert_allclose(cs, fd, rtol=1e-6, atol=1e-8 * scale, err_msg=f"{name} {regime} d/d{what}")


def test_models_return_complex_for_complex_inputs():
    for name in MODELS:
        m = make_model(name, "naca6315")
        inp = strips([5.0, 15.0])
        kw = {k: getattr(inp, k) + 0j for k in FIELDS}
        x = m.steady_state(inp) + 0j
        CL, CD, CM = m.coefficients(x, StripInput(**kw))
        assert all(np.iscomplexobj(c) and c.shape == (2,) for c in (CL, CD, CM))


def test_regularised_sqrt_is_C1_and_close_to_sqrt():
    """sqrt continued below 1e-6 by a quadratic: value and slope match at the joint, the
    difference stays below 2e-4 (documented in the module)."""
    e = 1e-6
    x = np.array([e * (1 - 1e-9), e * (1 + 1e-9)])
    assert np.allclose(sqrt_reg(x), np.sqrt(x), rtol=1e-8)
    d = sqrt_reg(x + 1e-30j).imag / 1e-30
    assert np.allclose(d, 0.5 / np.sqrt(x), rtol=1e-6)
    xs = np.linspace(0, e, 1001)
    assert np.max(np.abs(sqrt_reg(xs) - np.sqrt(xs))) < 2e-4
    assert np.isfinite(sqrt_reg(np.array([-1e-4, 0.0]) + 1e-30j).imag).all()


def test_constants_dataclass_validates():
    with pytest.raises(InputError):
        IndicialConstants(b2=0.0)
    with pytest.raises(InputError):
        IndicialConstants(tau_p=float("nan"))
