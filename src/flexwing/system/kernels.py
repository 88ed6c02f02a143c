"""The residual of one time step in one compiled call (numba), for the time integrator's Newton.

:meth:`flexwing.solvers.integrator.GeneralisedAlpha.residual` in the strain chart of
:mod:`flexwing.system.dynamics`, fused: from the step's unknowns z = [y, X_{n+1}] to

- the configuration at t_{n+1}: rotations ``psi = R_n Y_rot``, ``p = exp(psi) (x) p_n`` of the free
  nodes, the element frames, positions chained along the tree ``x_child = x_parent + L0 Lambda_m
  (Gamma + e2)`` and the increments ``h Dq = [x - x_n, psi]``;
- the generalised-alpha relations for a_{n+1}, v_{n+1}, vdot_{n+1} and for the lag states;
- the residual of :class:`flexwing.system.residual.Residual` in motion: internal forces, inertia
  minus gravity, the strips' loads and the lag-state equations, the structural damping ``C_s v``;
- the force and moment rows of each free node turned into its frame at t_n.

Each piece is the compiled kernel of its own module (:mod:`flexwing.structure.kernels`,
:mod:`flexwing.aero.kernels`), the same arithmetic as the numpy path, which remains the
reference and serves every configuration this fused call does not (hinges, prescribed root
motion, gusts and speed ramps, point and dead loads, apparent mass, the linear structural
model, a structure flying free, complex-step batches).
"""

from __future__ import annotations

import math

import numpy as np
from numba import types as _nt

from flexwing.aero import kernels as A
from flexwing.compiled import jit, lapack
from flexwing.solvers import modified_newton as MN
from flexwing.structure import kernels as K

_P = _nt.CPointer
#: LAPACK's dgetrs(trans, n, nrhs, a, lda, ipiv, b, ldb, info)
_getrs = lapack("dgetrs", _nt.void(_P(_nt.int8), _P(_nt.int32), _P(_nt.int32), _P(_nt.float64), _P(_nt.int32),
                                   _P(_nt.int32), _P(_nt.float64), _P(_nt.int32), _P(_nt.int32)))
#: LAPACK's dgbsv(n, kl, ku, nrhs, ab, ldab, ipiv, b, ldb, info): the banded solve of Newton at rest
_gbsv = lapack("dgbsv", _nt.void(_P(_nt.int32), _P(_nt.int32), _P(_nt.int32), _P(_nt.int32), _P(_nt.float64),
                                 _P(_nt.int32), _P(_nt.int32), _P(_nt.float64), _P(_nt.int32), _P(_nt.int32)))
#: the rule of the integrator's iterations, compiled from its one source
_decision = jit(MN.decision)


@jit
def step_residual(z, h, coef, R_n, x_n, p_n, v_n, a_n, vd_n, X_n, b_n, Xd_n,
                  free, fixed, x_fixed, br_start, br_ptr, br_elem, br_node, br_row,
                  n1, n2, Eq, L0, C, S0, J0, mass, dW, g, damp, has_damp,
                  model, s_elem, s_n1, s_n2, s_sign, s_a34, s_aac, s_chord, s_L0, s_b, speed, rho,
                  Sf, Sj, Xf, Xj, pc, mc, forces):
    """(r, x, p, v1, vd1, a1, X1, Xd1, b1, root load (6,), CL, CD, CM, alpha_34) of a step; without
    ``forces`` only the configuration and the rates (the rest zero: what an accepted step keeps).

    ``coef`` = (beta, gamma, alpha_m, alpha_f); ``model`` 0: no strips, 2: Wagner, 4: Risø.
    ``S0`` are the bodies' kinetic first moments and ``dW`` (n_node, 3) what the weight's differ by
    (``S - S_kinetic`` of corrected lumped inertia; (0, 3): none)."""
    be, ga, am, af = coef[0], coef[1], coef[2], coef[3]
    F = free.shape[0]
    N = x_n.shape[0]
    nf = 6 * F
    # rotations of the free nodes and the element frames
    p = np.empty((1, N, 4))
    for i in range(fixed.shape[0]):
        p[0, fixed[i], 0] = 1.0
        p[0, fixed[i], 1] = 0.0
        p[0, fixed[i], 2] = 0.0
        p[0, fixed[i], 3] = 0.0
    psi = np.empty((F, 3))
    for r in range(F):
        Y3, Y4, Y5 = z[6 * r + 3], z[6 * r + 4], z[6 * r + 5]
        for a in range(3):
            psi[r, a] = R_n[r, a, 0] * Y3 + R_n[r, a, 1] * Y4 + R_n[r, a, 2] * Y5
        e0, e1, e2, e3 = K.quat_rotvec(psi[r, 0], psi[r, 1], psi[r, 2])
        n = free[r]
        p[0, n, 0], p[0, n, 1], p[0, n, 2], p[0, n, 3] = K.qmul(e0, e1, e2, e3, p_n[n, 0], p_n[n, 1], p_n[n, 2],
                                                                p_n[n, 3])
    L1, Lm, psi_e, qm = K.element_frames(p, n1, n2, Eq)
    # positions chained along the tree from the clamps
    x = np.empty((1, N, 3))
    for i in range(fixed.shape[0]):
        for a in range(3):
            x[0, fixed[i], a] = x_fixed[i, a]
    for k in range(br_start.shape[0]):
        s0 = br_start[k]
        c0, c1, c2 = 0.0, 0.0, 0.0
        for m in range(br_ptr[k], br_ptr[k + 1]):
            e, node, r = br_elem[m], br_node[m], br_row[m]
            G0, G1, G2 = z[6 * r], z[6 * r + 1] + 1.0, z[6 * r + 2]
            L = L0[e]
            c0 += L * (Lm[0, e, 0, 0] * G0 + Lm[0, e, 0, 1] * G1 + Lm[0, e, 0, 2] * G2)
            c1 += L * (Lm[0, e, 1, 0] * G0 + Lm[0, e, 1, 1] * G1 + Lm[0, e, 1, 2] * G2)
            c2 += L * (Lm[0, e, 2, 0] * G0 + Lm[0, e, 2, 1] * G1 + Lm[0, e, 2, 2] * G2)
            x[0, node, 0] = x[0, s0, 0] + c0
            x[0, node, 1] = x[0, s0, 1] + c1
            x[0, node, 2] = x[0, s0, 2] + c2
    # generalised-alpha relations
    v1 = np.empty(nf)
    vd1 = np.empty(nf)
    a1 = np.empty(nf)
    for r in range(F):
        n = free[r]
        for a in range(6):
            j = 6 * r + a
            dq = x[0, n, a] - x_n[n, a] if a < 3 else psi[r, a - 3]
            a1[j] = (dq / h - v_n[j] - (0.5 - be) * h * a_n[j]) / (be * h)
            v1[j] = v_n[j] + h * ((1.0 - ga) * a_n[j] + ga * a1[j])
            vd1[j] = ((1.0 - am) * a1[j] + am * a_n[j] - af * vd_n[j]) / (1.0 - af)
    S, n_s = X_n.shape[0], X_n.shape[1]
    X1 = np.empty((S, n_s))
    b1 = np.empty((S, n_s))
    Xd1 = np.empty((S, n_s))
    for s in range(S):
        for a in range(n_s):
            X1[s, a] = z[nf + s * n_s + a]
            b1[s, a] = ((X1[s, a] - X_n[s, a]) / h - (1.0 - ga) * b_n[s, a]) / ga
            Xd1[s, a] = ((1.0 - am) * b1[s, a] + am * b_n[s, a] - af * Xd_n[s, a]) / (1.0 - af)
    # nodal rates (the clamps at rest)
    vn = np.zeros((1, N, 6))
    vdn = np.zeros((1, N, 6))
    for r in range(F):
        for a in range(6):
            vn[0, free[r], a] = v1[6 * r + a]
            vdn[0, free[r], a] = vd1[6 * r + a]
    if not forces:
        return (np.zeros(nf + S * n_s), x[0], p[0], v1, vd1, a1, X1, Xd1, b1, np.zeros(6), np.zeros(S), np.zeros(S),
                np.zeros(S), np.zeros(S))
    # forces
    _, _, _, f = K.element_forces(x, L1, Lm, psi_e, n1, n2, L0, C, N)
    fin = K.inertia_forces(p, S0, J0, mass, g, vn, vdn)
    if dW.shape[0]:  # the weight on its own first moments: minus the moment (S - S_kinetic) x g
        gw = K.gravity_forces(p, dW, np.zeros(N), g)
        for n in range(N):
            for a in range(3, 6):
                fin[0, n, a] -= gw[0, n, a]
    rn = f[0] + fin[0]
    CL = np.zeros(S)
    CD = np.zeros(S)
    CM = np.zeros(S)
    alpha = np.zeros(S)
    rX = np.empty(S * n_s)
    if model != 0:
        vv = np.ascontiguousarray(vn[:, :, :3])
        ww = np.ascontiguousarray(vn[:, :, 3:])
        U, al, th, q, d, l, r_ac, e2 = A.strip_kinematics(Lm, x, vv, ww, True, s_elem, s_n1, s_n2, s_sign, s_a34,
                                                          s_aac, speed, rho, np.zeros((1, 1, 3)), False)
        Uf, alf, thf = U[0], al[0], th[0]
        flags = np.array([False, True, True])
        if model == 4:
            _, dX, CL, CD, CM = A.riso(X1, Uf, s_b, alf, thf, alf, flags, Sf, Sj, Xf, Xj, pc, mc)
        else:
            _, dX, CL, CD, CM = A.wagner(X1, Uf, s_b, alf, thf, alf, flags, Sf, Sj, pc, mc)
        fa = A.strip_loads(q, l, d, r_ac, e2, CL.reshape(1, S), CD.reshape(1, S), CM.reshape(1, S), s_chord, s_L0,
                           s_n1, s_n2, N)
        rn = rn - fa[0]
        for s in range(S):
            alpha[s] = alf[s]
            for a in range(n_s):
                rX[s * n_s + a] = Xd1[s, a] - dX[s, a]
    root = np.empty(6)
    for a in range(6):
        root[a] = -rn[fixed[0], a] if fixed.shape[0] else 0.0
    # reduced rows, damping, turned into the nodes' frames at t_n
    rs = np.empty(nf)
    for r in range(F):
        for a in range(6):
            rs[6 * r + a] = rn[free[r], a]
    if has_damp:
        rs = rs + damp @ v1
    out = np.empty(nf + S * n_s)
    for r in range(F):
        for k in range(2):
            for i in range(3):
                out[6 * r + 3 * k + i] = (R_n[r, 0, i] * rs[6 * r + 3 * k] + R_n[r, 1, i] * rs[6 * r + 3 * k + 1]
                                          + R_n[r, 2, i] * rs[6 * r + 3 * k + 2])
    for j in range(S * n_s):
        out[nf + j] = rX[j]
    return out, x[0], p[0], v1, vd1, a1, X1, Xd1, b1, root, CL, CD, CM, alpha


@jit
def lu_solve(lu, pivots, b):
    """x of J x = b from the factors of ``scipy.linalg.lu_factor(J)`` (``lu`` column-major, LAPACK's
    1-based ``pivots``) by LAPACK's getrs, the routine scipy.linalg.lu_solve calls: the same
    solution to the last bit; (x, info)."""
    x = b.copy()
    n = np.array([lu.shape[0]], np.int32)
    one = np.array([1], np.int32)
    info = np.array([0], np.int32)
    trans = np.array([78], np.int8)  # "N"
    _getrs(trans.ctypes, n.ctypes, one.ctypes, lu.ctypes, n.ctypes, pivots.ctypes, x.ctypes, n.ctypes, info.ctypes)
    return x, info[0]


@jit
def step_newton(lu, pivots, T, w, control, it, tries, e_prev, fresh, z, *args):
    """Newton's iterations of one time step in one call: the loop of
    :meth:`flexwing.solvers.integrator.GeneralisedAlpha.try_step_from` with a reused tangent.

    From the unknowns ``z``, corrections dz = -J^-1 r(z) of the fused residual
    (:func:`step_residual` of ``args``) with the factorised iteration matrix (``lu``, ``pivots``:
    :func:`lu_solve`), each measured in increments (T dz, T = dq/dy of the chart, times the weights
    ``w``) and judged by the integrator's rule (:func:`flexwing.solvers.modified_newton.decision`,
    ``control`` = (tolerance, most iterations, refresh after)), until that rule says other than
    "iterate", a NaN or Inf appears, or ``it`` reaches the most iterations.

    -> (what, z, it, norm of the last residual, iterations done, the last residual's root load,
    CL, CD, CM and alpha_34, and when converged the state parts of z as :func:`step_residual`
    without forces gives them: x, p, v1, vd1, a1, X1, Xd1, b1); ``what``: the rule's answer, or
    NAN_RESIDUAL, NAN_CORRECTION, LIMIT."""
    tol, max_it, refresh_after = control[0], int(control[1]), int(control[2])
    nf = T.shape[0]
    n = z.shape[0]
    z = z.copy()
    done = 0
    norm_r = np.inf
    root, CL, CD, CM, alpha = np.zeros(6), np.zeros(0), np.zeros(0), np.zeros(0), np.zeros(0)
    what = MN.LIMIT
    while it < max_it:
        it += 1
        out = step_residual(z, *args)
        r = out[0]
        root, CL, CD, CM, alpha = out[9], out[10], out[11], out[12], out[13]
        ss = 0.0
        for j in range(n):
            ss += r[j] * r[j]
        norm_r = math.sqrt(ss)
        if not math.isfinite(norm_r):
            what = MN.NAN_RESIDUAL
            break
        dz, _ = lu_solve(lu, pivots, r)
        for j in range(n):
            dz[j] = -dz[j]
        dq = T @ np.ascontiguousarray(dz[:nf])  # the correction in increments
        e = 0.0
        for i in range(n):
            v = abs(dq[i] if i < nf else dz[i]) * w[i]
            if v > e or v != v:  # (a NaN stays)
                e = v
        if not math.isfinite(e):
            what = MN.NAN_CORRECTION
            break
        for j in range(n):
            z[j] = z[j] + dz[j]
        done += 1
        tries += 1
        what = _decision(e, e_prev, tries, fresh, tol, refresh_after)
        if what == MN.CONVERGED:
            acc = step_residual(z, *args[:-1], False)
            return (what, z, it, norm_r, done, root, CL, CD, CM, alpha, acc[1], acc[2], acc[3], acc[4], acc[5],
                    acc[6], acc[7], acc[8])
        if what != MN.ITERATE:
            break
        what = MN.LIMIT
        e_prev = e
    return (what, z, it, norm_r, done, root, CL, CD, CM, alpha) + _no_state(args[3], args[8])


@jit
def _no_state(x_n, X_n):
    """Empty state parts, of the types of a step's (x, p, v1, vd1, a1, X1, Xd1, b1)."""
    e2, e1, eX = np.zeros((0, x_n.shape[1])), np.zeros(0), np.zeros((0, X_n.shape[1]))
    return e2, np.zeros((0, 4)), e1, e1, e1, eX, eX, eX


@jit
def _end(n, a, qa, xa, p, x):
    """Quaternion and position (complex) of node ``n`` of an element: the perturbed ones ``qa, xa``
    of node ``a``, or the node's own."""
    if n == a:
        return qa[0], qa[1], qa[2], qa[3], xa[0], xa[1], xa[2]
    return (complex(p[n, 0], 0.0), complex(p[n, 1], 0.0), complex(p[n, 2], 0.0), complex(p[n, 3], 0.0),
            complex(x[n, 0], 0.0), complex(x[n, 1], 0.0), complex(x[n, 2], 0.0))


@jit
def static_tangent(x, p, free, free_index, n1, n2, node_elem_ptr, node_elem, Eq, L0, C, S0, mass, g, gravity_on,
                   strip_of, s_sign, s_a34, s_aac, s_chord, s_L0, s_b, speed, rho,
                   Lf, Lj, Sf, Sj, mc, air_scale, scaled, step,
                   indptr, rows):
    """The tangent dR/dq at rest by complex step, the values (nnz,) of its compressed columns
    (``indptr``, ``rows``: the sparsity pattern of the unknowns, each column's rows ascending), one unknown at a
    time: internal forces, the weight of the lumped bodies (its moment S x g turns with the node)
    and the strips' steady loads (the static polar at the 3/4-chord angle, times ``air_scale`` if
    ``scaled``).

    The perturbation of unknown (node a, component d) reaches the elements that end at a, their
    strips (through their midpoint frames: the rotations only) and the weight at a, nothing else;
    each of those is evaluated as the coloured complex step of :func:`flexwing.numerics.cs_jacobian`
    evaluates it (the same kernels, the same perturbed arguments, the same order of the sums at
    each node), so the tangent is that one, bit for bit, without the elements, strips and nodes a
    colour leaves unperturbed (whose imaginary parts are zero).  ``free_index`` (n_node,) is each
    node's place among the free nodes (-1: clamped); ``node_elem[node_elem_ptr[n]:node_elem_ptr[n + 1]]``
    the elements that end at node n, ascending; ``strip_of`` (n_elem,) each element's strip (-1: none)."""
    F = free.shape[0]
    N = x.shape[0]
    out = np.zeros(rows.shape[0])
    acc = np.zeros((N, 6), np.complex128)  # internal forces
    air = np.zeros((N, 6), np.complex128)  # the strips' loads
    L1 = np.empty((3, 3), np.complex128)
    Lm = np.empty((3, 3), np.complex128)
    psi = np.empty(3, np.complex128)
    eps = np.empty(6, np.complex128)
    fe = np.empty(12, np.complex128)
    R = np.empty((3, 3), np.complex128)
    S = np.empty(3, np.complex128)
    xa = np.empty(3, np.complex128)
    qa = np.empty(4, np.complex128)
    sd = np.empty(3, np.complex128)
    sl = np.empty(3, np.complex128)
    sr = np.empty(3, np.complex128)
    se = np.empty(3, np.complex128)
    h = np.empty(6, np.complex128)
    seen = np.full(N, -1, np.int64)  # the column whose rows were last written at each node
    half = 0.5 * step
    z = 0j
    # the frames of the elements as they are: a translation leaves them (its columns reuse them)
    E = n1.shape[0]
    bL1 = np.empty((E, 3, 3), np.complex128)
    bLm = np.empty((E, 3, 3), np.complex128)
    bpsi = np.empty((E, 3), np.complex128)
    bk = np.empty((E, 5), np.complex128)  # and their force coefficients
    co = np.empty(5, np.complex128)
    for e in range(E):
        i, j = n1[e], n2[e]
        K.element_frame(complex(p[i, 0], 0.0), complex(p[i, 1], 0.0), complex(p[i, 2], 0.0), complex(p[i, 3], 0.0),
                        complex(p[j, 0], 0.0), complex(p[j, 1], 0.0), complex(p[j, 2], 0.0), complex(p[j, 3], 0.0),
                        Eq[e], bL1[e], bLm[e], bpsi[e])
        K.force_coefficients(bpsi[e], bk[e])
    for fa in range(F):
        a = free[fa]
        for d in range(6):
            col = 6 * fa + d
            for c in range(3):
                xa[c] = complex(x[a, c], 0.0)
            if d < 3:
                xa[d] = complex(x[a, d], step)
                for c in range(4):
                    qa[c] = complex(p[a, c], 0.0)
            else:  # (1, i h e_d / 2) (x) p_a, the first-order spin of quat_first_order
                v0 = complex(0.0, half) if d == 3 else 0j
                v1 = complex(0.0, half) if d == 4 else 0j
                v2 = complex(0.0, half) if d == 5 else 0j
                qa[0], qa[1], qa[2], qa[3] = K.qmul(1.0 + 0j, v0, v1, v2, complex(p[a, 0], 0.0),
                                                    complex(p[a, 1], 0.0), complex(p[a, 2], 0.0),
                                                    complex(p[a, 3], 0.0))
            for k in range(node_elem_ptr[a], node_elem_ptr[a + 1]):
                e = node_elem[k]
                i, j = n1[e], n2[e]
                a0, a1, a2, a3, xi0, xi1, xi2 = _end(i, a, qa, xa, p, x)
                b0, b1, b2, b3, xj0, xj1, xj2 = _end(j, a, qa, xa, p, x)
                if d < 3:
                    K.element_force_with(xj0 - xi0, xj1 - xi1, xj2 - xi2, bL1[e], bLm[e], bpsi[e], L0[e], C[e], eps,
                                         fe, bk[e])
                else:
                    K.element_frame(a0, a1, a2, a3, b0, b1, b2, b3, Eq[e], L1, Lm, psi)
                    K.element_force(xj0 - xi0, xj1 - xi1, xj2 - xi2, L1, Lm, psi, L0[e], C[e], eps, fe, co)
                for c in range(6):
                    acc[i, c] += fe[c]
                    acc[j, c] += fe[6 + c]
                st = strip_of[e]
                if st >= 0 and d >= 3:  # the strip turns with the element's midpoint frame
                    Ur, al, td, q = A.strip_one(Lm, s_sign[st], s_a34[st], s_aac[st], speed, rho, z, z, z, False,
                                                False, z, z, z, z, z, z, sd, sl, sr, se)
                    cl, cd, cm = A.steady_one(Ur, complex(s_b[st], 0.0), al, td, al, False, Lf, Lj, Sf, Sj, mc)
                    A.strip_load_one(q, sl, sd, sr, se, cl, cd, cm, s_chord[st], s_L0[st], h)
                    for c in range(6):
                        air[i, c] += h[c]
                        air[j, c] += h[c]
            gm0 = gm1 = gm2 = 0j
            if gravity_on and d >= 3:  # the weight's moment turns with the node
                gm0, gm1, gm2 = K.weight_moment(qa[0], qa[1], qa[2], qa[3], S0[a], g, R, S)
            for k in range(node_elem_ptr[a], node_elem_ptr[a + 1]):
                e = node_elem[k]
                for side in range(2):
                    m = n1[e] if side == 0 else n2[e]
                    if seen[m] == col:
                        continue
                    seen[m] = col
                    fm = free_index[m]
                    if fm >= 0:  # r = f_int - (weight + strips): its imaginary part over the step
                        at = indptr[col]
                        end = indptr[col + 1]
                        while at < end and rows[at] != 6 * fm:  # the first of the node's six rows here
                            at += 1
                        for c in range(6 if at + 5 < end else 0):
                            w = 0.0
                            if m == a and c >= 3:
                                w = (gm0 if c == 3 else (gm1 if c == 4 else gm2)).imag
                            fs = air[m, c] * air_scale if scaled else air[m, c]
                            out[at + c] = (acc[m, c].imag - (w + fs.imag)) / step
                    for c in range(6):
                        acc[m, c] = 0j
                        air[m, c] = 0j
    return out


@jit
def static_forces(x, p, free, free_index, n1, n2, node_elem_ptr, node_elem, Eq, L0, C, S0, mass, g, gravity_on,
                  strip_of, s_sign, s_a34, s_aac, s_chord, s_L0, s_b, speed, rho,
                  Lf, Lj, Sf, Sj, mc, air_scale, scaled, load_node, load_F, load_M, load_scale, loaded):
    """(internal forces, applied loads) (n_node, 6) of the structure at rest, in one call: what
    :meth:`flexwing.system.residual.Residual.evaluate` gives at rest, bit for bit, for the
    configurations :func:`static_tangent` serves (its arguments), and the dead point loads
    (``load_node``, ``load_F``, ``load_M`` (n, 3), times ``load_scale``, if ``loaded``).

    The same kernels in the same order: each element's frames and forces summed at its nodes in
    element order; the weight of the lumped bodies; the point loads; the strips' steady loads (the
    static polar at the 3/4-chord angle) summed apart, in strip order, times ``air_scale`` if
    ``scaled``; applied = (weight + point loads) + strips."""
    N = x.shape[0]
    E = n1.shape[0]
    f_int = np.zeros((N, 6))
    point = np.zeros((N, 6))
    air = np.zeros((N, 6))
    L1 = np.empty((3, 3))
    Lm = np.empty((3, 3))
    psi = np.empty(3)
    eps = np.empty(6)
    fe = np.empty(12)
    co = np.empty(5)
    R = np.empty((3, 3))
    S = np.empty(3)
    sd = np.empty(3)
    sl = np.empty(3)
    sr = np.empty(3)
    se = np.empty(3)
    h = np.empty(6)
    z = 0.0 * x[0, 0]  # as the strip kinematics' zero
    for e in range(E):
        i, j = n1[e], n2[e]
        K.element_frame(p[i, 0], p[i, 1], p[i, 2], p[i, 3], p[j, 0], p[j, 1], p[j, 2], p[j, 3], Eq[e], L1, Lm, psi)
        K.element_force(x[j, 0] - x[i, 0], x[j, 1] - x[i, 1], x[j, 2] - x[i, 2], L1, Lm, psi, L0[e], C[e], eps, fe,
                        co)
        for c in range(6):
            f_int[i, c] += fe[c]
            f_int[j, c] += fe[6 + c]
        st = strip_of[e]
        if st >= 0:
            Ur, al, td, q = A.strip_one(Lm, s_sign[st], s_a34[st], s_aac[st], speed, rho, z, z, z, False, False, z, z,
                                        z, z, z, z, sd, sl, sr, se)
            cl, cd, cm = A.steady_one(Ur, s_b[st], al, td, al, False, Lf, Lj, Sf, Sj, mc)
            A.strip_load_one(q, sl, sd, sr, se, cl, cd, cm, s_chord[st], s_L0[st], h)
            for c in range(6):
                air[i, c] += h[c]
                air[j, c] += h[c]
    applied = np.zeros((N, 6))
    if gravity_on:  # (0 + the weight, as numpy adds it to its zeros)
        for n in range(N):
            m = mass[n]
            m0, m1, m2 = K.weight_moment(p[n, 0], p[n, 1], p[n, 2], p[n, 3], S0[n], g, R, S)
            applied[n, 0], applied[n, 1], applied[n, 2] = 0.0 + m * g[0], 0.0 + m * g[1], 0.0 + m * g[2]
            applied[n, 3], applied[n, 4], applied[n, 5] = 0.0 + m0, 0.0 + m1, 0.0 + m2
    if loaded:
        for k in range(load_node.shape[0]):
            n = load_node[k]
            for c in range(3):
                point[n, c] += load_scale * load_F[k, c]
                point[n, 3 + c] += load_scale * load_M[k, c]
        for n in range(N):
            for c in range(6):
                applied[n, c] = applied[n, c] + point[n, c]
    if np.any(strip_of >= 0):
        for n in range(N):
            for c in range(6):
                applied[n, c] = applied[n, c] + (air[n, c] * air_scale if scaled else air[n, c])
    return f_int, applied


@jit
def at_rest(x, p, free, free_index, n1, n2, node_elem_ptr, node_elem, Eq, L0, C, S0, mass, g, gravity_on,
            strip_of, s_sign, s_a34, s_aac, s_chord, s_L0, s_b, speed, rho,
            Lf, Lj, Sf, Sj, mc, air_scale, scaled, load_node, load_F, load_M, load_scale, loaded,
            tangent, step, indptr, rows):
    """The one entry of the evaluations at rest: (internal forces, applied loads, -) by
    :func:`static_forces`, or with ``tangent`` (-, -, the tangent's values) by
    :func:`static_tangent` (the unused parts empty).  One compiled function, so that a process
    loads one object from numba's cache for both (each load costs about 10 ms)."""
    if tangent:
        values = static_tangent(x, p, free, free_index, n1, n2, node_elem_ptr, node_elem, Eq, L0, C, S0, mass, g,
                                gravity_on, strip_of, s_sign, s_a34, s_aac, s_chord, s_L0, s_b, speed, rho,
                                Lf, Lj, Sf, Sj, mc, air_scale, scaled, step, indptr, rows)
        return np.zeros((0, 6)), np.zeros((0, 6)), values
    f_int, applied = static_forces(x, p, free, free_index, n1, n2, node_elem_ptr, node_elem, Eq, L0, C, S0, mass, g,
                                   gravity_on, strip_of, s_sign, s_a34, s_aac, s_chord, s_L0, s_b, speed, rho,
                                   Lf, Lj, Sf, Sj, mc, air_scale, scaled, load_node, load_F, load_M, load_scale,
                                   loaded)
    return f_int, applied, np.zeros(0)


@jit
def perturbed_rows(x, p, L1, Lm, psi, free, n1, n2, L0, C, S0, mass, g, gravity_on, step):
    """Im R / step (B, 6F) of the structure at rest (internal forces minus the weight of the
    lumped bodies) in B complex-step states x (B, N, 3), p (B, N, 4) with their element frames
    (B, E, ...): what :meth:`flexwing.system.residual.Residual.evaluate` gives them, bit for bit,
    computed only where a state carries a perturbation.  An element whose frames and position
    difference have no imaginary part (a rigid translation of it, or nothing) adds none to the
    sums at its nodes, nor does the weight of a node whose rotation has none; the others are
    evaluated by the same kernels in the same order."""
    B, N, E = x.shape[0], x.shape[1], n1.shape[0]
    F = free.shape[0]
    out = np.zeros((B, 6 * F))
    acc = np.zeros((N, 6), np.complex128)
    eps = np.empty(6, np.complex128)
    fe = np.empty(12, np.complex128)
    co = np.empty(5, np.complex128)
    R = np.empty((3, 3), np.complex128)
    S = np.empty(3, np.complex128)
    W = np.zeros((N, 3))
    for k in range(B):
        for e in range(E):
            i, j = n1[e], n2[e]
            d0, d1, d2 = K.element_dx(x, k, i, j)
            quiet = d0.imag == 0.0 and d1.imag == 0.0 and d2.imag == 0.0
            for a in range(3):
                if psi[k, e, a].imag != 0.0:
                    quiet = False
                for b in range(3):
                    if L1[k, e, a, b].imag != 0.0 or Lm[k, e, a, b].imag != 0.0:
                        quiet = False
            if quiet:
                continue
            K.element_force(d0, d1, d2, L1[k, e], Lm[k, e], psi[k, e], L0[e], C[e], eps, fe, co)
            for c in range(6):
                acc[i, c] += fe[c]
                acc[j, c] += fe[6 + c]
        for n in range(N):
            W[n, 0] = W[n, 1] = W[n, 2] = 0.0
            if gravity_on and (p[k, n, 0].imag != 0.0 or p[k, n, 1].imag != 0.0 or p[k, n, 2].imag != 0.0
                               or p[k, n, 3].imag != 0.0):
                m0, m1, m2 = K.weight_moment(p[k, n, 0], p[k, n, 1], p[k, n, 2], p[k, n, 3], S0[n], g, R, S)
                W[n, 0], W[n, 1], W[n, 2] = m0.imag, m1.imag, m2.imag
        for r in range(F):
            n = free[r]
            for c in range(6):
                w = W[n, c - 3] if c >= 3 else 0.0
                out[k, 6 * r + c] = (acc[n, c].imag - w) / step
        for n in range(N):
            for c in range(6):
                acc[n, c] = 0j
    return out


# ---- the strain chart's configurations of a complex-step batch ---------------------------------------
@jit
def _csum3(a0, b0, a1, b1, a2, b2):
    """(a0 + i b0) + (a1 + i b1) + (a2 + i b2) in ``einsum``'s order ((0 + 1) + 2)."""
    return (a0 + a1) + a2, (b0 + b1) + b2


@jit
def _cdiv(ar, ai, d):
    """(ar + i ai) / d for a real d, as numpy divides by the complex (d + 0i) (Smith's form)."""
    rat = 0.0 / d
    scl = 1.0 / (d + 0.0 * rat)
    return (ar + ai * rat) * scl, (ai - ar * rat) * scl


@jit
def _cmul(ar, ai, br, bi):
    """(ar + i ai)(br + i bi), each part one rounded sum of two rounded products."""
    return ar * br - ai * bi, ar * bi + ai * br


@jit
def _cpow3(ar, ai):
    """(ar + i ai)**3 as numpy's complex power takes it: a (a a), and a complex zero to (+0, +0)."""
    if ar == 0.0 and ai == 0.0:
        return 0.0, 0.0
    sr, si = _cmul(ar, ai, ar, ai)
    return _cmul(ar, ai, sr, si)


@jit
def _series(tr, ti, c0, c1, c2, c3):
    """c0 - t / c1 + t t / c2 - t**3 / c3 of a complex t, in numpy's operations and order (the series
    of ``rotations.quat_from_rotvec``)."""
    dr, di = _cdiv(tr, ti, c1)
    ar, ai = c0 - dr, 0.0 - di
    sr, si = _cmul(tr, ti, tr, ti)
    dr, di = _cdiv(sr, si, c2)
    ar, ai = ar + dr, ai + di
    sr, si = _cpow3(tr, ti)
    dr, di = _cdiv(sr, si, c3)
    return ar - dr, ai - di


@jit
def chart_configuration(Y, R, p_n, x_n, xc, pc, free, fixed, br_start, br_ptr, br_elem, br_node, br_row,
                        n1, n2, Eq, L0, table):
    """The configurations of a complex-step batch of strain-chart unknowns ``Y`` (B, 6 F) whose
    rotations have no real part (the chart's directional derivatives about a state,
    :func:`flexwing.system.linear.chart_matrices`): :meth:`flexwing.system.dynamics.Dynamics.configuration`
    with numpy's operations in numpy's order.

    - psi = R Y_rot and psi . psi as ``einsum`` sums three complex products ((0 + 1) + 2), the
      frames R promoted to complex;
    - exp(psi) by the series of ``rotations.quat_from_rotvec``: numpy divides by the complex (d + 0i)
      (Smith's form) and takes t**3 as t (t t);
    - the quaternion product as the BLAS product with the complex table of ``rotations.quat_mul``
      sums its 16 terms, in order;
    - the element frames by :func:`flexwing.structure.kernels.element_frames`;
    - the positions chained as ``chain_positions`` does: L0 Lambda_m (Gamma + e2) by ``einsum``,
      then the running sum along each branch.

    A member's node whose rotation unknowns are the first member's to the last bit takes that
    member's quaternion (the same numbers by the same operations).

    Returns (ok, x, p, L1, Lm, psi_e, q_m, dq).  ok is False, and nothing else meaningful, where a
    rotation unknown has a real part (numpy's elementwise complex products, with a fused
    multiply-add, would then differ from these in the last bit; without one every such product
    here is exact) or where psi . psi reaches numpy's closed form (``rotations._SMALL``)."""
    B = Y.shape[0]
    F = free.shape[0]
    N = x_n.shape[0]
    no3 = np.empty((0, 0, 3, 3), np.complex128)
    no = (no3, no3, np.empty((0, 0, 3), np.complex128), np.empty((0, 0, 4), np.complex128),
          np.empty((0, 0), np.complex128))
    for b in range(B):  # before anything is allocated: a batch it does not serve costs no more
        for r in range(F):
            for a in range(3):
                if Y[b, 6 * r + 3 + a].real != 0.0:
                    return False, no[2], no[3], no[0], no[1], no[2], no[3], no[4]
    x = np.empty((B, N, 3), np.complex128)
    p = np.empty((B, N, 4), np.complex128)
    dq = np.empty((B, 6 * F), np.complex128)
    ab_r = np.empty(16)
    ab_i = np.empty(16)
    q = np.empty(6)
    pr = np.empty(3)
    pi = np.empty(3)
    er = np.empty(4)
    ei = np.empty(4)
    gr = np.empty(3)
    gi = np.empty(3)
    ch_r = np.empty(3)
    ch_i = np.empty(3)
    for b in range(B):
        for i in range(fixed.shape[0]):
            n = fixed[i]
            for a in range(3):
                x[b, n, a] = complex(xc[i, a], 0.0)
            for a in range(4):
                p[b, n, a] = complex(pc[i, a], 0.0)
        for r in range(F):
            n = free[r]
            if b > 0 and K.same(Y[b, 6 * r + 3], Y[0, 6 * r + 3]) and K.same(Y[b, 6 * r + 4], Y[0, 6 * r + 4]) \
                    and K.same(Y[b, 6 * r + 5], Y[0, 6 * r + 5]):  # the first member's rotation: its numbers
                for a in range(4):
                    p[b, n, a] = p[0, n, a]
                for a in range(3):
                    dq[b, 6 * r + 3 + a] = dq[0, 6 * r + 3 + a]
                continue
            # psi = R Y_rot, R promoted to complex
            for a in range(3):
                for j in range(3):
                    yr, yi = Y[b, 6 * r + 3 + j].real, Y[b, 6 * r + 3 + j].imag
                    q[2 * j], q[2 * j + 1] = _cmul(R[r, a, j], 0.0, yr, yi)
                pr[a], pi[a] = _csum3(q[0], q[1], q[2], q[3], q[4], q[5])
            # exp(psi): t = psi . psi, then the series
            q0r, q0i = _cmul(pr[0], pi[0], pr[0], pi[0])
            q1r, q1i = _cmul(pr[1], pi[1], pr[1], pi[1])
            q2r, q2i = _cmul(pr[2], pi[2], pr[2], pi[2])
            tr, ti = _csum3(q0r, q0i, q1r, q1i, q2r, q2i)
            if not abs(tr) < K.SMALL:
                return False, no[2], no[3], no[0], no[1], no[2], no[3], no[4]
            cr, ci = _series(tr, ti, 1.0, 8.0, 384.0, 46080.0)
            sr, si = _series(tr, ti, 0.5, 48.0, 3840.0, 645120.0)
            er[0], ei[0] = cr, ci
            for a in range(3):
                er[a + 1], ei[a + 1] = _cmul(sr, si, pr[a], pi[a])
            # exp(psi) (x) p_n: the 16 products a_i b_j, then the table's sums in order
            for i in range(4):
                for j in range(4):
                    ab_r[4 * i + j], ab_i[4 * i + j] = _cmul(er[i], ei[i], p_n[n, j], 0.0)
            for c in range(4):
                accr, acci = _cmul(ab_r[0], ab_i[0], table[0, c], 0.0)
                for k in range(1, 16):
                    tr_, ti_ = _cmul(ab_r[k], ab_i[k], table[k, c], 0.0)
                    accr, acci = accr + tr_, acci + ti_
                p[b, n, c] = complex(accr, acci)
            for a in range(3):
                dq[b, 6 * r + 3 + a] = complex(pr[a], pi[a])
    L1, Lm, psi_e, qm = K.element_frames(p, n1, n2, Eq)
    for b in range(B):
        for k in range(br_start.shape[0]):
            s0 = br_start[k]
            for m in range(br_ptr[k], br_ptr[k + 1]):
                e, node, r = br_elem[m], br_node[m], br_row[m]
                # Gamma + e2 (e2 promoted to complex)
                for a in range(3):
                    gr[a] = Y[b, 6 * r + a].real + (1.0 if a == 1 else 0.0)
                    gi[a] = Y[b, 6 * r + a].imag + 0.0
                for a in range(3):
                    for j in range(3):
                        q[2 * j], q[2 * j + 1] = _cmul(Lm[b, e, a, j].real, Lm[b, e, a, j].imag, gr[j], gi[j])
                    mr, mi = _csum3(q[0], q[1], q[2], q[3], q[4], q[5])
                    dr, di = _cmul(L0[e], 0.0, mr, mi)
                    if m == br_ptr[k]:
                        ch_r[a], ch_i[a] = dr, di
                    else:
                        ch_r[a], ch_i[a] = ch_r[a] + dr, ch_i[a] + di
                    x[b, node, a] = complex(x[b, s0, a].real + ch_r[a], x[b, s0, a].imag + ch_i[a])
        for r in range(F):
            n = free[r]
            for a in range(3):
                dq[b, 6 * r + a] = complex(x[b, n, a].real - x_n[n, a], x[b, n, a].imag - 0.0)
    return True, x, p, L1, Lm, psi_e, qm, dq


# ---- Newton at rest in one compiled call ------------------------------------------------------------
@jit
def quat_update(D, p, table):
    """Quaternions (N, 4) of :meth:`flexwing.structure.beam.BeamState.updated` (and of the free
    nodes in :meth:`flexwing.system.residual.Residual.update`): exp(D[:, 3:]) (x) p, normalised, with
    numpy's operations in numpy's order, so that the numbers are the same to the last bit where
    :func:`update_agrees` says so: the rotation's psi . psi as ``einsum`` sums three products
    ((0 + 2) + 1), the series or closed form of ``quat_from_rotvec``, the product as one BLAS
    product with the table of ``rotations.quat_mul`` (``np.dot``: the BLAS routine numpy calls),
    and the norm as a sum of the four squares in order."""
    N = D.shape[0]
    ab = np.empty((N, 16))
    for n in range(N):
        r0, r1, r2 = D[n, 3], D[n, 4], D[n, 5]
        t = (r0 * r0 + r2 * r2) + r1 * r1
        if abs(t) < K.SMALL:
            c = 1 - t / 8 + t * t / 384 - t ** 3.0 / 46080
            sn = 0.5 - t / 48 + t * t / 3840 - t ** 3.0 / 645120
        else:
            c = np.cos(np.sqrt(t) / 2)
            sn = np.sin(np.sqrt(t) / 2) / np.sqrt(t)
        a0, a1, a2, a3 = c, sn * r0, sn * r1, sn * r2
        for j in range(4):
            ab[n, j] = a0 * p[n, j]
            ab[n, 4 + j] = a1 * p[n, j]
            ab[n, 8 + j] = a2 * p[n, j]
            ab[n, 12 + j] = a3 * p[n, j]
    q = np.dot(ab, table)
    for n in range(N):
        s = q[n, 0] * q[n, 0]
        s = s + q[n, 1] * q[n, 1]
        s = s + q[n, 2] * q[n, 2]
        s = s + q[n, 3] * q[n, 3]
        s = np.sqrt(s)
        for c in range(4):
            q[n, c] = q[n, c] / s
    return q


@jit
def _move(x, p, free, d, chain, table):
    """``x``, ``p`` moved in place by the correction ``d`` (n_dof,) of the free nodes, as
    :meth:`flexwing.system.residual.Residual.update` moves them (a chain: every node, the clamped
    ones by zero)."""
    F = free.shape[0]
    if chain:
        N = x.shape[0]
        D = np.zeros((N, 6))
        for k in range(F):
            for c in range(6):
                D[free[k], c] = d[6 * k + c]
        q = quat_update(D, p, table)
        for n in range(N):
            for c in range(3):
                x[n, c] = x[n, c] + D[n, c]
            for c in range(4):
                p[n, c] = q[n, c]
        return
    D = np.empty((F, 6))
    pf = np.empty((F, 4))
    for k in range(F):
        for c in range(6):
            D[k, c] = d[6 * k + c]
        for c in range(4):
            pf[k, c] = p[free[k], c]
    q = quat_update(D, pf, table)
    for k in range(F):
        n = free[k]
        for c in range(3):
            x[n, c] += D[k, c]
        for c in range(4):
            p[n, c] = q[k, c]


@jit
def _rest_residual(x, p, free, free_index, n1, n2, node_elem_ptr, node_elem, Eq, L0, C, S0, mass, g, gravity_on,
                   strip_of, s_sign, s_a34, s_aac, s_chord, s_L0, s_b, speed, rho, Lf, Lj, Sf, Sj, mc, air_scale,
                   scaled, load_node, load_F, load_M, load_scale, loaded, R):
    """R (into ``R``), its norm and the force scale of
    :meth:`flexwing.system.residual.Residual.static_residual`: the norms as numpy takes them
    (``sqrt`` of BLAS's dot of the reduced rows)."""
    f_int, applied = static_forces(x, p, free, free_index, n1, n2, node_elem_ptr, node_elem, Eq, L0, C, S0, mass, g,
                                   gravity_on, strip_of, s_sign, s_a34, s_aac, s_chord, s_L0, s_b, speed, rho,
                                   Lf, Lj, Sf, Sj, mc, air_scale, scaled, load_node, load_F, load_M, load_scale,
                                   loaded)
    F = free.shape[0]
    fa = np.empty(6 * F)
    fi = np.empty(6 * F)
    for k in range(F):
        n = free[k]
        for c in range(6):
            R[6 * k + c] = f_int[n, c] - applied[n, c]
            fa[6 * k + c] = applied[n, c]
            fi[6 * k + c] = f_int[n, c]
    return norm2(R), max(norm2(fa), norm2(fi))


@jit
def norm2(v):
    """numpy's ``np.linalg.norm`` of a vector: the root of BLAS's dot."""
    return np.sqrt(np.dot(v, v))


@jit
def update_probe(D, p, table, v):
    """(:func:`quat_update` (D, p), :func:`norm2` (v)) in one call, for the check that they give
    numpy's numbers (:func:`flexwing.system.residual._update_agrees`)."""
    return quat_update(D, p, table), norm2(v)


@jit
def newton_at_rest(x, p, free, free_index, n1, n2, node_elem_ptr, node_elem, Eq, L0, C, S0, mass, g, gravity_on,
                   strip_of, s_sign, s_a34, s_aac, s_chord, s_L0, s_b, speed, rho, Lf, Lj, Sf, Sj, mc, air_scale,
                   scaled, load_node, load_F, load_M, load_scale, loaded, step, indptr, rows, band_at, kl, ku,
                   table, chain, tolerance, max_iterations, length_scale, max_step, increment_tol):
    """Newton at one load level, in one call: :func:`flexwing.solvers.newton.newton_iterations`
    step for step (the same tests in the same order) on :func:`static_forces`,
    :func:`static_tangent`, LAPACK's gbsv on the band storage ``sparse_solve`` fills (``band_at``:
    each tangent value's place in the column-major (2 kl + ku + 1, n) storage) and :func:`_move`.
    ``x``, ``p`` are moved in place; returns (converged, iterations, residual norm)."""
    F = free.shape[0]
    n = 6 * F
    R = np.empty(n)
    norm, scale = _rest_residual(x, p, free, free_index, n1, n2, node_elem_ptr, node_elem, Eq, L0, C, S0, mass, g,
                                 gravity_on, strip_of, s_sign, s_a34, s_aac, s_chord, s_L0, s_b, speed, rho,
                                 Lf, Lj, Sf, Sj, mc, air_scale, scaled, load_node, load_F, load_M, load_scale,
                                 loaded, R)
    first = norm
    tol = tolerance * max(scale, 1e-300)
    ld = 2 * kl + ku + 1
    ab = np.empty(ld * n)  # column-major, as LAPACK reads it
    ipiv = np.zeros(n, np.int32)
    dims = np.array([n, kl, ku, 1, ld, 0], np.int32)
    d = np.empty(n)
    for it in range(1, max_iterations + 1):
        if norm <= tol and np.isfinite(norm):  # (an overflow makes both inf: not converged)
            return True, it - 1, norm
        if not np.isfinite(norm) or norm > 1e8 * max(first, tol):
            return False, it - 1, norm
        values = static_tangent(x, p, free, free_index, n1, n2, node_elem_ptr, node_elem, Eq, L0, C, S0, mass, g,
                                gravity_on, strip_of, s_sign, s_a34, s_aac, s_chord, s_L0, s_b, speed, rho,
                                Lf, Lj, Sf, Sj, mc, air_scale, scaled, step, indptr, rows)
        ab[:] = 0.0
        for k in range(values.shape[0]):
            ab[band_at[k]] = values[k]
        for k in range(n):
            d[k] = -R[k]
        _gbsv(dims[0:].ctypes, dims[1:].ctypes, dims[2:].ctypes, dims[3:].ctypes, ab.ctypes, dims[4:].ctypes,
              ipiv.ctypes, d.ctypes, dims[0:].ctypes, dims[5:].ctypes)
        if dims[5] != 0:  # singular (or a bad argument): the Python loop's "singular tangent"
            return False, it, norm
        if not np.all(np.isfinite(d)):
            return False, it, norm
        size = _increment_norm(d, F, length_scale)
        if size > max_step:
            f = max_step / size
            for k in range(n):
                d[k] = d[k] * f
            size = _increment_norm(d, F, length_scale)
        _move(x, p, free, d, chain, table)
        prev = norm
        norm, scale = _rest_residual(x, p, free, free_index, n1, n2, node_elem_ptr, node_elem, Eq, L0, C, S0, mass,
                                     g, gravity_on, strip_of, s_sign, s_a34, s_aac, s_chord, s_L0, s_b, speed, rho,
                                     Lf, Lj, Sf, Sj, mc, air_scale, scaled, load_node, load_F, load_M, load_scale,
                                     loaded, R)
        tol = tolerance * max(scale, 1e-300)
        if size <= increment_tol and np.isfinite(norm) and norm <= 10 * prev:
            return True, it, norm
    return norm <= tol and np.isfinite(norm), max_iterations, norm


@jit
def _increment_norm(d, F, length_scale):
    """:meth:`flexwing.system.residual.Residual.increment_norm` (no hinges)."""
    t = 0.0
    r = 0.0
    for k in range(F):
        for c in range(3):
            t = max(t, abs(d[6 * k + c]))
            r = max(r, abs(d[6 * k + 3 + c]))
    return max(t / length_scale, r)
