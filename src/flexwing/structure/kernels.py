"""Compiled kernels of the geometrically exact beam (numba): the loops over elements and nodes of
:mod:`flexwing.structure.beam` and :mod:`flexwing.structure.rotations`, for real and complex
(complex-step) arguments.

The formulas, symbols and branches are those of the numpy reference (see those modules):

- element frames: ``q_1 = p_1 (x) E``, ``q_2 = p_2 (x) E``, ``q_r = q_1^* (x) q_2`` (w >= 0),
  ``psi = log q_r``, ``q_m = q_1 (x) sqrt(q_r)``, ``Lambda_1 = R(q_1)``, ``Lambda_m = R(q_m)``;
- strains ``Gamma = Lambda_m^T dx / L0 - e2``, ``kappa = psi / L0``; resultants ``[n, m] = C [Gamma, kappa]``;
- nodal forces ``N = Lambda_m n``, ``c = N x dx``,
  ``g = 1/2 Lambda_1 J_l(psi)^-T J_l(psi/2)^T Lambda_1^T c``, ``Ms = Lambda_1 J_l(psi)^-T m``:
  node 1 gets ``[-N, c - g - Ms]``, node 2 ``[N, g + Ms]``;
- nodal inertia ``S = R(p) S0``, ``J = R(p) J0 R(p)^T``,
  force ``m (a - g) + alpha x S + omega x (omega x S)``, moment ``S x (a - g) + J alpha + omega x (J omega)``.

The trigonometric coefficients switch to their Taylor series where ``|Re t| < 1e-3`` (t = psi . psi),
as in the reference.  Arrays carry one leading batch axis (states of a complex-step batch).
"""

from __future__ import annotations

import math

import numpy as np

from flexwing.compiled import jit

SMALL = 1e-3  # flexwing.structure.rotations._SMALL


# ---- quaternions and small vectors (scalars in, tuples out) ---------------------------------------
@jit
def qmul(a0, a1, a2, a3, b0, b1, b2, b3):
    """Hamilton product (w, v) = (a_w b_w - a_v . b_v, a_w b_v + b_w a_v + a_v x b_v)."""
    return (a0 * b0 - (a1 * b1 + a2 * b2 + a3 * b3),
            a0 * b1 + b0 * a1 + (a2 * b3 - a3 * b2),
            a0 * b2 + b0 * a2 + (a3 * b1 - a1 * b3),
            a0 * b3 + b0 * a3 + (a1 * b2 - a2 * b1))


@jit
def qmatrix(w, x, y, z, R):
    """R(q) = (w^2 - v.v) I + 2 v v^T + 2 w hat(v) into the 3 x 3 array R."""
    d = w * w - x * x - y * y - z * z
    xy, xz, yz = 2 * x * y, 2 * x * z, 2 * y * z
    wx, wy, wz = 2 * w * x, 2 * w * y, 2 * w * z
    R[0, 0] = d + 2 * x * x
    R[0, 1] = xy - wz
    R[0, 2] = xz + wy
    R[1, 0] = xy + wz
    R[1, 1] = d + 2 * y * y
    R[1, 2] = yz - wx
    R[2, 0] = xz - wy
    R[2, 1] = yz + wx
    R[2, 2] = d + 2 * z * z


@jit
def rotvec_h(u):
    """h(u) = atan(sqrt u)/sqrt u, the factor of log q (series near 0)."""
    if abs(u.real) < SMALL:
        return 1 - u / 3 + u * u / 5 - u ** 3 / 7 + u ** 4 / 9
    r = np.sqrt(u)
    return np.arctan(r) / r


@jit
def coefficients_Jl(t):
    """(a, b) of the left Jacobian J_l = I + a hat(psi) + b hat(psi)^2, t = psi . psi."""
    if abs(t.real) < SMALL:
        a = 0.5 - t / 24 + t * t / 720 - t ** 3 / 40320
        b = 1 / 6 - t / 120 + t * t / 5040 - t ** 3 / 362880
        return a, b
    phi = np.sqrt(t)
    return (1 - np.cos(phi)) / t, (phi - np.sin(phi)) / (t * phi)


@jit
def coefficient_Jl_inv(t):
    """c of J_l^-1 = I - hat(psi)/2 + c hat(psi)^2."""
    if abs(t.real) < SMALL:
        return 1 / 12 + t / 720 + t * t / 30240 + t ** 3 / 1209600
    phi = np.sqrt(t)
    return 1 / t - (1 + np.cos(phi)) / (2 * phi * np.sin(phi))


@jit
def quat_rotvec(r0, r1, r2):
    """exp(psi) of psi = (r0, r1, r2) as a quaternion: (cos(phi/2), sin(phi/2)/phi psi) (series near 0)."""
    t = r0 * r0 + r1 * r1 + r2 * r2
    if abs(t.real) < SMALL:
        c = 1 - t / 8 + t * t / 384 - t ** 3 / 46080
        s = 0.5 - t / 48 + t * t / 3840 - t ** 3 / 645120
    else:
        phi = np.sqrt(t)
        c = np.cos(phi / 2)
        s = np.sin(phi / 2) / phi
    return c, s * r0, s * r1, s * r2


# ---- element frames, strains and internal forces -----------------------------------------------------
@jit
def element_frame(a0, a1, a2, a3, b0, b1, b2, b3, Ee, L1, Lm, psi):
    """One element's frames from its nodes' quaternions (a, b) and its reference frame ``Ee``: fills
    ``L1``, ``Lm`` (3 x 3) and ``psi`` (3,), returns q_m."""
    a0, a1, a2, a3 = qmul(a0, a1, a2, a3, Ee[0], Ee[1], Ee[2], Ee[3])
    b0, b1, b2, b3 = qmul(b0, b1, b2, b3, Ee[0], Ee[1], Ee[2], Ee[3])
    r0, r1, r2, r3 = qmul(a0, -a1, -a2, -a3, b0, b1, b2, b3)
    if r0.real < 0:
        r0, r1, r2, r3 = -r0, -r1, -r2, -r3
    # psi = (2/w) h(v.v / w^2) v
    vv = r1 * r1 + r2 * r2 + r3 * r3
    f = 2.0 * rotvec_h(vv / (r0 * r0)) / r0
    psi[0] = f * r1
    psi[1] = f * r2
    psi[2] = f * r3
    # half rotation (1 + w, v) / sqrt(2 (1 + w))
    s = np.sqrt(2.0 * (1.0 + r0))
    m0, m1, m2, m3 = qmul(a0, a1, a2, a3, (1.0 + r0) / s, r1 / s, r2 / s, r3 / s)
    qmatrix(a0, a1, a2, a3, L1)
    qmatrix(m0, m1, m2, m3, Lm)
    return m0, m1, m2, m3


@jit
def same(a, b):
    """Two numbers (real or complex) the same to the last bit (signed zeros told apart, NaN never)."""
    return (a.real == b.real and a.imag == b.imag and math.copysign(1.0, a.real) == math.copysign(1.0, b.real)
            and math.copysign(1.0, a.imag) == math.copysign(1.0, b.imag))


@jit
def element_frames(p, n1, n2, Eq):
    """(Lambda_1, Lambda_m, psi, q_m) of every element, (B, E, 3, 3), (B, E, 3, 3), (B, E, 3), (B, E, 4).

    An element whose two nodes' rotations are, to the last bit, those of the batch's first member
    has that member's frames (the same function of the same numbers): the members of a
    complex-step batch differ from one another in a few nodes."""
    B = p.shape[0]
    E = n1.shape[0]
    L1 = np.empty((B, E, 3, 3), p.dtype)
    Lm = np.empty((B, E, 3, 3), p.dtype)
    psi = np.empty((B, E, 3), p.dtype)
    qm = np.empty((B, E, 4), p.dtype)
    for k in range(B):
        for e in range(E):
            i, j = n1[e], n2[e]
            if k > 0:
                repeat = True
                for c in range(4):
                    if not (same(p[k, i, c], p[0, i, c]) and same(p[k, j, c], p[0, j, c])):
                        repeat = False
                        break
                if repeat:
                    L1[k, e] = L1[0, e]
                    Lm[k, e] = Lm[0, e]
                    psi[k, e] = psi[0, e]
                    qm[k, e] = qm[0, e]
                    continue
            m0, m1, m2, m3 = element_frame(p[k, i, 0], p[k, i, 1], p[k, i, 2], p[k, i, 3], p[k, j, 0], p[k, j, 1],
                                           p[k, j, 2], p[k, j, 3], Eq[e], L1[k, e], Lm[k, e], psi[k, e])
            qm[k, e, 0], qm[k, e, 1], qm[k, e, 2], qm[k, e, 3] = m0, m1, m2, m3
    return L1, Lm, psi, qm


@jit
def _Jl_T_apply(t, a, b, p0, p1, p2, y0, y1, y2):
    """J_l(psi)^T y = y - a psi x y + b (psi (psi . y) - t y), with t = psi . psi and (a, b) its
    coefficients."""
    py = p0 * y0 + p1 * y1 + p2 * y2
    c0, c1, c2 = p1 * y2 - p2 * y1, p2 * y0 - p0 * y2, p0 * y1 - p1 * y0
    return (y0 - a * c0 + b * (p0 * py - t * y0), y1 - a * c1 + b * (p1 * py - t * y1),
            y2 - a * c2 + b * (p2 * py - t * y2))


@jit
def _Jl_inv_T_apply(t, c, p0, p1, p2, y0, y1, y2):
    """J_l(psi)^-T y = y + psi x y / 2 + c (psi (psi . y) - t y), with t = psi . psi and c its
    coefficient."""
    py = p0 * y0 + p1 * y1 + p2 * y2
    c0, c1, c2 = p1 * y2 - p2 * y1, p2 * y0 - p0 * y2, p0 * y1 - p1 * y0
    return (y0 + 0.5 * c0 + c * (p0 * py - t * y0), y1 + 0.5 * c1 + c * (p1 * py - t * y1),
            y2 + 0.5 * c2 + c * (p2 * py - t * y2))


@jit
def force_coefficients(psi_e, k):
    """The trigonometric coefficients of an element's nodal forces, which depend on its psi only:
    written into ``k`` (5,) as (t/4, a, b) of J_l(psi/2) (t/4 = psi/2 . psi/2) and (t, c) of
    J_l(psi)^-1.  Columns of a tangent that leave psi as it is reuse them."""
    h0, h1, h2 = 0.5 * psi_e[0], 0.5 * psi_e[1], 0.5 * psi_e[2]
    th = h0 * h0 + h1 * h1 + h2 * h2
    a, b = coefficients_Jl(th)
    t = psi_e[0] * psi_e[0] + psi_e[1] * psi_e[1] + psi_e[2] * psi_e[2]
    k[0], k[1], k[2], k[3], k[4] = th, a, b, t, coefficient_Jl_inv(t)


@jit
def element_force(d0, d1, d2, L1e, Lme, psi_e, L, Ce, eps, f, k):
    """One element's strains ``eps`` = [Gamma, kappa] (6,) and nodal forces ``f`` (12,) = [node 1
    force, moment, node 2 force, moment] from dx = (d0, d1, d2) and its frames; ``k`` (5,) receives
    the coefficients of :func:`force_coefficients`."""
    force_coefficients(psi_e, k)
    element_force_with(d0, d1, d2, L1e, Lme, psi_e, L, Ce, eps, f, k)


@jit
def element_force_with(d0, d1, d2, L1e, Lme, psi_e, L, Ce, eps, f, k):
    """:func:`element_force` with the coefficients ``k`` of its psi already computed."""
    for a in range(3):
        eps[a] = (Lme[0, a] * d0 + Lme[1, a] * d1 + Lme[2, a] * d2) / L
        eps[3 + a] = psi_e[a] / L
    eps[1] -= 1.0
    s0 = Ce[0, 0] * eps[0] + Ce[0, 1] * eps[1] + Ce[0, 2] * eps[2] + Ce[0, 3] * eps[3] + Ce[0, 4] * eps[4] + Ce[0, 5] * eps[5]
    s1 = Ce[1, 0] * eps[0] + Ce[1, 1] * eps[1] + Ce[1, 2] * eps[2] + Ce[1, 3] * eps[3] + Ce[1, 4] * eps[4] + Ce[1, 5] * eps[5]
    s2 = Ce[2, 0] * eps[0] + Ce[2, 1] * eps[1] + Ce[2, 2] * eps[2] + Ce[2, 3] * eps[3] + Ce[2, 4] * eps[4] + Ce[2, 5] * eps[5]
    m0 = Ce[3, 0] * eps[0] + Ce[3, 1] * eps[1] + Ce[3, 2] * eps[2] + Ce[3, 3] * eps[3] + Ce[3, 4] * eps[4] + Ce[3, 5] * eps[5]
    m1 = Ce[4, 0] * eps[0] + Ce[4, 1] * eps[1] + Ce[4, 2] * eps[2] + Ce[4, 3] * eps[3] + Ce[4, 4] * eps[4] + Ce[4, 5] * eps[5]
    m2 = Ce[5, 0] * eps[0] + Ce[5, 1] * eps[1] + Ce[5, 2] * eps[2] + Ce[5, 3] * eps[3] + Ce[5, 4] * eps[4] + Ce[5, 5] * eps[5]
    N0 = Lme[0, 0] * s0 + Lme[0, 1] * s1 + Lme[0, 2] * s2
    N1 = Lme[1, 0] * s0 + Lme[1, 1] * s1 + Lme[1, 2] * s2
    N2 = Lme[2, 0] * s0 + Lme[2, 1] * s1 + Lme[2, 2] * s2
    c0, c1, c2 = N1 * d2 - N2 * d1, N2 * d0 - N0 * d2, N0 * d1 - N1 * d0
    p0, p1, p2 = psi_e[0], psi_e[1], psi_e[2]
    # y = J_l(psi)^-T J_l(psi/2)^T Lambda_1^T c
    u0 = L1e[0, 0] * c0 + L1e[1, 0] * c1 + L1e[2, 0] * c2
    u1 = L1e[0, 1] * c0 + L1e[1, 1] * c1 + L1e[2, 1] * c2
    u2 = L1e[0, 2] * c0 + L1e[1, 2] * c1 + L1e[2, 2] * c2
    u0, u1, u2 = _Jl_T_apply(k[0], k[1], k[2], 0.5 * p0, 0.5 * p1, 0.5 * p2, u0, u1, u2)
    y0, y1, y2 = _Jl_inv_T_apply(k[3], k[4], p0, p1, p2, u0, u1, u2)
    w0, w1, w2 = _Jl_inv_T_apply(k[3], k[4], p0, p1, p2, m0, m1, m2)
    g0 = 0.5 * (L1e[0, 0] * y0 + L1e[0, 1] * y1 + L1e[0, 2] * y2)
    g1 = 0.5 * (L1e[1, 0] * y0 + L1e[1, 1] * y1 + L1e[1, 2] * y2)
    g2 = 0.5 * (L1e[2, 0] * y0 + L1e[2, 1] * y1 + L1e[2, 2] * y2)
    M0 = L1e[0, 0] * w0 + L1e[0, 1] * w1 + L1e[0, 2] * w2
    M1 = L1e[1, 0] * w0 + L1e[1, 1] * w1 + L1e[1, 2] * w2
    M2 = L1e[2, 0] * w0 + L1e[2, 1] * w1 + L1e[2, 2] * w2
    f[0], f[1], f[2] = -N0, -N1, -N2
    f[3], f[4], f[5] = c0 - g0 - M0, c1 - g1 - M1, c2 - g2 - M2
    f[6], f[7], f[8] = N0, N1, N2
    f[9], f[10], f[11] = g0 + M0, g1 + M1, g2 + M2


@jit
def element_dx(x, k, i, j):
    """dx = x_j - x_i of an element from nodes i to j, in state k of a batch x (B, n_node, 3)."""
    return x[k, j, 0] - x[k, i, 0], x[k, j, 1] - x[k, i, 1], x[k, j, 2] - x[k, i, 2]


@jit
def element_forces(x, L1, Lm, psi, n1, n2, L0, C, n_node):
    """(dx, Gamma, kappa, nodal internal forces (B, n_node, 6))."""
    B = x.shape[0]
    E = n1.shape[0]
    dx = np.empty((B, E, 3), x.dtype)
    Gam = np.empty((B, E, 3), x.dtype)
    kap = np.empty((B, E, 3), x.dtype)
    f = np.zeros((B, n_node, 6), x.dtype)
    eps = np.empty(6, x.dtype)
    fe = np.empty(12, x.dtype)
    co = np.empty(5, x.dtype)
    for k in range(B):
        for e in range(E):
            i, j = n1[e], n2[e]
            d0, d1, d2 = element_dx(x, k, i, j)
            dx[k, e, 0], dx[k, e, 1], dx[k, e, 2] = d0, d1, d2
            element_force(d0, d1, d2, L1[k, e], Lm[k, e], psi[k, e], L0[e], C[e], eps, fe, co)
            for a in range(3):
                Gam[k, e, a] = eps[a]
                kap[k, e, a] = eps[3 + a]
            f[k, i, 0] += fe[0]
            f[k, i, 1] += fe[1]
            f[k, i, 2] += fe[2]
            f[k, i, 3] += fe[3]
            f[k, i, 4] += fe[4]
            f[k, i, 5] += fe[5]
            f[k, j, 0] += fe[6]
            f[k, j, 1] += fe[7]
            f[k, j, 2] += fe[8]
            f[k, j, 3] += fe[9]
            f[k, j, 4] += fe[10]
            f[k, j, 5] += fe[11]
    return dx, Gam, kap, f


# ---- lumped nodal inertia ------------------------------------------------------------------------
@jit
def inertia_forces(p, S0, J0, mass, g, v, vd):
    """Nodal inertia forces minus gravity (B, n_node, 6) at nodal rates v, vd (B, n_node, 6); p, v
    and vd of one dtype."""
    B, N = p.shape[0], p.shape[1]
    out = np.empty((B, N, 6), p.dtype)
    R = np.empty((3, 3), p.dtype)
    S = np.empty(3, p.dtype)
    RJ = np.empty((3, 3), p.dtype)
    J = np.empty((3, 3), p.dtype)
    for k in range(B):
        for n in range(N):
            qmatrix(p[k, n, 0], p[k, n, 1], p[k, n, 2], p[k, n, 3], R)
            for a in range(3):
                S[a] = R[a, 0] * S0[n, 0] + R[a, 1] * S0[n, 1] + R[a, 2] * S0[n, 2]
            # J = R J0 R^T
            for a in range(3):
                for b in range(3):
                    RJ[a, b] = R[a, 0] * J0[n, 0, b] + R[a, 1] * J0[n, 1, b] + R[a, 2] * J0[n, 2, b]
            for a in range(3):
                for b in range(3):
                    J[a, b] = RJ[a, 0] * R[b, 0] + RJ[a, 1] * R[b, 1] + RJ[a, 2] * R[b, 2]
            w0, w1, w2 = v[k, n, 3], v[k, n, 4], v[k, n, 5]
            a0, a1, a2 = vd[k, n, 0] - g[0], vd[k, n, 1] - g[1], vd[k, n, 2] - g[2]
            l0, l1, l2 = vd[k, n, 3], vd[k, n, 4], vd[k, n, 5]
            # omega x S, omega x (omega x S)
            ws0, ws1, ws2 = w1 * S[2] - w2 * S[1], w2 * S[0] - w0 * S[2], w0 * S[1] - w1 * S[0]
            m = mass[n]
            out[k, n, 0] = m * a0 + (l1 * S[2] - l2 * S[1]) + (w1 * ws2 - w2 * ws1)
            out[k, n, 1] = m * a1 + (l2 * S[0] - l0 * S[2]) + (w2 * ws0 - w0 * ws2)
            out[k, n, 2] = m * a2 + (l0 * S[1] - l1 * S[0]) + (w0 * ws1 - w1 * ws0)
            Jl0 = J[0, 0] * l0 + J[0, 1] * l1 + J[0, 2] * l2
            Jl1 = J[1, 0] * l0 + J[1, 1] * l1 + J[1, 2] * l2
            Jl2 = J[2, 0] * l0 + J[2, 1] * l1 + J[2, 2] * l2
            Jw0 = J[0, 0] * w0 + J[0, 1] * w1 + J[0, 2] * w2
            Jw1 = J[1, 0] * w0 + J[1, 1] * w1 + J[1, 2] * w2
            Jw2 = J[2, 0] * w0 + J[2, 1] * w1 + J[2, 2] * w2
            out[k, n, 3] = (S[1] * a2 - S[2] * a1) + Jl0 + (w1 * Jw2 - w2 * Jw1)
            out[k, n, 4] = (S[2] * a0 - S[0] * a2) + Jl1 + (w2 * Jw0 - w0 * Jw2)
            out[k, n, 5] = (S[0] * a1 - S[1] * a0) + Jl2 + (w0 * Jw1 - w1 * Jw0)
    return out


@jit
def weight_moment(q0, q1, q2, q3, S0n, g, R, S):
    """The moment S x g of a body's weight, S = R(q) S0n its first moment about the node turned by
    the node's rotation q (R, S: 3 x 3 and 3 scratch arrays)."""
    qmatrix(q0, q1, q2, q3, R)
    for a in range(3):
        S[a] = R[a, 0] * S0n[0] + R[a, 1] * S0n[1] + R[a, 2] * S0n[2]
    return S[1] * g[2] - S[2] * g[1], S[2] * g[0] - S[0] * g[2], S[0] * g[1] - S[1] * g[0]


@jit
def gravity_forces(p, S0, mass, g):
    """Gravity on the lumped bodies (B, n_node, 6): force m g, moment S x g with S = R(p) S0."""
    B, N = p.shape[0], p.shape[1]
    out = np.empty((B, N, 6), p.dtype)
    R = np.empty((3, 3), p.dtype)
    S = np.empty(3, p.dtype)
    for k in range(B):
        for n in range(N):
            m = mass[n]
            out[k, n, 0] = m * g[0]
            out[k, n, 1] = m * g[1]
            out[k, n, 2] = m * g[2]
            out[k, n, 3], out[k, n, 4], out[k, n, 5] = weight_moment(p[k, n, 0], p[k, n, 1], p[k, n, 2], p[k, n, 3],
                                                                     S0[n], g, R, S)
    return out
