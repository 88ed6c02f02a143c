"""Periodic orbits by shooting and their continuation (flexwing.solvers.periodic) on systems with
known answers.

1. The Hopf normal form with a quintic term, z' = (lam + i w) z + (a + i c)|z|^2 z + b |z|^4 z, with
   a stable direction w' = -k w + |z|^2 and seen through a nonlinear change of coordinates (so
   that the orbits are not circles in the solver's variables).  Exactly: orbits where
   lam + a r^2 + b r^4 = 0, period 2 pi / (w + c r^2), non-trivial Floquet multipliers
   exp(T (2 a r^2 + 4 b r^4)) and exp(-k T); for a = -1, b = 0 a supercritical Hopf point, for
   a = 1, b = -1 a subcritical one with a fold (cyclic saddle-node) at lam = a^2 / 4b = -1/4,
   r^2 = -a / 2b = 1/2.  Issue acceptance: branch within 0.5 %, fold within 0.5 %, the kind right;
   asserted far tighter (the integrator's tolerance, 1e-12).
2. Period doubling and Neimark-Sacker points, where the orbit stays put and a transversal pair
   of multipliers moves: a circle orbit with a half-twisting stable bundle (multipliers
   -exp(T(lam - k)) and -exp(-kappa T): period doubling at lam = k exactly), and with a second
   oscillator z2' = (lam - k|z1|^2 + i w2) z2 - |z2|^2 z2 (multipliers exp(T(lam - k mu +- i w2)):
   a torus at lam = k mu exactly).
3. A pitch-plunge section on springs with a cubic (and quintic) pitch stiffness and quasi-steady
   strip lift (Hodges & Pierce, *Introduction to Structural Dynamics and Aeroelasticity*, 2nd ed.,
   §5.3 parameters: a = -1/5, x_theta = 1/10, mu = 20, r^2 = 6/25, omega_h/omega_theta = 2/5,
   1 % structural damping).  The Hopf point is the linear flutter speed; near it the branch is
   lam - lam_H = c A^2 with c = -Re(g21) / (8 |q_theta|^2 dsigma/dlam) from the centre-manifold
   reduction (Kuznetsov, *Elements of Applied Bifurcation Theory*, 3rd ed., eq. 3.20: with no
   quadratic terms the cubic coefficient of the normal form is g21/2, g21 = <p, C(q, q, qbar)>),
   computed here independently of the shooting code.  Hardening (beta3 = 3): supercritical,
   within 0.5 %; softening with a quintic stop (beta3 = -3, beta5 = 50): subcritical with a fold,
   and time integration at a speed between the fold and the flutter speed decays from inside the
   unstable orbit and settles on the stable one (amplitude within 0.5 %) from outside it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from flexwing.solvers.continuation import FOLD, ContinuationOptions, Point, follow
from flexwing.solvers.periodic import (
    NEIMARK_SACKER, PERIOD_DOUBLING, SUBCRITICAL, SUPERCRITICAL, Floquet, ODEFlow, PeriodicOrbits, hopf_kind,
    hopf_start,
)

H = 1e-30


def cs_jacobian(f, x, lam):
    n = x.size
    J = np.empty((n, n))
    for j in range(n):
        d = np.zeros(n, complex)
        d[j] = 1j * H
        J[:, j] = f(x + d, lam).imag / H
    return J


def ode_flow(f, n, amplitude=None, **kw):
    return ODEFlow(f, lambda x, lam: cs_jacobian(f, np.asarray(x, float), lam),
                   lambda x, lam: f(np.asarray(x, complex), lam + 1j * H).imag / H, size=n, amplitude=amplitude,
                   **kw)


# ---- 1. the Hopf normal form ----------------------------------------------------------------------
OMEGA, C_FREQ, KAPPA, EPS, DELTA = 2.0, 0.3, 1.5, 0.4, 0.3


def normal_form(a, b):
    def g_inv(X):  # from the solver's variables back to the normal form's (x, y, w)
        x = X[0]
        y = X[1] - EPS * x * x
        return x, y, X[2] - DELTA * y * y

    def f(X, lam):
        x, y, w = g_inv(X)
        r2 = x * x + y * y
        g, h = lam + a * r2 + b * r2 * r2, OMEGA + C_FREQ * r2
        F = (g * x - h * y, h * x + g * y, -KAPPA * w + r2)
        # X = (x, y + EPS x^2, w + DELTA y^2): X' = Dg F
        return np.array([F[0], F[1] + 2 * EPS * x * F[0], F[2] + 2 * DELTA * y * F[1]])

    def radius(t, X):
        Z = np.array([g_inv(x) for x in X])
        return float(np.mean(np.hypot(Z[:, 0], Z[:, 1])))

    return ode_flow(f, 3, radius, rtol=1e-12, atol=1e-13, samples=64)


def run_normal_form(a, b, **options):
    fm = normal_form(a, b)
    start, ref = hopf_start(np.zeros(3), 0.0, OMEGA, np.array([1.0, -1j, 0.0]) / math.sqrt(2), period_weight=1.0)
    problem = PeriodicOrbits(fm, reference=ref, period_weight=1.0, min_amplitude=1e-4)
    opt = ContinuationOptions(**dict(dict(step=0.02, max_step=0.15, max_points=30, tolerance=1e-10,
                                          bounds=(-1.0, 0.3), refine_tolerance=1e-9), **options))
    return follow(problem, start, options=opt)


def check_exact(points, a, b):
    for p in points:
        r = p.data.amplitude
        r2 = r * r
        assert abs(p.lam + a * r2 + b * r2 * r2) < 1e-9  # on lam + a r^2 + b r^4 = 0
        T = p.u[-1]
        assert T == pytest.approx(2 * math.pi / (OMEGA + C_FREQ * r2), rel=1e-9)
        mu = np.sort(np.abs(p.data.floquet.multipliers))[::-1]
        exact = np.sort([math.exp(T * (2 * a * r2 + 4 * b * r2 * r2)), math.exp(-KAPPA * T)])[::-1]
        assert mu == pytest.approx(exact, rel=1e-7, abs=1e-9)
        assert abs(p.data.floquet.trivial - 1.0) < 1e-8


@pytest.fixture(scope="module")
def supercritical():
    return run_normal_form(-1.0, 0.0)


@pytest.fixture(scope="module")
def subcritical():
    return run_normal_form(1.0, -1.0)


def test_supercritical_normal_form_branch_is_exact(supercritical):
    br = supercritical
    orbits = br.points[1:]
    assert br.end == "parameter-bound" and len(orbits) >= 8
    check_exact(orbits, -1.0, 0.0)
    assert all(p.data.stable for p in orbits)
    kind, c = hopf_kind(0.0, [p.lam for p in orbits[:2]], [p.data.amplitude for p in orbits[:2]], 1.0)
    assert kind == SUPERCRITICAL and c == pytest.approx(1.0, rel=1e-6)  # lam = r^2
    assert not any(s.kind == FOLD for s in br.special)


def test_subcritical_normal_form_branch_folds_exactly(subcritical):
    br = subcritical
    orbits = br.points[1:]
    check_exact(orbits, 1.0, -1.0)
    folds = [s for s in br.special if s.kind == FOLD]
    assert len(folds) == 1 and folds[0].refined
    fold = folds[0].point
    assert fold.lam == pytest.approx(-0.25, abs=1e-9)
    assert fold.data.amplitude ** 2 == pytest.approx(0.5, abs=1e-4)  # flat: r is O(sqrt) of lam's error
    kind, _ = hopf_kind(0.0, [p.lam for p in orbits[:2]], [p.data.amplitude for p in orbits[:2]], 1.0)
    assert kind == SUBCRITICAL
    inner = [p for p in orbits if p.data.amplitude ** 2 < 0.5 - 1e-3]
    outer = [p for p in orbits if p.data.amplitude ** 2 > 0.5 + 1e-3]
    assert inner and outer
    assert not any(p.data.stable for p in inner)  # between the Hopf point and the fold: unstable
    assert all(p.data.stable for p in outer)  # beyond the fold: stable


# ---- 2. period doubling and a torus ---------------------------------------------------------------
W1, MU1 = 1.0, 1.0


def circle_with(extra, n_extra):
    """z1' = (MU1 + i W1) z1 - |z1|^2 z1 (an orbit r1 = 1, T = 2 pi), and extra(z1, w, lam)."""

    def f(X, lam):
        x, y = X[0], X[1]
        r2 = x * x + y * y
        head = [(MU1 - r2) * x - W1 * y, W1 * x + (MU1 - r2) * y]
        return np.concatenate((head, extra(x, y, X[2:], lam)))

    return ode_flow(f, 2 + n_extra, lambda t, X: float(np.max(np.ptp(X, axis=0))) / 2, rtol=1e-12, atol=1e-13,
                    samples=32)


def follow_circle(fm, lam0, lam1, stop):
    x0 = np.zeros(fm.size)
    x0[0] = 1.0
    u0 = np.concatenate((x0, [2 * math.pi]))
    problem = PeriodicOrbits(fm, reference=(x0, fm.f(x0, lam0)), period_weight=1.0)
    opt = ContinuationOptions(step=0.05, max_step=0.1, max_points=40, tolerance=1e-10, bounds=(lam0, lam1),
                              refine_tolerance=1e-10, stop_at=(stop,))
    return follow(problem, Point(u0, lam0, np.zeros(0)), options=opt, direction=1.0)


def test_a_real_multiplier_through_minus_one_is_a_period_doubling():
    K, KAP = 0.3, 0.5

    def half_twist(x, y, w, lam):  # w = R(theta/2) diag(lam - K, -KAP) R(theta/2)^T w + (W1/2) J w
        r = np.sqrt(x * x + y * y)
        c, s = x / r, y / r
        p, m = 0.5 * (lam - K - KAP), 0.5 * (lam - K + KAP)
        S = np.array([[p + m * c, m * s], [m * s, p - m * c]])
        return S @ w + 0.5 * W1 * np.array([-w[1], w[0]])

    br = follow_circle(circle_with(half_twist, 2), 0.0, 0.6, PERIOD_DOUBLING)
    assert br.end == PERIOD_DOUBLING
    sp = br.special[-1]
    assert sp.kind == PERIOD_DOUBLING and sp.refined
    assert sp.point.lam == pytest.approx(K, abs=1e-8)
    mu = sp.point.data.floquet.multipliers
    assert np.min(np.abs(mu + 1.0)) < 1e-6
    before = br.points[1].data.floquet.multipliers  # the circle's exp(-2 MU1 T) and, real and negative,
    negative = np.sort(before.real[before.real < 0])  # -exp(T (lam - K)) and -exp(-KAP T)
    assert negative == pytest.approx(np.sort([-math.exp(2 * math.pi * (br.points[1].lam - K)),
                                              -math.exp(-2 * math.pi * KAP)]), rel=1e-7)


def test_a_complex_pair_through_the_unit_circle_is_a_torus():
    K, W2 = 0.4, 1.7  # W2 / W1 irrational enough: the pair is not real

    def second(x, y, z, lam):
        r2, q2 = x * x + y * y, z[0] ** 2 + z[1] ** 2
        g = lam - K * r2 - q2
        return np.array([g * z[0] - W2 * z[1], W2 * z[0] + g * z[1]])

    br = follow_circle(circle_with(second, 2), 0.0, 0.8, NEIMARK_SACKER)
    assert br.end == NEIMARK_SACKER
    sp = br.special[-1]
    assert sp.point.lam == pytest.approx(K * MU1, abs=1e-8)
    mu = sp.point.data.floquet.multipliers
    pair = mu[np.abs(mu.imag) > 1e-6]
    assert np.allclose(np.abs(pair), 1.0, atol=1e-6)
    assert math.cos(np.angle(pair[0])) == pytest.approx(math.cos(W2 * 2 * math.pi), abs=1e-6)  # exp(+-i W2 T)


def test_test_functions_do_not_fire_where_two_real_multipliers_meet_inside_the_circle():
    inside_real = Floquet(np.array([0.9, 0.5, 0.2]), 1.0)
    inside_pair = Floquet(np.array([0.7 + 0.1j, 0.7 - 0.1j, 0.2]), 1.0)
    assert inside_real.neimark_sacker() < 0 and inside_pair.neimark_sacker() < 0
    assert inside_real.period_doubling() > 0 and Floquet(np.array([-0.9]), 1.0).period_doubling() > 0
    assert Floquet(np.array([-1.1]), 1.0).period_doubling() < 0
    assert Floquet(np.array([1.05 + 0.3j, 1.05 - 0.3j]), 1.0).neimark_sacker() > 0
    assert not Floquet(np.array([1.2, 0.5]), 1.0).stable and Floquet(np.array([0.99]), 1.0).stable


# ---- 3. a pitch-plunge section with a nonlinear pitch spring ----------------------------------------
A_EA, X_TH, MASS, R2, SIGMA, ZETA = -0.2, 0.1, 20.0, 0.24, 0.4, 0.01
MM = np.array([[1.0, X_TH], [X_TH, R2]])
MM_INV = np.linalg.inv(MM)


def section(beta3, beta5=0.0):
    """x = [xi, theta, xi', theta'] (plunge over the half chord, pitch), time in 1/omega_theta,
    lam = U / (b omega_theta); quasi-steady lift 2 pi (theta + xi'/U) at the quarter chord."""

    def f(X, lam):
        xi, th, dxi, dth = X
        c = 2.0 / MASS * lam * lam
        alpha = th + dxi / lam
        spring = th + beta3 * th ** 3 + beta5 * th ** 5
        rhs = np.array([-SIGMA ** 2 * xi - 2 * ZETA * SIGMA * dxi - c * alpha,
                        -R2 * spring - 2 * ZETA * R2 * dth + (0.5 + A_EA) * c * alpha])
        return np.concatenate(([dxi, dth], MM_INV @ rhs))

    return f


def linear_hopf(f):
    def growth(lam):
        w = np.linalg.eigvals(cs_jacobian(f, np.zeros(4), lam))
        return float(w.real.max())

    lam_h = brentq(growth, 1.0, 1.25, xtol=1e-14)
    d = 1e-6
    slope = (growth(lam_h + d) - growth(lam_h - d)) / (2 * d)
    A = cs_jacobian(f, np.zeros(4), lam_h)
    w, V = np.linalg.eig(A)
    k = int(np.argmax(w.imag))
    wl, U = np.linalg.eig(A.T)
    p = U[:, int(np.argmin(np.abs(wl - w[k].conj())))]  # A^T p = conj(i omega) p
    q = V[:, k]
    p = p / np.conj(p.conj() @ q)  # <p, q> = p^H q = 1
    return lam_h, w[k].imag, q, p, slope


def centre_manifold_curvature(beta3, lam_h, q, p, slope):
    """c in lam - lam_H = c A_theta^2 from g21 = <p, C(q, q, qbar)> (no quadratic terms)."""
    C = np.zeros(4, complex)  # C(x, y, z) = d^3 f: only the pitch spring, -6 r^2 beta3 x_th y_th z_th
    C[2:] = MM_INV @ np.array([0.0, -6.0 * R2 * beta3 * q[1] * q[1] * np.conj(q[1])])
    g21 = p.conj() @ C
    return -g21.real / (8.0 * abs(q[1]) ** 2 * slope)


def pitch_amplitude(t, X):
    return 0.5 * float(np.ptp(X[:, 1]))


def run_section(beta3, beta5=0.0, max_points=12, bounds=(0.8, 1.3), step=0.005, max_step=0.05):
    f = section(beta3, beta5)
    lam_h, omega, q, p, slope = linear_hopf(f)
    fm = ode_flow(f, 4, pitch_amplitude, rtol=1e-12, atol=1e-13, samples=512)
    start, ref = hopf_start(np.zeros(4), lam_h, omega, q, period_weight=(omega / (2 * math.pi)) ** 2)
    problem = PeriodicOrbits(fm, reference=ref, period_weight=(omega / (2 * math.pi)) ** 2, min_amplitude=1e-5)
    opt = ContinuationOptions(step=step, max_step=max_step, max_points=max_points, tolerance=1e-10,
                              bounds=bounds, refine_tolerance=1e-8, lam_weight=1.0)
    return f, follow(problem, start, options=opt), (lam_h, omega, q, p, slope)


@pytest.fixture(scope="module")
def hardening():
    return run_section(3.0, max_points=8, step=0.004, max_step=0.01)


def test_pitch_plunge_hopf_point_is_the_linear_flutter_speed_and_supercritical(hardening):
    f, br, (lam_h, omega, q, p, slope) = hardening
    assert 1.0 < lam_h < 1.25 and slope > 0  # flutter of the pitch-dominated mode
    orbits = br.points[1:]
    assert len(orbits) >= 4
    A = np.array([o.data.amplitude for o in orbits])
    lams = np.array([o.lam for o in orbits])
    kind, c = hopf_kind(lam_h, lams[:4], A[:4], slope)
    assert kind == SUPERCRITICAL
    assert all(o.data.stable for o in orbits)
    # the shooting's first orbits against the centre-manifold curvature (acceptance: 0.5 %); the fit
    # lam - lam_H = c A^2 + d A^4 over the first four orbits (A up to about 0.03 rad) has
    # truncation error well below that
    c_cm = centre_manifold_curvature(3.0, lam_h, q, p, slope)
    assert c == pytest.approx(c_cm, rel=5e-3)
    # and the period tends to the flutter period
    assert orbits[0].u[-1] == pytest.approx(2 * math.pi / omega, rel=1e-3)


def test_pitch_plunge_stable_cycle_agrees_with_time_integration(hardening):
    f, br, _ = hardening
    o = br.points[-1]
    lam, T = o.lam, o.u[-1]
    mu = o.data.floquet.multipliers
    m = float(mu[np.argmax(np.abs(mu))].real)  # the slowest (real) non-trivial multiplier

    def march(x0, periods):
        sol = solve_ivp(lambda t, x: f(x, lam), (0, periods * T), x0, method="DOP853", rtol=1e-11, atol=1e-13,
                        dense_output=True)
        return sol.sol

    # from the orbit's start: back to it after every period (a true periodic solution)
    path = march(np.array(o.u[:-1]), 20)
    assert np.abs(path(20 * T) - o.u[:-1]).max() < 1e-7
    # from 5 % outside: onto the cycle, the deviation shrinking as m^k (its Floquet multiplier)
    path = march(1.05 * np.array(o.u[:-1]), 160)

    def deviation(k):
        th = path(np.linspace(k * T, (k + 1) * T, 2001))[1]
        return 0.5 * np.ptp(th) - o.data.amplitude

    d40, d140 = deviation(40), deviation(140)
    assert d40 > 0 and d140 > 0
    assert d140 / d40 == pytest.approx(m ** 100, rel=0.05)


def test_pitch_plunge_softening_spring_is_subcritical_with_a_fold_and_the_unstable_cycle_is_a_threshold():
    f, br, (lam_h, *_rest) = run_section(-3.0, 50.0, max_points=40, bounds=(0.5, 1.3), step=0.004, max_step=0.02)
    orbits = br.points[1:]
    kind, _ = hopf_kind(lam_h, [o.lam for o in orbits[:3]], [o.data.amplitude for o in orbits[:3]],
                        (lambda lh, om, q, p, s: s)(*linear_hopf(f)))
    assert kind == SUBCRITICAL
    folds = [s for s in br.special if s.kind == FOLD]
    assert folds and folds[0].point.lam < lam_h
    lam_f = folds[0].point.lam
    # at a speed between the fold and the flutter speed: the unstable and the stable orbit
    lam = 0.5 * (lam_f + lam_h)
    inner = [o for o in orbits if o.data.amplitude < folds[0].point.data.amplitude]
    outer = [o for o in orbits if o.data.amplitude > folds[0].point.data.amplitude]
    assert not any(o.data.stable for o in inner) and all(o.data.stable for o in outer)

    def amplitude_at(group):
        pts = sorted(group, key=lambda o: o.lam)
        ls = np.array([o.lam for o in pts])
        i = int(np.searchsorted(ls, lam))
        a, b = pts[i - 1], pts[i]
        s = (lam - a.lam) / (b.lam - a.lam)
        return a, (1 - s) * a.data.amplitude + s * b.data.amplitude

    o_in, A_in = amplitude_at(inner)
    _, A_out = amplitude_at(outer)
    T = o_in.u[-1]

    def march(scale, periods):  # from the unstable orbit's start, scaled in or out
        x0 = np.array(o_in.u[:-1]) * scale * A_in / o_in.data.amplitude
        sol = solve_ivp(lambda t, x: f(x, lam), (0, periods * T), x0, method="DOP853", rtol=1e-10, atol=1e-12,
                        dense_output=True)
        return 0.5 * np.ptp(sol.sol(np.linspace((periods - 2) * T, periods * T, 4001))[1])

    # just inside: decays towards the equilibrium (its damping there is only about 1e-3 of critical,
    # so slowly); just outside: grows onto the stable cycle (multiplier about 0.95 per period)
    assert march(0.95, 400) < 0.5 * A_in
    assert march(1.05, 400) == pytest.approx(A_out, rel=5e-3)
