"""The lifting line coupled to the strips: induced angles on the deformed wing, in every analysis.

The kernel is :mod:`flexwing.aero.lifting_line` (Weissinger's three-quarter-chord method); this
module builds its geometry from the beam state and solves for the induced angles inside the one
residual.  Symbols (those of the kernel, and of :mod:`flexwing.aero.strips`):

``A_j, B_j``  end points of strip j's bound vortex: the quarter-chord points of the sections at the
              element's two nodes, ``x_n + (1/4 - x_ea) c e1_n`` (e1_n the aft axis of the element's
              section turned by the node's rotation), averaged over the strips that meet at a node
              (so neighbouring horseshoes share their end points and trail no spurious vortex between
              them); A is on the root side: B - A runs along the section's e2, so a positive
              circulation lifts;
``P_i, n_i``  collocation point and normal: half a chord behind the midpoint of the bound vortex,
              along the free stream, ``(A_i + B_i)/2 + c_i/2 d``: the three-quarter chord, where
              the section model takes its angle, in the plane of the strip's trailing legs (the
              planar form of Weissinger's method: the strip's pitch and twist turn its normal, not
              its collocation point out of the wake: a point 0.5 c sin(alpha) below the legs of
              strips narrower than that would see the jump of the sheet's tangential velocity),
              and the strip's normal ``e3``;
``d``         direction of the trailing legs: the free stream ``e_x``;
``K(x)``      the induced-angle operator of the kernel (its Eq. 5) on that geometry, with the image
              in the plane y = 0 when ``aero.mirror`` (a wing at a wall or an aircraft centre line);
``alpha_in``  the angle strip i's section model takes: ``alpha_34,i + alpha_i,i``;
``CL_c``      the circulatory lift of the model: its CL less the pitch-rate term ``pi T_u theta_dot``
              (non-circulatory, none in the ``steady`` model);
``Gamma_i``   ``1/2 U_i c_i CL_c,i(alpha_in,i, X_i)`` (Kutta-Joukowski).

The induced angles solve, at the given configuration, rates and lag states (q, v, X)::

    r(alpha_i; q, v, X) = alpha_i - K(x) Gamma(alpha_i) / U = 0                            (1)

and are eliminated from the residual: the structure and the lag states see ``alpha_i(q, v, X)``.
Eq. 1 is solved by Newton on the real parts, with the Jacobian

    J = I - K diag(dGamma/dalpha_in) / U     (dGamma/dalpha_in strip by strip, by complex step)   (2)

and, when the inputs carry a complex step (a tangent being taken), one more Newton step from the
real solution with the complex residual: ``alpha_i = alpha_i* - J^-1 r(alpha_i*; q + i h dq, ...)``,
whose imaginary part is the exact derivative ``-J^-1 dr/dq dq`` (implicit function theorem).  So
every tangent of the residual, and every eigenvalue of its linearisation, is exact; the coupling
makes them dense among the strips (:mod:`flexwing.system.sparsity`).
"""

from __future__ import annotations

import math

import numpy as np
import scipy.linalg as sla

from flexwing.aero.lifting_line import MirrorPlane, default_core_radius, horseshoe_velocity
from flexwing.errors import InputError
from flexwing.structure.beam import BeamState
from flexwing.structure.rotations import matvec, quat_to_matrix

#: pairs (collocation point, horseshoe) evaluated at once in the kernel (bounds its memory)
CHUNK_PAIRS = 60_000
#: the real Newton of Eq. 1 stops at this max |r| (rad) ...
TOLERANCE = 1e-14
MAX_ITERATIONS = 40
H_STEP = 1e-30


def _shared(a) -> bool:
    """Whether every member of a batch (leading axis) has the same values (to rounding)."""
    scale = max(float(np.abs(a).max(initial=0.0)), 1e-300)
    return bool(np.allclose(a, a[:1], rtol=1e-12, atol=1e-12 * scale))


class LiftingLine:
    """Weissinger's lifting line on the strips of a :class:`~flexwing.aero.strips.StripTheory`.

    ``mirror``: the image in the plane y = 0 (the wind-tunnel wall or the aircraft centre line);
    every strip must then lie on the side y >= 0 of it."""

    def __init__(self, strips, *, mirror: bool = True):
        beam = strips.beam
        el = strips.elements
        self.n = int(el.size)
        conn = beam.conn[el]
        sign = beam.chord_sign[el]
        self.chord = np.asarray(strips.chord, float)
        # the section's aft axis in the reference configuration, and the quarter-chord offset along it
        self._e1_ref = beam.E[el][:, :, 0] * sign[:, None]
        self._offset = (0.25 - strips.elastic_axis) * strips.chord
        self._conn = conn
        nodes, inv = np.unique(conn.reshape(-1), return_inverse=True)
        inv = inv.reshape(-1, 2)
        count = np.bincount(inv.reshape(-1), minlength=nodes.size).astype(float)
        # averaging of the strips' quarter-chord points at the nodes: rows A and B of each strip over
        # the points [side 0 of every strip, side 1 of every strip]
        W = np.zeros((nodes.size, 2 * self.n))
        W[inv[:, 0], np.arange(self.n)] = 1.0
        W[inv[:, 1], self.n + np.arange(self.n)] = 1.0
        W /= count[:, None]
        first_is_A = sign > 0
        self._WA = W[np.where(first_is_A, inv[:, 0], inv[:, 1])]
        self._WB = W[np.where(first_is_A, inv[:, 1], inv[:, 0])]
        self.freestream = np.array([1.0, 0.0, 0.0])
        self.mirror = MirrorPlane() if mirror else None
        ref = BeamState.reference(beam)
        ends = self.ends(ref)
        self.core_radius = default_core_radius(ends, self.chord)  # fixed: no derivative through it
        if self.mirror is not None:
            y = np.concatenate((ends[:, :, 1].reshape(-1), self.points(ends)[:, 1]))
            span = float(np.ptp(beam.X0[:, 1])) or 1.0
            if np.any(y < -1e-9 * span):
                raise InputError("aero.mirror", "strips lie on both sides of the mirror plane y = 0: the image "
                                 "would be counted twice", value=True,
                                 hint="set aero.mirror = false for a structure that spans both sides (an aircraft)")
        self.self_term = 1.0 / (math.pi * self.chord)  # Weissinger: the 2-D strip's own bound vortex
        self.last_residual = 0.0  # max |r| of Eq. 1 at the last real solve (rad)

    # ---- geometry ----------------------------------------------------------------------------------
    def ends(self, state: BeamState) -> np.ndarray:
        """(..., n, 2, 3): the bound vortices' end points [A, B] in ``state`` (leading axes batch)."""
        pts = []
        for side in (0, 1):
            node = self._conn[:, side]
            e1 = matvec(quat_to_matrix(state.p[..., node, :]), self._e1_ref)
            pts.append(state.x[..., node, :] + self._offset[:, None] * e1)
        P = np.concatenate(pts, axis=-2)  # (..., 2n, 3)
        return np.stack((self._WA @ P, self._WB @ P), axis=-2)

    def points(self, ends: np.ndarray) -> np.ndarray:
        """(..., n, 3): the collocation points of the bound vortices ``ends`` (..., n, 2, 3)."""
        return 0.5 * (ends[..., 0, :] + ends[..., 1, :]) + (0.5 * self.chord)[:, None] * self.freestream

    def operator(self, state: BeamState, normals: np.ndarray) -> np.ndarray:
        """K (..., n, n) of the kernel's Eq. 5 for ``state`` with the strips' unit ``normals`` (..., n, 3).

        A batch of complex steps about one real configuration (a tangent being taken) moves the
        geometry of a few strips in each member: only the rows of the strips whose collocation
        point or normal carries a step, and the columns of those whose bound vortex does, are
        evaluated again; the rest is the real configuration's K."""
        ends = self.ends(state)
        points = self.points(ends)
        batch = points.shape[:-2]
        n = self.n
        flat = int(np.prod(batch)) if batch else 1
        E = ends.reshape((flat, n, 2, 3))
        Pp = points.reshape((flat, n, 3))
        Nn = normals.reshape((flat, n, 3))
        cplx = np.iscomplexobj(E) or np.iscomplexobj(Pp) or np.iscomplexobj(Nn)
        if cplx and flat > 1 and all(_shared(a.real) for a in (E, Pp, Nn)):
            K = self._stepped(E, Pp, Nn)
        else:
            K = self._kernel(E, Pp, Nn)
        idx = np.arange(n)
        K[:, idx, idx] += self.self_term
        return K.reshape(batch + (n, n))

    def _velocities(self, P, A, B):
        """Velocity (..., 3) at P per unit circulation of the horseshoes A -> B and their images."""
        d, m, eps = self.freestream, self.mirror, self.core_radius
        q = horseshoe_velocity(P, A, B, d, core_radius=eps)
        if m is not None:
            q = q + horseshoe_velocity(P, m.reflect(B), m.reflect(A), m.reflect_vector(d), core_radius=eps)
        return q

    def _kernel(self, E, P, N):
        """The influence matrices A (flat, n, n) of every member of a batch, in chunks."""
        flat, n = P.shape[:2]
        K = np.empty((flat, n, n), np.result_type(E, P, N, float))
        step = max(1, CHUNK_PAIRS // max(n * n, 1))
        for lo in range(0, flat, step):
            sl = slice(lo, min(flat, lo + step))
            q = self._velocities(P[sl, :, None, :], E[sl, None, :, 0, :], E[sl, None, :, 1, :])
            K[sl] = np.einsum("bijk,bik->bij", q, N[sl])
        return K

    def _stepped(self, E, P, N):
        """The influence matrices of a batch of complex steps about one real geometry."""
        flat, n = P.shape[:2]
        K0 = self._kernel(E[:1].real, P[:1].real, N[:1].real)[0]
        rows = np.any(P.imag != 0.0, axis=-1) | np.any(N.imag != 0.0, axis=-1)  # (flat, n)
        cols = np.any(E.imag != 0.0, axis=(-2, -1))
        K = np.broadcast_to(K0, (flat, n, n)).astype(complex)
        kr, kc = int(rows.sum(axis=1).max()), int(cols.sum(axis=1).max())
        if kr:  # the moved strips' rows: their points and normals against every horseshoe
            ir = np.argsort(~rows, axis=1, kind="stable")[:, :kr]  # moved strips first (padding: unmoved ones)
            Pr = np.take_along_axis(P, ir[..., None], axis=1)
            Nr = np.take_along_axis(N, ir[..., None], axis=1)
            Kr = np.empty((flat, kr, n), complex)
            step = max(1, CHUNK_PAIRS // max(kr * n, 1))
            for lo in range(0, flat, step):
                sl = slice(lo, min(flat, lo + step))
                q = self._velocities(Pr[sl, :, None, :], E[sl, None, :, 0, :], E[sl, None, :, 1, :])
                Kr[sl] = np.einsum("bijk,bik->bij", q, Nr[sl])
            np.put_along_axis(K, ir[:, :, None], Kr, axis=1)
        if kc:  # the moved horseshoes' columns, at every (moved or not) collocation point
            ic = np.argsort(~cols, axis=1, kind="stable")[:, :kc]
            Ec = np.take_along_axis(E, ic[:, :, None, None], axis=1)
            Kc = np.empty((flat, n, kc), complex)
            step = max(1, CHUNK_PAIRS // max(kc * n, 1))
            for lo in range(0, flat, step):
                sl = slice(lo, min(flat, lo + step))
                q = self._velocities(P[sl, :, None, :], Ec[sl, None, :, 0, :], Ec[sl, None, :, 1, :])
                Kc[sl] = np.einsum("bijk,bik->bij", q, N[sl])
            np.put_along_axis(K, ic[:, None, :], Kc, axis=2)
        return K

    # ---- Eq. 1 ----------------------------------------------------------------------------------
    def solve(self, K: np.ndarray, U: np.ndarray, circulation, inputs_real, *, complex_step: bool) -> np.ndarray:
        """The induced angles (..., n) solving Eq. 1.

        ``K`` (..., n, n) and ``U`` (..., n), complex when a tangent is taken; ``circulation(alpha_i,
        base)`` gives Gamma: with ``base=None`` (..., n) at the induced angles ``alpha_i`` (..., n) and
        the inputs as they are, with ``base=b`` (n,) at ``alpha_i`` (n,) (which may carry a complex step
        of its own) and the real parts of the inputs of the b-th member of the (flattened) batch;
        ``inputs_real`` (..., n, k): the real parts of the inputs each strip's lift depends on, which
        tell whether the batch shares one real point (a complex step) or not; ``complex_step``: some
        input carries one (then the correction step)."""
        batch = U.shape[:-1]
        n = self.n
        flat = int(np.prod(batch)) if batch else 1
        Kf = K.reshape((flat, n, n))
        Uf = U.reshape((flat, n))
        Kr, Ur = Kf.real, Uf.real
        Ir = np.asarray(inputs_real, float).reshape((flat, -1))

        shared = flat == 1 or (_shared(Kr) and _shared(Ur) and _shared(Ir))
        groups = [slice(None)] if shared else [slice(b, b + 1) for b in range(flat)]
        stars = np.zeros((flat, n))
        lus = []
        for rows in groups:
            b = 0 if shared else rows.start
            a_star, lu = self._newton(Kr[b], Ur[b], lambda a, b=b: circulation(a, b))
            stars[rows] = a_star
            lus.append(lu)
        if not complex_step:
            return stars.reshape(batch + (n,))
        G = circulation(stars.reshape(batch + (n,)), None).reshape((flat, n))
        r = stars - np.einsum("bij,bj->bi", Kf, G) / Uf
        alpha = np.empty((flat, n), complex)
        for rows, lu in zip(groups, lus):
            rr = r[rows].T
            corr = sla.lu_solve(lu, rr.real, check_finite=False) + 1j * sla.lu_solve(lu, rr.imag, check_finite=False)
            alpha[rows] = stars[rows] - corr.T
        return alpha.reshape(batch + (n,))

    def _newton(self, K, U, gamma):
        """Eq. 1 on real parts, by Newton with step halving: (alpha_i*, LU of J of Eq. 2 there)."""
        n = self.n
        eye = np.eye(n)

        def at(a):
            g = np.asarray(gamma(a + 1j * H_STEP))
            r = a - (K @ g.real) / U
            return r, float(np.max(np.abs(r), initial=0.0)), g.imag / H_STEP

        a = np.zeros(n)
        r, res, dG = at(a)
        for _ in range(MAX_ITERATIONS):
            if res <= TOLERANCE:
                break
            step = sla.lu_solve(sla.lu_factor(eye - K * dG[None, :] / U[:, None], check_finite=False), r,
                                check_finite=False)
            for _ in range(30):  # past stall a full Newton step can overshoot
                trial = at(a - step)
                if trial[1] < res:
                    break
                step = 0.5 * step
            else:
                break  # no decrease: at the round-off floor, or no solution nearby
            a = a - step
            r, res, dG = trial
        self.last_residual = res
        return a, sla.lu_factor(eye - K * dG[None, :] / U[:, None], check_finite=False)
