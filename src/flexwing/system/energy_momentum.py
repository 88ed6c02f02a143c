"""The one residual stepped by an energy-momentum scheme (:class:`flexwing.solvers.energy_momentum.EnergyMomentum`).

Every node is a rigid body (mass m, mass centre at R r from the node, inertia J_c about it, reference
axes: :func:`flexwing.structure.discrete_gradient.mass_centres`), the elements join them.  Written
about the mass centres, a body's kinetic energy has no coupling term,

    T = 1/2 m |v_c|^2 + 1/2 W . J_c W,       W = R^T omega (body angular velocity),

and one step from t_n to t_{n+1} = t_n + h is, per free node (Simo & Wong 1991 for the bodies,
Gonzalez 1996 for the elastic forces, :mod:`flexwing.structure.discrete_gradient`):

    x_c,n+1 = x_c,n + h (v_c,n + v_c,n+1) / 2
    R_n+1   = cay(c) R_n,        c = h R_n (W_n + W_n+1) / 2       (spatial Cayley parameter)
    m (v_c,n+1 - v_c,n) / h            = -f_V + f_c
    (R_n+1 J_c W_n+1 - R_n J_c W_n) / h = -m_V + m_c

with [f_V, m_V] the strain energy's discrete gradient over the step (conjugate to dx_c and c), and
[f_c, m_c] the other loads, taken at the midpoint of the step and carried to the mass centre: gravity
m g (exact: its potential is linear in x_c; where the weight's centre is at an offset d from the
mass centre, corrected lumped inertia, also its moment (R_n + R_n+1)/2 d x m g, exact as well:
the Cayley step has R_n+1 - R_n = hat(c) (R_n + R_n+1)/2), the point loads, thrust and air loads of the midpoint
configuration (positions (x_n + x_n+1)/2, rotations halfway, velocities averaged, lag states
averaged, time t_n + h/2) with the moment of each force about the mass centre, and the structural
damping of the averaged velocities.  The lag states follow the implicit midpoint rule,

    (X_n+1 - X_n) / h = G(midpoint).

Without external loads and damping the scheme conserves, for any step size, the linear and angular
momentum and the energy (kinetic + strain + gravity potential) exactly: the linear momentum to
round-off, the angular momentum and the energy to the Newton tolerance.  It is second order, has no numerical dissipation and, being implicit and
energy-conserving, is stable for stiff beams where rho_inf = 1 of the generalised-alpha scheme is
not.  Newton's unknowns are those of the generalised-alpha scheme's strain chart
(:class:`flexwing.system.dynamics.Dynamics`: the stiff axial and shear strains are unknowns of their
own, so that a reused iteration matrix stays good as the structure turns); the equations are
written in the increments [dx_c, c] of every free node, in its frame at t_n, and X_n+1.
"""

from __future__ import annotations

import numpy as np

from flexwing.errors import InputError
from flexwing.structure.beam import BeamState, external_forces
from flexwing.structure.discrete_gradient import mass_centres, start_of_step, step_forces
from flexwing.structure.rotations import cross, matTvec, matvec, quat_conj, quat_mul, quat_to_matrix
from flexwing.system.dynamics import Dynamics


def cayley_quaternion(c: np.ndarray) -> np.ndarray:
    """The unit quaternion of the Cayley rotation cay(hat c) = (I - hat c / 2)^-1 (I + hat c / 2):
    (1, c / 2) / sqrt(1 + |c|^2 / 4) (a rotation by 2 atan(|c| / 2) about c)."""
    q = np.concatenate((np.ones(c.shape[:-1] + (1,)), 0.5 * c), axis=-1)
    return q / np.sqrt(1.0 + 0.25 * np.einsum("...i,...i->...", c, c))[..., None]


def check_supported(residual) -> None:
    """Raise an :class:`InputError` naming what the energy-momentum scheme does not march."""
    topo, beam = residual.topology, residual.beam
    why = None
    if topo.hinges:
        why = "the structure has hinges"
    elif beam.consistent is not None:
        why = "the elements have consistent or cubic inertia"
    elif residual.linear:
        why = "the structure is linear"
    elif residual.strips is not None and residual.strips.apparent_mass:
        why = "the aerodynamic model has apparent mass"
    elif np.any((beam.mass <= 0) & np.any((beam.S != 0) | (beam.kinetic_S != 0), axis=1)):
        why = "a node without mass has a first moment of mass"
    if why is not None:
        raise InputError("scheme", f"the energy-momentum scheme marches lumped nodal bodies without hinges, "
                         f"apparent mass or a linear structure, and {why}", value="energy-momentum",
                         hint="march it with the generalised-alpha scheme")


class EnergyMomentumSystem:
    """A :class:`flexwing.system.residual.Residual` in the form the energy-momentum step needs (see
    the module docstring); what the step shares with the generalised-alpha scheme (the pattern of
    its Jacobian, the weights of its unknowns, the consistent start, the diagnostics) is the
    :class:`Dynamics` of the same residual."""

    def __init__(self, residual):
        check_supported(residual)
        self.residual = residual
        self.dynamics = Dynamics(residual)
        self.beam = residual.beam
        self.topology = residual.topology
        self.n_free = residual.n_dof
        self.X_shape = residual.X_shape
        self.pattern = self.dynamics.pattern
        self.weights = self.dynamics.weights
        self.damping = residual.damping
        self.r, self.Jc = mass_centres(self.beam)
        # where the weight's first moments differ from the kinetic ones (corrected lumped inertia):
        # the weight m g acts at an offset (S - S_kinetic) / m from the mass centre
        self.weight_offset = self.beam.weight_offset if np.any(residual.g) else None
        self._nX = int(np.prod(self.X_shape)) if self.X_shape[1] else 0

    # what the consistent start and the diagnostics take from the generalised-alpha system
    def clamp_state(self, t):
        return self.dynamics.clamp_state(t)

    def evaluate(self, t, state, v, vdot, X, Xdot, diagnostics=False):
        return self.dynamics.evaluate(t, state, v, vdot, X, Xdot, diagnostics)

    # the chart of Newton's unknowns is the generalised-alpha scheme's
    def chart_coordinates(self, s, dq):
        return self.dynamics.chart_coordinates(s, dq)

    def chart_memory(self, y):
        return self.dynamics.chart_memory(y)

    # ---- the step --------------------------------------------------------------------------------
    def _start(self, s):
        """Quantities of t_n: directors, mass centres, nodal velocities, centre velocities, W."""
        got = getattr(self, "_start_of", None)
        if got is not None and got[0] is s:
            return got[1]
        topo = self.topology
        R0 = quat_to_matrix(s.p)
        rc0 = matvec(R0, self.r)
        v_n = self.dynamics.nodal_velocities(s.beam_state, s.v, s.t)
        vc0 = v_n[:, :3] + cross(v_n[:, 3:], rc0)
        W0 = matTvec(R0, v_n[:, 3:])
        out = (R0, s.x + rc0, v_n, vc0, W0, topo.free, start_of_step(self.beam, R0, s.x + rc0, self.r))
        self._start_of = (s, out)
        return out

    def _end(self, s, z, h):
        """Configuration and rates at t_{n+1} of the unknowns z = [dx_c, c per free node, X_{n+1}]
        (leading axes batch, complex-safe)."""
        topo = self.topology
        R0, xc0, v0, vc0, W0, free, start = self._start(s)
        F = free.size
        batch = z.shape[:-1]
        Y = z[..., : 6 * F].reshape(batch + (F, 2, 3))  # in each node's frame at t_n
        dxc, c = matvec(R0[free], Y[..., 0, :]), matvec(R0[free], Y[..., 1, :])
        t1 = s.t + h
        xf, pf = self.clamp_state(t1)
        dt = np.result_type(z, float)
        p1 = np.array(np.broadcast_to(s.p, batch + s.p.shape), dt)
        p1[..., free, :] = quat_mul(cayley_quaternion(c), s.p[free])
        p1[..., topo.fixed, :] = pf
        R1 = quat_to_matrix(p1)
        rc1 = matvec(R1, self.r)
        xc1 = np.empty(batch + xc0.shape, dt)
        xc1[..., free, :] = xc0[free] + dxc
        xc1[..., topo.fixed, :] = xf + rc1[..., topo.fixed, :]
        x1 = xc1 - rc1
        v1 = np.zeros(batch + v0.shape, dt)
        vc1 = np.zeros(batch + vc0.shape, dt)
        vc1[..., free, :] = 2.0 * dxc / h - vc0[free]
        W1 = np.zeros(batch + W0.shape, dt)
        W1[..., free, :] = 2.0 * matTvec(R0[free], c) / h - W0[free]
        w1 = matvec(R1, W1)
        v1[..., free, 3:] = w1[..., free, :]
        v1[..., free, :3] = vc1[..., free, :] - cross(w1[..., free, :], rc1[..., free, :])
        if topo.fixed.size:
            v1[..., topo.fixed, :] = self.residual.clamp_motion(t1)[2]
        X1 = z[..., 6 * F:].reshape(batch + s.X.shape)
        return p1, R1, x1, xc1, v1, vc1, W1, X1

    def increments(self, s, y, h):
        """The increments z = [dx_c, c in each free node's frame at t_n, X_{n+1}] of the chart's
        unknowns y (:class:`Dynamics`: the element strains and the rotation increments; leading
        axes batch, complex-safe)."""
        R0, xc0, v0, vc0, W0, free, start = self._start(s)
        nf = self.n_free
        state, _ = self.dynamics.configuration(s, y[..., :nf], s.t + h)
        p1 = state.p[..., free, :]
        xc1 = state.x[..., free, :] + matvec(quat_to_matrix(p1), self.r[free])
        q = quat_mul(p1, quat_conj(s.p[free]))
        q = np.where(q[..., :1].real < 0, -q, q)
        c = 2.0 * q[..., 1:] / q[..., :1]  # the Cayley parameter of the increment
        Y = matTvec(R0[free], np.stack((xc1 - xc0[free], c), axis=-2).swapaxes(-2, -3)).swapaxes(-2, -3)
        return np.concatenate((Y.reshape(y.shape[:-1] + (-1,)), y[..., nf:]), axis=-1)

    def frames(self, s, a: np.ndarray, *, inverse: bool = False) -> np.ndarray:
        """Rows or increments (first axis n_free + n_X) turned from the free nodes' frames at t_n
        into global axes (``inverse``: back)."""
        R0 = self._start(s)[0][self.topology.free]
        nf = self.n_free
        head = a[:nf].reshape((-1, 2, 3) + a.shape[1:])
        spec = "nji,nkj...->nki..." if inverse else "nij,nkj...->nki..."
        return np.concatenate((np.einsum(spec, R0, head).reshape((nf,) + a.shape[1:]), a[nf:]))

    def residual_of(self, s, y, h):
        """Residual rows (n_free + n_X,) of the step for the chart's unknowns ``y`` (real)."""
        return self.residual_z(s, self.increments(s, y, h), h)

    def residual_z(self, s, z, h):
        """Residual rows (..., n_free + n_X) of the step for the increments ``z`` (leading axes
        batch, complex-safe)."""
        res, beam = self.residual, self.beam
        R0, xc0, v0, vc0, W0, free, start = self._start(s)
        p1, R1, x1, xc1, v1, vc1, W1, X1 = self._end(s, z, h)
        batch = z.shape[:-1]
        m = beam.mass[free, None]
        grad = step_forces(beam, R0, R1, xc0, xc1, self.r, start)
        r_x = m * (vc1[..., free, :] - vc0[free]) / h + grad[..., free, :3] - m * res.g
        Jc = self.Jc[free]
        pi1 = matvec(R1[..., free, :, :], matvec(Jc, W1[..., free, :]))
        pi0 = matvec(R0[free], matvec(Jc, W0[free]))
        r_t = (pi1 - pi0) / h + grad[..., free, 3:]
        # the other loads at the midpoint, at the nodes, carried to the mass centres
        tm = s.t + 0.5 * h
        pm = s.p + p1
        pm = pm / np.sqrt(np.einsum("...i,...i->...", pm, pm))[..., None]
        mid = BeamState(0.5 * (s.x + x1), pm, s.phi)
        vm = 0.5 * (v0 + v1)
        f = np.zeros(batch + (beam.n_node, 6), np.result_type(z, float))
        if res.point_loads:
            f = f + external_forces(beam, mid, gravity_scale=0.0)
        if res.dead_load is not None:
            f = f + res.dead_load
        thrust = res._thrust_loads(mid)
        if thrust is not None:
            f = f + thrust
        if self.damping is not None:
            v_gen = 0.5 * (s.v + v1[..., free, :].reshape(batch + (-1,)))
            f[..., free, :] -= (v_gen @ self.damping.T).reshape(batch + (-1, 6))
        r_X = np.zeros(batch + (0,), f.dtype)
        if res.strips is not None:
            n_s = self.X_shape[1]
            Xm = 0.5 * (s.X + X1)
            fa, dX, _, _ = res.strips.evaluate(mid, vm[..., :3], vm[..., 3:], Xm if n_s else None,
                                               gust=res.flow.increment(tm), controls=res.control_increments(tm))
            f = f + fa
            if n_s:
                r_X = ((X1 - s.X) / h - dX.reshape(X1.shape)).reshape(batch + (-1,))
        rm = matvec(0.5 * (R0 + R1), self.r)  # the mass centre's offset of the step (exact work)
        r_x = r_x - f[..., free, :3]
        r_t = r_t - f[..., free, 3:] - cross(f[..., free, :3], rm[..., free, :])
        if self.weight_offset is not None:  # the weight's moment about the mass centre, of the step
            dW = matvec(0.5 * (R0[free] + R1[..., free, :, :]), self.weight_offset[free])
            r_t = r_t - cross(dW, np.broadcast_to(res.g, dW.shape))
        rows = matTvec(R0[free][:, None], np.stack((r_x, r_t), axis=-2))  # into each node's frame at t_n
        return np.concatenate((rows.reshape(batch + (-1,)), r_X), axis=-1)

    def accept(self, s, z, h, step_state):
        """The StepState at t_{n+1} of the converged increments ``z`` (``step_state``: its class)."""
        R0, xc0, v0, vc0, W0, free, start = self._start(s)
        p1, R1, x1, xc1, v1, vc1, W1, X1 = self._end(s, z, h)
        p1 = p1 / np.linalg.norm(p1, axis=1)[:, None]
        v_gen = v1[free].reshape(-1)
        vd = (v_gen - s.v) / h  # the secant: the scheme carries no accelerations
        t1 = s.t + h
        state = BeamState(x1, p1, np.array(s.phi, float))
        Xd = np.zeros_like(X1)
        _, r_X, diag = self.evaluate(t1, state, v_gen, vd, X1, Xd, True)
        if self._nX:
            Xd = -r_X.reshape(X1.shape)
        return step_state(t1, x1, p1, v_gen, vd, vd.copy(), X1, Xd, np.zeros_like(X1), None,
                          np.array(s.phi, float)), diag

    def predictor(self, s, h):
        """The chart's unknowns of the motion at the rates of t_n (h v + h^2 vdot / 2 per node, the
        rotation alike; X + h Xdot)."""
        dq = h * s.v + 0.5 * h * h * s.vdot
        return np.concatenate((self.chart_coordinates(s, dq), (s.X + h * s.Xdot).reshape(-1)))

    def damping_jacobian(self, s, h):
        """d(residual)/dz of the damping forces, to the first order of the step (the velocities at
        t_{n+1} are 2 dz / h - v_n, their average 1 / h per unknown), in the nodes' frames at t_n."""
        if self.damping is None:
            return None
        R0 = self._start(s)[0][self.topology.free]
        F = R0.shape[0]
        C = self.damping.reshape(F, 2, 3, F, 2, 3)
        return np.einsum("nji,nkjmlc,mcd->nkimld", R0, C, R0).reshape(6 * F, 6 * F) / h
