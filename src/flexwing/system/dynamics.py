"""The one residual in the form the time integrator steps (:class:`flexwing.solvers.integrator.GeneralisedAlpha`).

The integrator's unknowns for a step are coordinates y of the configuration at t_{n+1} and the lag
states.  Two charts of the configuration are offered:

- **nodal increments** ``y = h Dq``: per free node [dx, dtheta] (spatial spin), per hinge dphi;
- **strain coordinates** (the default for Newton): per free node [Gamma of the element that leads to
  it along the spanning tree of :mod:`flexwing.structure.topology`, rotation increment in the
  node's frame at t_n], per hinge dphi; positions are chained from the clamps element after
  element, ``x_child = x_parent + s L0 Lambda_m (Gamma + e2)``, so the stiff axial and shear strains
  are unknowns of their own and do not turn with the structure (a reused iteration matrix then
  stays good over many steps).  A free node at the root of the tree (a structure flying free)
  keeps its translation increment.

Residual rows of a free node (force, moment) are turned into the node's frame at t_n in the
strain chart, like its rotation unknowns.
"""

from __future__ import annotations

import numpy as np

from flexwing.numerics import ColouredPattern
from flexwing.structure.beam import (BeamState, ElementFrames, _remember, chain_positions, element_frames, kinematics,
                                     with_positions)
from flexwing.structure.rotations import _QUAT_MUL, matvec, quat_from_rotvec, quat_mul, quat_to_matrix
from flexwing.system.residual import Residual
from flexwing.system.sparsity import step_pattern

#: weight of the lag states in Newton's convergence test (the structure's translations are
#: weighted by 1/length, its rotations by 1 rad)
AERO_STATE_WEIGHT = 0.1


#: whether :func:`flexwing.system.kernels.chart_configuration` gives numpy's bits (None: not yet checked)
_CHART_AGREES: bool | None = None


def _same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    """The same shape and, element for element, the same bits (signed zeros told apart)."""
    a, b = np.ascontiguousarray(a), np.ascontiguousarray(b)
    return a.shape == b.shape and a.dtype == b.dtype and bool(np.all(a.view(np.uint8) == b.view(np.uint8)))


class Dynamics:
    """A :class:`Residual` seen by the integrator (the ``DynamicSystem`` it expects)."""

    def __init__(self, residual: Residual):
        self.residual = residual
        self.beam = residual.beam
        topo = self.topology = residual.topology
        self.n_node = self.beam.n_node
        self.n_free = residual.n_dof
        self.X_shape = residual.X_shape
        n_s = self.X_shape[1]
        elements = residual.strips.elements if residual.strips is not None else np.zeros(0, int)
        self.pattern: ColouredPattern = step_pattern(topo, elements, n_s, coupled=residual.coupled_strips)
        F = topo.n_free_nodes
        w = np.ones((F, 6))
        w[:, :3] = 1.0 / residual.case.length_scale
        # lag states (angles, CL, separation point, all O(1)) converge to a tenth of the accuracy
        # asked of the structure: their errors reach the loads multiplied by q c, not by a stiffness
        self.weights = np.concatenate((w.reshape(-1), np.ones(len(topo.hinges)),
                                       np.full(int(np.prod(self.X_shape)) if n_s else 0, AERO_STATE_WEIGHT)))
        # the tree element that leads to each free node (-1: a root of the tree), and its sign
        row = -np.ones(self.n_node, int)
        row[topo.free] = np.arange(F)
        self._row = row
        parent, sign = -np.ones(F, int), np.ones(F)
        for step in topo.steps:
            if step[0] == "branch":
                b = step[1]
                r = row[b.nodes]
                parent[r], sign[r] = b.elements, b.signs
        self._parent, self._sign = parent, sign
        self._rooted = parent < 0  # free nodes whose translation is their own increment
        self._branches = []
        for step in topo.steps:
            if step[0] == "branch":
                b = step[1]
                self._branches.append(("branch", b.start, b.elements, b.signs, b.nodes, row[b.nodes],
                                       bool(np.all(b.signs == 1.0))))
            else:
                self._branches.append(step)
        self.damping = residual.damping

    @property
    def F(self) -> int:
        return self.topology.n_free_nodes

    # ---- configurations ------------------------------------------------------------------------------
    def clamp_state(self, t: float):
        x, p, _, _ = self.residual.clamp_motion(t)
        return x, p

    def frames(self, s) -> np.ndarray:
        """Rotations of the free nodes at t_n (the frames of the strain chart's rotation unknowns)."""
        if getattr(self, "_frames_of", None) is not s:
            self._frames_of, self._R = s, quat_to_matrix(s.p[self.topology.free])
        return self._R

    def _assemble(self, s, x_free, p_free, dphi, t1, batch, dtype):
        """(x, p, phi) at t_{n+1} from the free nodes' positions and rotations and the hinge increments."""
        topo = self.topology
        nn = self.n_node
        xc, pc = self.clamp_state(t1)
        x = np.empty(batch + (nn, 3), dtype)
        p = np.empty(batch + (nn, 4), dtype)
        x[..., topo.fixed, :], p[..., topo.fixed, :] = xc, pc
        if x_free is not None:
            x[..., topo.free, :] = x_free
        p[..., topo.free, :] = p_free
        phi = s.phi
        if topo.hinges:
            phi = s.phi + dphi
            p[..., topo.hinge_slaves, :] = topo.slave_rotations(p[..., topo.hinge_masters, :], phi)
            if x_free is not None:
                x[..., topo.hinge_slaves, :] = x[..., topo.hinge_masters, :]
        return x, p, phi

    def configuration(self, s, y: np.ndarray, t1: float, *, chart: bool = True):
        """(BeamState at t_{n+1}, h Dq) from the unknowns y of one step (leading axes batch)."""
        if chart:
            fused = self._fused_chart(s, y, t1)
            return fused if fused is not None else self._chart_configuration(s, y, t1)
        topo = self.topology
        F = self.F
        batch = y.shape[:-1]
        Y = y[..., : 6 * F].reshape(batch + (F, 6))
        dphi = y[..., 6 * F:]
        x_free = s.x[topo.free] + Y[..., :3]
        p_free = quat_mul(quat_from_rotvec(Y[..., 3:]), s.p[topo.free])
        x, p, phi = self._assemble(s, x_free, p_free, dphi, t1, batch, y.dtype)
        return BeamState(x, p, phi), y

    def _chart_configuration(self, s, y: np.ndarray, t1: float):
        """:meth:`configuration` in the strain chart, by numpy."""
        topo = self.topology
        F = self.F
        batch = y.shape[:-1]
        Y = y[..., : 6 * F].reshape(batch + (F, 6))
        dphi = y[..., 6 * F:]
        psi = matvec(self.frames(s), Y[..., 3:])  # body -> spatial rotation increments
        p_free = quat_mul(quat_from_rotvec(psi), s.p[topo.free])
        x, p, phi = self._assemble(s, None, p_free, dphi, t1, batch, y.dtype)
        rotated = BeamState(s.x, p, phi)  # the element frames depend on the rotations only
        x = self._chain(s, x, element_frames(self.beam, rotated).Lambda_m, Y)
        state = with_positions(rotated, x)
        dq = np.concatenate((state.x[..., topo.free, :] - s.x[topo.free], psi), axis=-1)
        return state, np.concatenate((dq.reshape(batch + (-1,)), dphi), axis=-1)

    def _chain(self, s, x, Lm, Y):
        """Positions built along the tree from the clamps (and the rooted free nodes), each tree
        element's strains those of the free node it leads to."""
        topo = self.topology
        if np.any(self._rooted):
            nodes = topo.free[self._rooted]
            x[..., nodes, :] = s.x[nodes] + Y[..., self._rooted, :3]
        tree = ~self._rooted
        G = np.zeros(Y.shape[:-2] + (self.beam.n_elem, 3), dtype=Y.dtype)
        G[..., self._parent[tree], :] = Y[..., tree, :3]
        return chain_positions(self.beam, x, Lm, G)

    def chart_coordinates(self, s, dq: np.ndarray) -> np.ndarray:
        """y of the strain chart for increments ``dq`` (nodal rotation increments; the element
        strains of t_n, kept from the step that made the state in ``s.chart``, or computed)."""
        F = self.F
        D = dq[: 6 * F].reshape(F, 6)
        G = kinematics(self.beam, BeamState(s.x, s.p, s.phi)).Gamma[self._parent] if s.chart is None else s.chart
        G = np.array(G, dtype=np.result_type(G, dq))
        if np.any(self._rooted):
            G[self._rooted] = D[self._rooted, :3]
        Y = np.concatenate((G, D[:, 3:]), axis=1)
        Y[:, 3:] = np.einsum("nji,nj->ni", self.frames(s), Y[:, 3:])  # spatial -> body
        return np.concatenate((Y.reshape(-1), dq[6 * F:]))

    def rigid_chart_basis(self, s) -> np.ndarray:
        """(n_dof, 6): the rigid-body motions of a free structure in the strain chart of ``s``: unit
        translations along x, y, z of the tree's root (its own increment; every strain unchanged,
        so every other node follows) and unit rotations about x, y, z (each node's rotation
        unknown, in its frame, the same spatial rotation; no strain changes)."""
        F = self.F
        out = np.zeros((F, 6, 6))
        R = self.frames(s)  # (F, 3, 3) node frames at t_n
        for k in range(3):
            out[self._rooted, k, k] = 1.0
            out[:, 3:, 3 + k] = R[:, k, :]  # R^T e_k
        return np.concatenate((out.reshape(6 * F, 6), np.zeros((len(self.topology.hinges), 6))))

    def chart_memory(self, y: np.ndarray) -> np.ndarray:
        """What the chart keeps of an accepted configuration: the element strains of the free nodes."""
        return np.array(y[: 6 * self.F].reshape(-1, 6)[:, :3])

    def to_body(self, s, r: np.ndarray) -> np.ndarray:
        """Residual rows (..., n_dof) with each free node's force and moment in its frame at t_n."""
        F = self.F
        batch = r.shape[:-1]
        rows = np.einsum("nji,...nkj->...nki", self.frames(s), r[..., : 6 * F].reshape(batch + (F, 2, 3)))
        return np.concatenate((rows.reshape(batch + (-1,)), r[..., 6 * F:]), axis=-1)

    def jacobian_to_body(self, s, J: np.ndarray) -> np.ndarray:
        """The same turn applied to the rows of an iteration matrix (n_dof + n_X, n)."""
        F = self.F
        out = J.copy()
        out[: 6 * F] = np.einsum("nji,nkjc->nkic", self.frames(s),
                                 J[: 6 * F].reshape(F, 2, 3, J.shape[1])).reshape(6 * F, J.shape[1])
        return out

    def normalized(self, state: BeamState) -> BeamState:
        p = state.p / np.linalg.norm(state.p, axis=1)[:, None]
        return BeamState(state.x, p, state.phi)

    # ---- the residual of a step in one compiled call ------------------------------------------------
    def _tree_arrays(self):
        """(free, fixed, branch starts, branch pointers, elements, nodes, rows) as int64 arrays: the
        tree the fused kernels chain positions along (each branch's elements, the nodes they lead
        to and those nodes' rows among the free ones), or None where they do not serve (hinges, a
        free node at the root of the tree, a structure without a clamp, elements walked backwards)."""
        topo = self.topology
        if topo.hinges or np.any(self._rooted) or not topo.fixed.size:
            return None
        starts, ptr, els, nodes, rows = [], [0], [], [], []
        for step in self._branches:
            if step[0] != "branch" or not step[6]:  # hinge copies, elements walked backwards
                return None
            _, start, e, _, nd, r, _ = step
            starts.append(start)
            els += list(e)
            nodes += list(nd)
            rows += list(r)
            ptr.append(len(els))
        i64 = lambda a: np.ascontiguousarray(a, dtype=np.int64)  # noqa: E731
        return i64(topo.free), i64(topo.fixed), i64(starts), i64(ptr), i64(els), i64(nodes), i64(rows)

    def _fused_chart(self, s, y: np.ndarray, t1: float):
        """:meth:`configuration` in the strain chart of a complex-step batch ``y`` (B, n) in one
        compiled call (:func:`flexwing.system.kernels.chart_configuration`, bit for bit the numpy
        operations below), or None where it does not serve: without the compiled kernels, on a tree
        it does not chain (:meth:`_tree_arrays`), about unknowns with a rotation of their own."""
        from flexwing import compiled

        global _CHART_AGREES
        SK = compiled.kernels("system") if y.ndim == 2 and np.iscomplexobj(y) else None
        if SK is None or _CHART_AGREES is False:
            return None
        got = self.__dict__.get("_chart")
        if got is None:
            from flexwing.structure.beam import _kernel_ends

            tree = self._tree_arrays()
            n1, n2, Eq, L0, _ = _kernel_ends(self.beam)
            got = self._chart = False if tree is None else (*tree, n1, n2, Eq, L0, np.ascontiguousarray(_QUAT_MUL[0]))
        if got is False:
            return None
        xc, pc = self.clamp_state(t1)
        f64 = lambda a: np.ascontiguousarray(a, dtype=float)  # noqa: E731
        ok, x, p, L1, Lm, psi, qm, dq = SK.chart_configuration(
            np.ascontiguousarray(y, dtype=complex), f64(self.frames(s)), f64(s.p), f64(s.x), f64(xc), f64(pc), *got)
        if not ok:
            return None
        rotated = BeamState(s.x, p, s.phi)
        _remember(rotated, "_frames", self.beam, ElementFrames(L1, Lm, psi, qm))
        if _CHART_AGREES is None:
            # the kernel takes numpy's operations in numpy's order on this machine: checked once a
            # process, on the first batch it serves, against numpy's; where any bit differs numpy
            # serves the rest of the process
            ref, ref_dq = self._chart_configuration(s, y, t1)
            f = element_frames(self.beam, ref)
            _CHART_AGREES = all(_same_bits(a, b) for a, b in (
                (x, ref.x), (p, ref.p), (dq, ref_dq), (L1, f.Lambda_1), (Lm, f.Lambda_m), (psi, f.psi), (qm, f.q_m)))
            if not _CHART_AGREES:
                return None
        return with_positions(rotated, x), dq

    def _fused_data(self):
        """The constant arrays of :func:`flexwing.system.kernels.step_residual`, or None where that
        fused kernel does not serve this system (see its module)."""
        got = self.__dict__.get("_fused")
        if got is not None:
            return got or None
        self._fused = False
        res, topo = self.residual, self.topology
        strips = res.strips
        three_d = strips is not None and (strips.lifting_line is not None or strips._factor is not None)
        if (res.root_pitch is not None or res.linear
                or res.point_loads or res.dead_load is not None or (strips is not None and strips.apparent_mass)
                or three_d or res.thrust is not None or res.controls is not None or res.steady_motion is not None
                or self.beam.consistent is not None):  # consistent inertia: the numpy residual only
            return None
        from flexwing.aero import kernels as AK
        from flexwing.structure.beam import _inertia_arrays, _kernel_ends

        model = 0
        if strips is not None:
            if not AK.supports(strips.model) or strips.model.n_states not in (2, 4):
                return None
            model = strips.model.n_states
        n1, n2, Eq, L0, C = _kernel_ends(self.beam)
        S0, J0, mass = _inertia_arrays(self.beam)
        tree = self._tree_arrays()
        if tree is None:
            return None
        n = self.n_free
        C_s = self.damping
        data = [*tree[:2], np.ascontiguousarray(self.beam.X0[topo.fixed], float), *tree[2:], n1, n2, Eq, L0, C, S0,
                J0, mass,
                np.zeros((0, 3)) if self.beam.weight_offset is None else np.ascontiguousarray(self.beam.weight_offset),
                np.ascontiguousarray(res.g, float),
                np.ascontiguousarray(C_s, float) if C_s is not None else np.zeros((0, n)), C_s is not None, model]
        if strips is not None:
            sa = AK._strip_arrays(strips)
            curves, xst, pc = AK._polar_arrays(strips.model.polar)
            c = strips.model.constants
            from flexwing.aero.models import SQRT_EPS

            mc = np.array([c.A1, c.A2, c.b1, c.b2, c.tau_p, c.tau_f, c.pitch_rate_moment, SQRT_EPS])
            b = np.ascontiguousarray(np.broadcast_to(strips.b, (strips.n_strips,)), float)
            data += [sa["elem"], sa["n1"], sa["n2"], sa["sign"], sa["a34"], sa["a_ac"], sa["chord"], sa["L0"], b,
                     float(strips.speed), float(strips.rho), *curves, *xst, pc, mc]
        else:
            z1, zi = np.zeros(1), np.zeros(1, np.int64)
            dummy = AK.dummy_curve()
            data += [zi, zi, zi, z1, z1, z1, z1, z1, z1, 0.0, 0.0, *dummy, *dummy, np.zeros(4), np.zeros(8)]
        self._fused = tuple(data)
        return self._fused

    def _fused_arguments(self, s, z: np.ndarray, h: float, coef: np.ndarray):
        """The arguments after z of the fused kernels of one step (:mod:`flexwing.system.kernels`),
        or None where they do not serve: without the compiled kernels, for complex-step batches, or
        for a flow that changes with time."""
        from flexwing import compiled

        data = self._fused_data() if compiled.enabled() else None
        if data is None or z.ndim != 1 or np.iscomplexobj(z):
            return None
        got = self.__dict__.get("_arguments_of")  # (the iterations and the accepted state of a step)
        if got is not None and got[0] is s and got[1] == h and got[2] is coef and got[3] is data:
            return got[4]
        if self.residual.flow.increment(s.t + h) is not None:
            return None
        args = (float(h), coef, self.frames(s), s.x, s.p, s.v, s.a, s.vdot, s.X, s.b, s.Xdot, *data)
        self._arguments_of = (s, h, coef, data, args)
        return args

    def fused_step(self, s, z: np.ndarray, h: float, coef: np.ndarray, forces: bool = True):
        """(residual rows in the chart's frames, state parts, diagnostics) of one step by the fused
        compiled kernel (:mod:`flexwing.system.kernels`), or None where it does not apply; without
        ``forces`` the state parts only (the residual and diagnostics zero)."""
        args = self._fused_arguments(s, z, h, coef)
        if args is None:
            return None
        from flexwing.system.kernels import step_residual

        out = step_residual(z, *args, bool(forces))
        r, x, p, v1, vd1, a1, X1, Xd1, b1, root, CL, CD, CM, alpha = out
        diag = {"root_load": root, "cl": CL, "cd": CD, "cm": CM, "alpha": alpha}
        return r, (x, p, v1, vd1, a1, X1, Xd1, b1), diag

    def fused_iterations(self, s, z: np.ndarray, h: float, coef: np.ndarray, control: np.ndarray,
                         weights: np.ndarray):
        """Newton's iterations of one step in one compiled call
        (:func:`flexwing.system.kernels.step_newton`): a function ``(z, tangent, it, tries, e_prev,
        fresh) -> (what, z, it, residual norm, iterations done, diagnostics, state parts of z when
        converged)`` of the integrator's factorised tangent, or None where the fused kernel does not
        apply (as :meth:`fused_step`).  ``control`` = (tolerance, most iterations, refresh after)."""
        args = self._fused_arguments(s, z, h, coef)
        if args is None:
            return None
        from flexwing.system.kernels import step_newton

        args = args + (True,)
        w = np.ascontiguousarray(weights, dtype=float)

        def iterations(z, tangent, it, tries, e_prev, fresh):
            lu, pivots = tangent.lapack_factors()
            out = step_newton(lu, pivots, tangent.T, w, control, int(it), int(tries), float(e_prev), bool(fresh), z,
                              *args)
            what, z, it, norm_r, done, root, CL, CD, CM, alpha = out[:10]
            diag = {"root_load": root, "cl": CL, "cd": CD, "cm": CM, "alpha": alpha}
            return what, z, it, norm_r, done, diag, out[10:]

        return iterations

    # ---- the residual --------------------------------------------------------------------------------
    def evaluate(self, t, state: BeamState, v, vdot, X, Xdot, diagnostics: bool = False):
        """(R (..., n_dof), R_X (..., n_X), extras) without the structural damping (added by the
        integrator, which knows its exact tangent)."""
        r, r_X, extras = self.residual.evaluate(state, v, vdot, X if self.X_shape[1] else None, Xdot, t=t,
                                                damping=False, diagnostics=diagnostics)
        return r, r_X, (extras if diagnostics else None)

    def nodal_velocities(self, state: BeamState, v: np.ndarray, t: float) -> np.ndarray:
        """Nodal velocities (n_node, 6) of the generalised ones (clamps' motion included)."""
        v_n, _ = self.residual.nodal_rates(state, v, np.zeros_like(v), t)
        return v_n

    def steady_states(self, state: BeamState) -> np.ndarray:
        return self.residual.steady_states(state)
