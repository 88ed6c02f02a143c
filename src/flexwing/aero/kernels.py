"""Compiled kernels of the strips (numba): strip kinematics, the loads on the nodes, the polar
look-ups and the Wagner and Risø models, for real and complex (complex-step) arguments.

The formulas and symbols are those of the numpy reference (:mod:`flexwing.aero.strips`,
:mod:`flexwing.aero.models`, :mod:`flexwing.aero.polar`, :mod:`flexwing.aero.cubic`), in the same
order of operations:

- kinematics: ``e1, e2, e3`` the columns of the midpoint frame ``Lambda_m`` (``e1, e2`` times
  ``chord_sign``), ``V_rel = U e_x + gust - v_m - omega_m x (a_34 e1)``, ``u_c = V_rel . e1``,
  ``u_n = V_rel . e3``, ``U_r = sqrt(u_c^2 + u_n^2)``, ``alpha_34 = atan2(u_n, u_c)``,
  ``theta_dot = omega_m . e2``, ``d = (u_c e1 + u_n e3) / U_r``, ``l = d x e2``, ``q = rho U_r^2 / 2``;
- loads: ``F = q c (CL l + CD d)``, ``M = q c^2 CM e2 + (a_ac e1) x F``, half of ``[F, M] L0`` at
  each node of the strip's element;
- the Risø states and coefficients of :class:`flexwing.aero.models.RisoDynamicStall` and the
  Wagner ones of :class:`flexwing.aero.models.Wagner`, with the polar's piecewise cubics
  evaluated as :class:`flexwing.aero.cubic.HermiteCurves` does (interval from the real part,
  Horner in the full argument).

Arrays carry one leading batch axis; the models work on flat batches of strips.
"""

from __future__ import annotations

import math

import numpy as np
from numba import types
from numba.extending import overload

from flexwing import compiled
from flexwing.compiled import jit

TWO_PI = 2.0 * math.pi


def atan2_cs(y, x):
    """arctan2 of real parts plus the complex-step derivative in the imaginary part."""
    return math.atan2(y, x)


@overload(atan2_cs)
def _atan2_cs(y, x):
    if isinstance(y, types.Complex) or isinstance(x, types.Complex):
        def impl(y, x):
            r2 = x.real ** 2 + y.real ** 2
            return complex(math.atan2(y.real, x.real), (x.real * y.imag - y.real * x.imag) / r2)
        return impl

    def impl(y, x):
        return math.atan2(y, x)
    return impl


# ---- strip kinematics and loads -------------------------------------------------------------------
@jit
def strip_one(L, sg, a34, a_ac, speed, rho, G0, G1, G2, has_gust, moving, vm0, vm1, vm2, wm0, wm1, wm2,
              d, l, RA, E2):
    """One strip in its element's midpoint frame ``L``: fills d, l, r_ac, e2 (3,) and returns
    (U_r, alpha_34, theta_dot, q); (vm, wm) the midpoint's velocity and angular velocity."""
    e10, e11, e12 = sg * L[0, 0], sg * L[1, 0], sg * L[2, 0]
    e20, e21, e22 = sg * L[0, 1], sg * L[1, 1], sg * L[2, 1]
    e30, e31, e32 = L[0, 2], L[1, 2], L[2, 2]
    V0, V1, V2 = speed + 0.0 * e10, 0.0 * e10, 0.0 * e10
    if has_gust:
        V0 = V0 + G0
        V1 = V1 + G1
        V2 = V2 + G2
    td = 0.0 * e10
    if moving:
        r0, r1, r2 = a34 * e10, a34 * e11, a34 * e12
        V0 = V0 - (vm0 + (wm1 * r2 - wm2 * r1))
        V1 = V1 - (vm1 + (wm2 * r0 - wm0 * r2))
        V2 = V2 - (vm2 + (wm0 * r1 - wm1 * r0))
        td = wm0 * e20 + wm1 * e21 + wm2 * e22
    uc = V0 * e10 + V1 * e11 + V2 * e12
    un = V0 * e30 + V1 * e31 + V2 * e32
    Ur = np.sqrt(uc * uc + un * un)
    al = atan2_cs(un, uc)
    d0 = (uc * e10 + un * e30) / Ur
    d1 = (uc * e11 + un * e31) / Ur
    d2 = (uc * e12 + un * e32) / Ur
    d[0], d[1], d[2] = d0, d1, d2
    l[0] = d1 * e22 - d2 * e21
    l[1] = d2 * e20 - d0 * e22
    l[2] = d0 * e21 - d1 * e20
    RA[0], RA[1], RA[2] = a_ac * e10, a_ac * e11, a_ac * e12
    E2[0], E2[1], E2[2] = e20, e21, e22
    return Ur, al, td, 0.5 * rho * Ur * Ur


@jit
def strip_kinematics(Lm, x, v, w, moving, elem, n1, n2, sign, a34, a_ac, speed, rho, gust, has_gust):
    """(U_r, alpha_34, theta_dot, q (B, S); d, l, r_ac = a_ac e1, e2 (B, S, 3)) of every strip."""
    B = x.shape[0]
    S = elem.shape[0]
    dt = x.dtype
    U = np.empty((B, S), dt)
    al = np.empty((B, S), dt)
    th = np.empty((B, S), dt)
    q = np.empty((B, S), dt)
    d = np.empty((B, S, 3), dt)
    l = np.empty((B, S, 3), dt)
    RA = np.empty((B, S, 3), dt)
    E2 = np.empty((B, S, 3), dt)
    z = 0.0 * x[0, 0, 0]
    for k in range(B):
        for s in range(S):
            i, j = n1[s], n2[s]
            G0, G1, G2 = z, z, z
            if has_gust:
                G0, G1, G2 = gust[k, s, 0], gust[k, s, 1], gust[k, s, 2]
            vm0, vm1, vm2, wm0, wm1, wm2 = z, z, z, z, z, z
            if moving:
                vm0 = 0.5 * (v[k, i, 0] + v[k, j, 0])
                vm1 = 0.5 * (v[k, i, 1] + v[k, j, 1])
                vm2 = 0.5 * (v[k, i, 2] + v[k, j, 2])
                wm0 = 0.5 * (w[k, i, 0] + w[k, j, 0])
                wm1 = 0.5 * (w[k, i, 1] + w[k, j, 1])
                wm2 = 0.5 * (w[k, i, 2] + w[k, j, 2])
            Ur, a, td, qs = strip_one(Lm[k, elem[s]], sign[s], a34[s], a_ac[s], speed, rho, G0, G1, G2, has_gust,
                                      moving, vm0, vm1, vm2, wm0, wm1, wm2, d[k, s], l[k, s], RA[k, s], E2[k, s])
            U[k, s], al[k, s], th[k, s], q[k, s] = Ur, a, td, qs
    return U, al, th, q, d, l, RA, E2


@jit
def strip_load_one(q, l, d, r_ac, e2, cl, cd, cm, c, L0s, h):
    """The load of one strip at each node of its element, h (6,) = half of [F, M] L0."""
    qc = q * c
    F0 = qc * (cl * l[0] + cd * d[0])
    F1 = qc * (cl * l[1] + cd * d[1])
    F2 = qc * (cl * l[2] + cd * d[2])
    mq = q * c * c * cm
    r0, r1, r2 = r_ac[0], r_ac[1], r_ac[2]
    h[0], h[1], h[2] = F0, F1, F2
    h[3] = mq * e2[0] + (r1 * F2 - r2 * F1)
    h[4] = mq * e2[1] + (r2 * F0 - r0 * F2)
    h[5] = mq * e2[2] + (r0 * F1 - r1 * F0)
    for a in range(6):
        h[a] = 0.5 * h[a] * L0s


@jit
def strip_loads(q, l, d, r_ac, e2, CL, CD, CM, chord, L0, n1, n2, n_node):
    """Nodal loads (B, n_node, 6) of the strips' coefficients (B, S)."""
    B, S = q.shape[0], q.shape[1]
    f = np.zeros((B, n_node, 6), q.dtype)
    h = np.empty(6, q.dtype)
    for k in range(B):
        for s in range(S):
            strip_load_one(q[k, s], l[k, s], d[k, s], r_ac[k, s], e2[k, s], CL[k, s], CD[k, s], CM[k, s], chord[s],
                           L0[s], h)
            i, j = n1[s], n2[s]
            for a in range(6):
                f[k, i, a] += h[a]
                f[k, j, a] += h[a]
    return f


# ---- piecewise cubic Hermite curves (flexwing.aero.cubic.HermiteCurves) ------------------------
@jit
def curve(z, col, F, lut):
    """Curve ``col`` at z of the curves packed by :func:`_curve_arrays`: ``F`` = (mode 0 uniform /
    1 table / 2 search, bin scale, period (nan: none), number of bins, n_x, n_int, n_col, n_next,
    x, coef (4, n_col, n_int), 1/h, the next knots, y (n_x, n_col), dy (n_x, n_col)) and ``lut``
    the table of mode 1 (two arrays, not ten: a call passes every array it takes)."""
    n_x, n_int, n_col, n_next = int(F[4]), int(F[5]), int(F[6]), int(F[7])
    o_c = 8 + n_x  # the offsets of coef, 1/h, the next knots, y and dy
    o_i = o_c + 4 * n_col * n_int
    o_n = o_i + n_int
    o_y = o_n + n_next
    o_d = o_y + n_x * n_col
    x0, x_last = F[8], F[8 + n_x - 1]
    if not math.isnan(F[2]):
        n_turns = math.floor((z.real - x0) / F[2])
        z = z - n_turns * F[2]
    zr = z.real
    mode = F[0]
    if mode == 0.0:
        b = int((zr - x0) * F[1])
        idx = min(max(b, 0), n_int - 1)
    elif mode == 1.0:
        b = int((zr - x0) * F[1])
        b = min(max(b, 0), int(F[3]) - 1)
        idx = lut[b]
        if zr >= F[o_n + idx]:
            idx += 1
    else:
        idx = min(max(np.searchsorted(F[8:8 + n_x], zr, side="right") - 1, 0), n_int - 1)
    t = (z - F[8 + idx]) * F[o_i + idx]
    k = o_c + col * n_int + idx
    s = n_col * n_int
    out = F[k] + t * (F[k + s] + t * (F[k + 2 * s] + t * F[k + 3 * s]))
    if math.isnan(F[2]):
        if zr < x0:
            out = F[o_y + col] + (z - x0) * F[o_d + col]
        elif zr > x_last:
            last = (n_x - 1) * n_col + col
            out = F[o_y + last] + (z - x_last) * F[o_d + last]
    return out


@jit
def separation(r):
    """(f_st, G, sqrt f_st) of r (flexwing.aero.polar.separation_from_r)."""
    rr = r.real
    if rr > 0.25 and rr < 1.0:
        sq = np.sqrt(r)
    else:
        sq = np.sqrt(r * 0.0 + min(max(rr, 0.25), 1.0))
    root_f = 2.0 * sq - 1.0
    f = root_f * root_f
    if rr <= 0.25:
        g = r
    else:
        g = (3.0 * sq - 1.0) / (4.0 * sq)
    return f, g, root_f


@jit
def sqrt_reg(x, eps):
    if x.real < eps:
        q = x / eps
        return math.sqrt(eps) * (1.5 * q - 0.5 * q * q)
    return np.sqrt(x)


# polar constants: pc = (alpha0, CLa, CD0, flat plate (1) or tabulated (0))
# model constants: mc = (A1, A2, b1, b2, tau_p, tau_f, pitch_rate_moment, sqrt_eps)
@jit
def riso_one(x0, x1, x2, x4, U, b, a, td, tg, steady, want_dX, want_C, Sf, Sj, Xf, Xj, pc, mc, Xo, dX):
    """The Risø model of one strip: its states (the steady ones with ``steady``, else x) into ``Xo``,
    their derivative into ``dX`` (4,) if asked, and (CL, CD, CM) (zeros if not asked)."""
    a0, CLa, CD0 = pc[0], pc[1], pc[2]
    A1, A2, b1, b2, tau_p, tau_f, kap, eps = mc[0], mc[1], mc[2], mc[3], mc[4], mc[5], mc[6], mc[7]
    if steady:
        T_u = b / U
        x3 = CLa * (a - a0) + math.pi * T_u * td
        r = curve(x3 / CLa + a0, 0, Sf, Sj) / CLa
        x4 = separation(r)[0]
        x0, x1, x2 = A1 * a, A2 * a, x3
    Xo[0], Xo[1], Xo[2], Xo[3] = x0, x1, x2, x4
    aE = a * (1.0 - A1 - A2) + x0 + x1
    if want_dX:
        rate = U / b
        dX[0] = b1 * rate * (A1 * a - x0)
        dX[1] = b2 * rate * (A2 * a - x1)
        CL_p = CLa * (aE - a0) + math.pi * td / rate
        dX[2] = (CL_p - x2) * (rate / tau_p)
        r = curve(x2 / CLa + a0, 0, Sf, Sj) / CLa
        dX[3] = (separation(r)[0] - x4) * (rate / tau_f)
    cl, cd, cm = 0.0 * aE, 0.0 * aE, 0.0 * aE
    if want_C:
        rt = curve(aE, 0, Sf, Sj)
        CD_st = curve(aE, 1, Sf, Sj)
        CM_st = curve(aE, 2, Sf, Sj)
        aw = aE - TWO_PI * math.floor((aE.real - (a0 - math.pi)) / TWO_PI)
        f_E, g, sE = separation(rt * (1.0 / CLa))
        CL_fs = CLa * (aw - a0) * g
        q = b / U * td
        cl = CLa * (aE - a0) * x4 + CL_fs * (1.0 - x4) + math.pi * q
        s4 = sqrt_reg(x4, eps)
        cd = (CD_st + (tg - aE) * cl
              + (CD_st - CD0) * (0.25 * (1.0 - s4) ** 2 - 0.25 * (1.0 - sE) ** 2))
        xs4 = curve(x4, 0, Xf, Xj)
        xsE = curve(f_E, 0, Xf, Xj)
        cm = CM_st + cl * (xs4 - xsE) - kap * q
    return cl, cd, cm


@jit
def riso(X, U, b, a34, td, tg, want, Sf, Sj, Xf, Xj, pc, mc):
    """Risø model on a flat batch of strips: want = (steady states, derivative, coefficients)
    -> (X_steady or X (N, 4), Xdot (N, 4), CL, CD, CM (N,)); X is ignored with ``want[0]``."""
    n = U.shape[0]
    dt = U.dtype
    Xo = np.empty((n, 4), dt)
    dX = np.empty((n, 4), dt)
    CL = np.empty(n, dt)
    CD = np.empty(n, dt)
    CM = np.empty(n, dt)
    z = 0.0 * U[0] if n else 0.0 * U.sum()
    for s in range(n):
        if want[0]:
            x0, x1, x2, x4 = z, z, z, z
        else:
            x0, x1, x2, x4 = X[s, 0], X[s, 1], X[s, 2], X[s, 3]
        cl, cd, cm = riso_one(x0, x1, x2, x4, U[s], b[s], a34[s], td[s], tg[s], want[0], want[1], want[2],
                              Sf, Sj, Xf, Xj, pc, mc, Xo[s], dX[s])
        if want[2]:
            CL[s], CD[s], CM[s] = cl, cd, cm
    return Xo, dX, CL, CD, CM


@jit
def wagner_one(x0, x1, U, b, a, td, tg, steady, want_dX, want_C, Sf, Sj, pc, mc, Xo, dX):
    """The Wagner model of one strip (see :func:`riso_one`), two states."""
    a0, CLa, flat = pc[0], pc[1], pc[3]
    A1, A2, b1, b2, kap = mc[0], mc[1], mc[2], mc[3], mc[6]
    if steady:
        x0, x1 = A1 * a, A2 * a
    Xo[0], Xo[1] = x0, x1
    if want_dX:
        rate = U / b
        dX[0] = b1 * rate * (A1 * a - x0)
        dX[1] = b2 * rate * (A2 * a - x1)
    cl, cd, cm = 0.0 * a, 0.0 * a, 0.0 * a
    if want_C:
        aE = a * (1.0 - A1 - A2) + x0 + x1
        q = b / U * td
        cl = CLa * (aE - a0) + math.pi * q
        if flat == 1.0:
            cd_st = 0.0 * aE
            cm_st = 0.0 * aE
        else:
            cd_st = curve(aE, 1, Sf, Sj)
            cm_st = curve(aE, 2, Sf, Sj)
        cd = cd_st + (tg - aE) * cl
        cm = cm_st - kap * q
    return cl, cd, cm


@jit
def wagner(X, U, b, a34, td, tg, want, Sf, Sj, pc, mc):
    """Wagner model on a flat batch of strips (see :func:`riso`), two states."""
    n = U.shape[0]
    dt = U.dtype
    Xo = np.empty((n, 2), dt)
    dX = np.empty((n, 2), dt)
    CL = np.empty(n, dt)
    CD = np.empty(n, dt)
    CM = np.empty(n, dt)
    z = 0.0 * U[0] if n else 0.0 * U.sum()
    for s in range(n):
        if want[0]:
            x0, x1 = z, z
        else:
            x0, x1 = X[s, 0], X[s, 1]
        cl, cd, cm = wagner_one(x0, x1, U[s], b[s], a34[s], td[s], tg[s], want[0], want[1], want[2],
                                Sf, Sj, pc, mc, Xo[s], dX[s])
        if want[2]:
            CL[s], CD[s], CM[s] = cl, cd, cm
    return Xo, dX, CL, CD, CM


@jit
def steady_one(U, b, a, td, tg, quasi, Lf, Lj, Sf, Sj, mc):
    """(CL, CD, CM) of one strip by the steady or, with ``quasi``, the quasi-steady model."""
    cl = curve(a, 0, Lf, Lj)
    cd = curve(a, 1, Sf, Sj)
    cm = curve(a, 2, Sf, Sj)
    if quasi:
        q = b / U * td
        cl = cl + math.pi * q
        cd = cd + (tg - a) * cl
        cm = cm - mc[6] * q
    return cl, cd, cm


@jit
def steady(U, b, a34, td, tg, quasi, Lf, Lj, Sf, Sj, mc):
    """(CL, CD, CM) of the steady (static polar at alpha_34) or, with ``quasi``, the quasi-steady
    model (pitch-rate terms, drag tilt); ``L*`` the lift curve, ``S*`` the static curves (CD, CM
    in columns 1, 2)."""
    n = U.shape[0]
    dt = U.dtype
    CL = np.empty(n, dt)
    CD = np.empty(n, dt)
    CM = np.empty(n, dt)
    for s in range(n):
        CL[s], CD[s], CM[s] = steady_one(U[s], b[s], a34[s], td[s], tg[s], quasi, Lf, Lj, Sf, Sj, mc)
    return CL, CD, CM


# ---- the calls from the numpy code (array preparation, shapes) ---------------------------------------
def _strip_arrays(strips):
    got = strips.__dict__.get("_kernel_arrays")
    if got is None:
        beam = strips.beam
        elem = np.ascontiguousarray(strips.elements, dtype=np.int64)
        n1, n2 = (np.ascontiguousarray(beam.conn[elem, k], dtype=np.int64) for k in (0, 1))
        sign = np.ones(elem.size) if strips.sign is None else np.ascontiguousarray(strips.sign, float)
        got = dict(elem=elem, n1=n1, n2=n2, sign=sign, a34=np.ascontiguousarray(strips.a_34, float),
                   a_ac=np.ascontiguousarray(strips.a_ac, float), chord=np.ascontiguousarray(strips.chord, float),
                   L0=np.ascontiguousarray(strips.L0, float))
        strips.__dict__["_kernel_arrays"] = got
    return got


def kinematics(strips, state, v=None, omega=None, gust=None):
    """:meth:`flexwing.aero.strips.StripTheory.kinematics` by the compiled kernel."""
    from flexwing.aero.strips import StripKinematics
    from flexwing.structure.beam import kinematics as beam_kinematics

    A = _strip_arrays(strips)
    Lm = beam_kinematics(strips.beam, state).Lambda_m
    x = state.x
    parts = [Lm.shape[:-3], x.shape[:-2]]
    G = None
    if gust is not None:
        e1 = Lm[..., :, 0][..., A["elem"], :] * A["sign"][:, None]
        x_m = 0.5 * (x[..., A["n1"], :] + x[..., A["n2"], :])
        G = np.asarray(gust(x_m + A["a34"][:, None] * e1))
        parts.append(G.shape[:-2])
    moving = v is not None
    if moving:
        parts += [v.shape[:-2], omega.shape[:-2]]
    batch = np.broadcast_shapes(*parts)
    dt = np.result_type(Lm, x, float, *((v, omega) if moving else ()), *((G,) if G is not None else ()))
    E, N, S = Lm.shape[-3], x.shape[-2], A["elem"].size

    def flat(a, tail):
        return compiled.flat(a, batch, tail, dt)

    xf = flat(x, (N, 3))
    vf, wf = (flat(v, (N, 3)), flat(omega, (N, 3))) if moving else (xf, xf)
    Gf = flat(G, (S, 3)) if G is not None else np.zeros((1, 1, 3), dt)
    U, al, th, q, d, l, r_ac, e2 = strips_kernel(flat(Lm, (E, 3, 3)), xf, vf, wf, moving, A["elem"], A["n1"],
                                                 A["n2"], A["sign"], A["a34"], A["a_ac"], float(strips.speed),
                                                 float(strips.rho), Gf, G is not None)
    b = np.broadcast_to(strips.b, batch + (S,)).reshape(-1)
    inp = strips._StripInput(U=U.reshape(-1), b=b, alpha_34=al.reshape(-1), theta_dot=th.reshape(-1),
                             theta_geo=al.reshape(-1))
    v3 = batch + (S, 3)
    return StripKinematics(inp, d.reshape(v3), l.reshape(v3), e2.reshape(v3), r_ac.reshape(v3), q.reshape(batch + (S,)))


strips_kernel = strip_kinematics


def loads(strips, kin, CL, CD, CM):
    """:meth:`flexwing.aero.strips.StripTheory.loads` by the compiled kernel."""
    A = _strip_arrays(strips)
    shape = kin.q.shape
    S = shape[-1]
    dt = np.result_type(kin.q, kin.l, CL, CD, CM)

    def flat(a, tail=()):
        return compiled.flat(np.reshape(a, shape + tail), shape[:-1], (S,) + tail, dt)

    f = strip_loads(flat(kin.q), flat(kin.l, (3,)), flat(kin.d, (3,)), flat(kin.r_ac, (3,)), flat(kin.e2, (3,)),
                    flat(CL), flat(CD), flat(CM), A["chord"], A["L0"], A["n1"], A["n2"], strips.beam.n_node)
    return f.reshape(shape[:-1] + (strips.beam.n_node, 6))


def _curve_arrays(c):
    """The arrays of a :class:`flexwing.aero.cubic.HermiteCurves` for :func:`curve`: its numbers
    packed into one (F) and the table of its bins (lut)."""
    if c._uniform:
        par = (0.0, c._bin_scale, 0.0)
        lut = np.zeros(1, np.int64)
    elif c._lut is not None:
        par = (1.0, c._bin_scale, float(c._n_bins))
        lut = np.ascontiguousarray(c._lut, dtype=np.int64)
    else:
        par = (2.0, 0.0, 0.0)
        lut = np.zeros(1, np.int64)
    period = math.nan if c.period is None else float(c.period)
    coef = np.asarray(c.coef, dtype=float)
    head = [par[0], par[1], period, par[2], c.x.size, c.inv_h.size, coef.shape[1], np.size(c._x_next)]
    F = np.concatenate([np.array(head, float)] + [np.asarray(a, dtype=float).ravel()
                                                  for a in (c.x, coef, c.inv_h, c._x_next, c.y, c.d)])
    return F, lut


_DUMMY = []


def dummy_curve():
    """The arrays of a curve that is never evaluated (the unused arguments of a kernel)."""
    if not _DUMMY:
        from flexwing.aero.cubic import HermiteCurves

        _DUMMY.append(_curve_arrays(HermiteCurves(np.array([0.0, 1.0]), np.zeros((2, 3)), np.zeros((2, 3)))))
    return _DUMMY[0]


def _polar_arrays(polar):
    """(static curves, x_st curve, (alpha0, CLa, CD0, flat plate)) of a polar, cached on it."""
    got = polar.__dict__.get("_kernel_arrays")
    if got is None:
        if polar.analytic:
            got = (dummy_curve(), dummy_curve(), np.array([polar.alpha0, polar.CLa, polar.CD0, 1.0]))
        else:
            got = (_curve_arrays(polar._static), _curve_arrays(polar._xst),
                   np.array([polar.alpha0, polar.CLa, polar.CD0, 0.0]))
        polar.__dict__["_kernel_arrays"] = got
    return got


def supports(model) -> bool:
    """True if the model has a compiled kernel (Wagner on any polar; Risø, steady and quasi-steady
    on a tabulated one)."""
    name = type(model).__name__
    return name == "Wagner" or (name in ("RisoDynamicStall", "Steady", "QuasiSteady") and not model.polar.analytic)


def steady_arrays(model):
    """(lift curve, static curves, model constants): the arrays :func:`steady_one` takes for a
    steady or quasi-steady model (on a tabulated polar)."""
    from flexwing.aero.models import SQRT_EPS

    polar = model.polar
    got = polar.__dict__.get("_kernel_lift")
    if got is None:
        got = polar.__dict__["_kernel_lift"] = _curve_arrays(polar._cl)
    S = _polar_arrays(polar)[0]
    c = model.constants
    mc = np.array([c.A1, c.A2, c.b1, c.b2, c.tau_p, c.tau_f, c.pitch_rate_moment, SQRT_EPS])
    return got, S, mc


def run_steady(model, inp):
    """(CL, CD, CM) of a steady or quasi-steady model on a flat batch."""
    got, S, mc = steady_arrays(model)
    arrays = (inp.U, inp.b, inp.alpha_34, inp.theta_dot, inp.theta_geo)
    dt = np.result_type(float, *arrays)
    U, b, a, td, tg = (np.ascontiguousarray(v, dtype=dt) for v in arrays)
    return steady(U, b, a, td, tg, type(model).__name__ == "QuasiSteady", *got, *S, mc)


def run_model(model, X, inp, want=(True, True, True)):
    """(states, Xdot, CL, CD, CM) of a Wagner or Risø model on a flat batch; ``want``: (steady
    states instead of X, the derivative, the coefficients)."""
    from flexwing.aero.models import SQRT_EPS

    if model.n_states == 0:
        CL, CD, CM = run_steady(model, inp)
        return np.zeros((inp.n, 0), CL.dtype), np.zeros((inp.n, 0), CL.dtype), CL, CD, CM
    c = model.constants
    S, Xs, pc = _polar_arrays(model.polar)
    mc = np.array([c.A1, c.A2, c.b1, c.b2, c.tau_p, c.tau_f, c.pitch_rate_moment, SQRT_EPS])
    arrays = (inp.U, inp.b, inp.alpha_34, inp.theta_dot, inp.theta_geo)
    steady = X is None
    dt = np.result_type(float, *arrays, *(() if steady else (X,)))
    U, b, a, td, tg = (np.ascontiguousarray(v, dtype=dt) for v in arrays)
    n_s = model.n_states
    X = np.zeros((1, n_s), dt) if steady else np.ascontiguousarray(X, dtype=dt).reshape(-1, n_s)
    flags = np.array([steady, want[1], want[2]])
    if n_s == 4:
        return riso(X, U, b, a, td, tg, flags, *S, *Xs, pc, mc)
    return wagner(X, U, b, a, td, tg, flags, *S, pc, mc)
