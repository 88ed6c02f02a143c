"""An energy-momentum time integrator: Newton, cut-backs and checkpoints of the generalised-α
integrator over the step of :mod:`flexwing.system.energy_momentum`.

Newton's unknowns are the chart's y (the generalised-alpha scheme's strain chart); the step's
equations are written in the nodal increments z.  The iteration matrix is J_z T, J_z the exact
Jacobian in the increments (complex step with the colouring of the step's sparsity pattern: the
residual is analytic, :mod:`flexwing.structure.discrete_gradient`) and T = dz/dy; it is reused over
steps like the generalised-alpha scheme's.  Every step ends with one Newton correction in the
increments in global axes, in which the equations of the linear momentum are linear with rows of
J_z that do not change from step to step: the linear momentum then holds to round-off whatever
the tolerance.
"""

from __future__ import annotations

import numpy as np

from flexwing.numerics import H, cs_jacobian
from flexwing.solvers.integrator import GeneralisedAlpha, StepFailure, StepState, _Tangent


class EnergyMomentum(GeneralisedAlpha):
    """The energy-momentum scheme over an :class:`flexwing.system.energy_momentum.EnergyMomentumSystem`.

    Of ``options`` it uses the Newton and cut-back settings; ``rho_inf`` does not apply (the scheme
    has no numerical dissipation)."""

    def residual(self, s: StepState, y: np.ndarray, h: float, diagnostics: bool = False, node: bool = False):
        return self.sys.residual_of(s, y, h), None

    def _jacobian(self, s: StepState, y: np.ndarray, h: float) -> _Tangent:
        """J = J_z T: the Jacobian in the nodal increments z (sparse, coloured complex step) times
        T = dz/dy, the chart's own Jacobian (complex step)."""
        z = self.sys.increments(s, y, h)
        J = cs_jacobian(lambda D: self.sys.residual_z(s, z + D, h), self.sys.pattern, batched=True).toarray()
        Cd = self.sys.damping_jacobian(s, h)
        if Cd is not None:
            J[: self.nf, : self.nf] += Cd
        nf = self.nf
        D = np.concatenate(((1j * H) * np.eye(nf), np.zeros((nf, y.size - nf))), axis=1)
        T = (self.sys.increments(s, y + D, h)[:, :nf].imag / H).T
        self.stats.tangents += 1
        # J_z in global axes (rows and increments) for the last correction of every step it serves
        Jg = self.sys.frames(s, self.sys.frames(s, J).T).T
        return self._tangent(J, Jg, h, T)

    @staticmethod
    def _tangent(Jz: np.ndarray, Jg: np.ndarray, h: float, T: np.ndarray) -> _Tangent:
        """The iteration matrix J_z T in the chart, and the factors of J_z in global axes."""
        import scipy.linalg as sla

        nf = T.shape[0]
        J = Jz.copy()
        J[:, :nf] = Jz[:, :nf] @ T
        out = _Tangent(J, h, T)
        out.Jz, out.Jg = Jz, Jg
        lu = sla.lu_factor(Jg, check_finite=False)
        out.solve_global = lambda r: sla.lu_solve(lu, r, check_finite=False)
        return out

    def try_step(self, s: StepState, h: float):
        """Newton on one step; if a reused iteration matrix led it astray, once more from the
        predictor with the matrix of this step (undamped, the stiff axial and shear modes that a
        large release rings swing the geometric stiffness from step to step)."""
        try:
            return super().try_step(s, h)
        except StepFailure:
            if not self.stale and self.tangent is not None and self.tangent.h == h:
                raise
        self.tangent = None
        return super().try_step(s, h)

    def predictor(self, s: StepState, h: float) -> np.ndarray:
        return self.sys.predictor(s, h)

    # unknowns_towards (a predictor from a neighbouring trajectory) is the generalised-alpha
    # scheme's: the unknowns are the same chart's

    def _accepted(self, s: StepState, y: np.ndarray, h: float, diag):
        """The converged chart's unknowns, given one last Newton correction in the increments z
        themselves, in global axes: the equations of the linear momentum are linear in those (not
        in the chart's y, nor in the nodes' frames of another step), and their rows of J_z are the
        same at every step, so after it they hold to round-off; the others to the square of the
        tolerance."""
        self.stale = True
        z = self.sys.increments(s, y, h)
        r = self.sys.frames(s, self.sys.residual_z(s, z, h))
        z = z - self.sys.frames(s, self.tangent.solve_global(r), inverse=True)
        self.stats.iterations += 1
        return self.sys.accept(s, z, h, StepState)

    def cache_arrays(self) -> dict:
        out = super().cache_arrays()
        if self.tangent is not None:
            out["tangent_dense"], out["tangent_global"] = self.tangent.Jz, self.tangent.Jg
        return out

    def restore_cache(self, d) -> None:
        super().restore_cache(d)
        if self.tangent is not None:
            self.tangent = self._tangent(self.tangent.J, np.array(d["tangent_global"]), self.tangent.h, self.tangent.T)
