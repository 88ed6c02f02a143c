"""Stability of a free aircraft about trim: the eigenvalues of the linearised free structure with
its rigid-body motions, followed over speed and named.

At each speed the aircraft is trimmed (:mod:`flexwing.analysis.trim`) and the one residual is
linearised about the trimmed state with the trimmed thrust and control deflections held
(:func:`flexwing.system.linear.linearise`: exact M, C, K and the strips' lag states).  The
structure is free, so the eigenvalues hold its rigid-body motions: four neutral ones (position
and heading) and the flight-dynamic modes.  Each eigenvector is named by the share of its kinetic
energy in rigid-body motion (its mass-weighted projection on the six rigid motions about the
centre of gravity, ``rho``) and by which rigid motions carry it:

- ``rho >= 0.5`` (rigid-body motion): among the oscillatory longitudinal ones (surge, heave,
  pitch; damping ratio below 0.9), the lowest in frequency with a surge share of at least a
  fifth is the ``phugoid`` and the most rigid of the others the ``short period`` (failing one, the
  oscillatory longitudinal mode of largest rigid pitch share); the most rigid
  oscillatory lateral one (sideslip, roll, yaw) is the ``dutch roll``; of the real lateral ones the
  slowest is the ``spiral``, and of the real or overdamped ones the one of largest rigid roll
  share (rho times its roll part) the ``roll`` subsidence; an eigenvalue below
  0.01 rad/s is ``neutral`` (position, heading); the rest (real heave and sideslip motions tied
  to the strips' lag states) are ``rigid``;
- ``0.1 <= rho < 0.5``, oscillatory and longitudinal: ``body-freedom`` (a wing bending mode that
  moves the whole aircraft in pitch and heave: the mode of body-freedom flutter);
- otherwise the kind of the in vacuo elastic mode it correlates with (flap, lag, twist, ...).

The rigid aircraft (``rigid=True``) is the same case with every stiffness multiplied by
:data:`flexwing.analysis.trim.RIGID_FACTOR`, trimmed and linearised the same way.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from flexwing.analysis.flutter import _Evaluator, _oscillatory, flutter_sweep
from flexwing.errors import ConvergenceError, InputError
from flexwing.model import Case
from flexwing.results import FlutterResult, SpeedPoint  # noqa: F401
from flexwing.results.trim import StabilityResult
from flexwing.structure.mesh import build_beam
from flexwing.system.aircraft import mass_properties, rigid_body_modes
from flexwing.system.damping import kind_labeller, structural_damping
from flexwing.system.linear import linearise, natural_modes
from flexwing.system.residual import Residual

#: rigid-body share of a mode's kinetic energy above which it is a flight-dynamic mode
RIGID_SHARE = 0.5
#: share above which an elastic longitudinal mode is a body-freedom mode
COUPLED_SHARE = 0.1
#: |s| (rad/s) below which an eigenvalue is neutral (position and heading: a double zero eigenvalue,
#: which round-off splits into +-sqrt(eps)-sized ones)
NEUTRAL = 1e-2
#: damping ratio below which a complex pair is an oscillation (not a split real pair)
OSCILLATING = 0.9

FLIGHT_MODES = ("neutral", "phugoid", "short period", "dutch roll", "roll", "spiral", "pitch", "body-freedom")


class FreeFlightEvaluator(_Evaluator):
    """Trim + eigenvalues at a speed (the ``trim`` approach of :func:`flexwing.analysis.flutter.flutter_sweep`)."""

    divergence = False

    def __init__(self, case: Case, model_name: str | None, n_modes: int, n_basis: int | None = 40, *,
                 rigid: bool = False, load_factor: float = 1.0):
        from flexwing.aero.strips import make_aero_model
        from flexwing.analysis.trim import RIGID_FACTOR

        if not case.is_free:
            raise InputError("case", "stability about trim is for a free aircraft: give it a [body] table",
                             hint="flutter --approach nonlinear analyses a clamped structure")
        self.case = case.stiffened(RIGID_FACTOR) if rigid else case
        # the rigid aircraft is linearised about a trim of the stiffened structure (an equilibrium of
        # the model that is linearised: the undeformed rigid trim is not one, to the stiffness' size)
        self.source_case = self.case
        self.rigid = rigid
        self.load_factor = load_factor
        self.approach = "trim"
        self.u0 = None
        self.beam = build_beam(self.case)
        self.model, _ = make_aero_model(self.case, model_name, self.beam)
        self._deficiency = None
        self.n_modes = n_modes
        self.n_basis = n_basis
        self.gravity = True
        self._frozen = None
        self._last_eq = None
        self._damping_cache = {}
        self.trims: dict[float, object] = {}

    def equilibrium(self, U: float):
        from flexwing.analysis.trim import trim

        tr = trim(self.source_case, speed=U, load_factor=self.load_factor, initial=self._last_eq)
        if not tr.converged and self._last_eq is not None:
            tr = trim(self.source_case, speed=U, load_factor=self.load_factor)
        if not tr.converged:
            raise ConvergenceError(f"trim at U = {U:.4g} m/s did not converge ({tr.message})", result=tr)
        self._last_eq = tr
        self.trims[float(U)] = tr
        return tr

    def structure_about(self, eq):
        key = id(eq)
        if key not in self._damping_cache:
            state = eq.state
            vacuo = Residual(self.case, self.beam, gravity=False)  # the structure alone: rigid motions free
            M = vacuo.mass_matrix(state)
            w2, Phi = natural_modes(vacuo, state, self.n_basis or vacuo.n_dof, load_factor=0.0)
            C = structural_damping(self.case, None, M, (w2[6:], Phi[:, 6:]), labels=kind_labeller(vacuo, state)) \
                if (self.case.damping.ratios or self.case.damping.by_kind) else None
            if self.case.damping.rayleigh_mass:
                C = (C if C is not None else 0.0) + self.case.damping.rayleigh_mass * M
            C = None if C is None else Phi.T @ C @ Phi
            self._damping_cache = {key: (state, None, M, Phi, w2, C, Phi)}
        return self._damping_cache[key]

    def operator_at(self, U: float, eq) -> Residual:
        return Residual(self.case, self.beam, speed=U, model=self.model, gravity=True).with_inputs(
            deflections=eq.deflections if eq.controls and self.case.controls else None,
            thrust=eq.thrust_values if eq.thrust else None,
            steady_motion=None, gravity=eq.gravity if eq.path_angle_deg else None)

    def operator(self, U: float) -> Residual:
        return self.operator_at(U, self._last_eq)

    def at(self, U: float) -> SpeedPoint:
        eq = self.equilibrium(U)
        state, _, M, P, w2, C, _ = self.structure_about(eq)
        lin = linearise(self.operator_at(U, eq), state, basis=P, M=M, damping_reduced=C)
        return SpeedPoint(U, free_flight_eigen(lin, self._translations(eq), U), eq.equilibrium)

    def _translations(self, eq) -> np.ndarray:
        """The rigid translations along x, y, z in the coordinates of the basis (its columns are
        mass-normalised: eta = P^T M t)."""
        state, _, M, P, _, _, _ = self.structure_about(eq)
        t = np.zeros((self.beam.topology.n_dof, 3))
        free = self.beam.topology.free
        for k in range(3):
            t[6 * np.arange(free.size) + k, k] = 1.0  # every free node moves (a hinged node follows its master)
        return P.T @ M @ t

    # ---- which eigenvalues are followed, and their names
    def _shares(self, point: SpeedPoint, vecs: np.ndarray):
        """(rho, e) of eigenvectors (columns of ``vecs``, on the unknowns): the share of their kinetic
        energy in rigid-body motion about the centre of gravity, and its parts along x, y, z and
        about x, y, z."""
        state, _, M, _, _, _, _ = self.structure_about(self.trims[float(point.speed)])
        beam = self.beam
        mp = mass_properties(beam, state)
        Rn = rigid_body_modes(beam, state, mp.cg)  # (6 n_node, 6) nodal
        T = Residual(self.case, beam, gravity=False).transformation(state)  # nodal increments of the unknowns
        Ru = np.linalg.lstsq(T, Rn, rcond=None)[0]  # rigid motions on the unknowns
        mr = Ru.T @ M @ Ru
        out = []
        for j in range(vecs.shape[1]):
            u = vecs[:, j]
            total = float(np.real(np.conj(u) @ M @ u))
            a = np.linalg.solve(mr, Ru.T @ M @ u)
            e = np.real(np.conj(a) * (mr @ a))  # per rigid motion (the cross terms are small about the cg)
            e = np.maximum(e, 0.0)
            rho = float(min(1.0, e.sum() / max(total, 1e-300)))
            out.append((rho, e))
        return out

    def names(self, point: SpeedPoint, values: np.ndarray, vecs: np.ndarray) -> list[str]:
        """The flight-dynamic name of each eigenvalue ("" for the others): see the module docstring."""
        shares = self._shares(point, vecs)
        n = len(values)
        names = [""] * n
        osc = _oscillatory(np.asarray(values))
        rho = np.array([r for r, _ in shares])
        e = np.array([s / max(s.sum(), 1e-300) for _, s in shares]).reshape(n, 6)
        longi = e[:, 0] + e[:, 2] + e[:, 4] >= e[:, 1] + e[:, 3] + e[:, 5]
        mag = np.abs(values)
        zeta = -np.real(values) / np.maximum(mag, 1e-300)
        neutral = mag < NEUTRAL
        rigid = (rho >= RIGID_SHARE) & ~neutral
        for i in np.flatnonzero(neutral):
            names[i] = "neutral"

        def pick(mask, key):
            idx = np.flatnonzero(mask & np.array([not s for s in names]))
            return int(idx[np.argmin(key(idx))]) if idx.size else None

        waves = osc & (np.abs(zeta) < OSCILLATING)
        i = pick(rigid & waves & longi & (e[:, 0] >= 0.2), lambda k: np.abs(values[k].imag))
        if i is not None:
            names[i] = "phugoid"
        i = pick(rigid & waves & longi, lambda k: -rho[k])
        if i is None:  # a heavily damped short period (damping ratio above 0.9)
            i = pick(rigid & osc & longi, lambda k: -rho[k] * e[k, 4])
        if i is not None:
            names[i] = "short period"
        i = pick(rigid & waves & ~longi, lambda k: -rho[k])
        if i is not None:
            names[i] = "dutch roll"
        creep = ~waves  # real, or so damped that it is (a roll subsidence tied to the lag states)
        i = pick(rigid & creep & ~longi & ~osc, lambda k: mag[k])
        if i is not None:
            names[i] = "spiral"
        i = pick(rigid & creep & ~longi, lambda k: -rho[k] * e[k, 3])
        if i is not None:
            names[i] = "roll"
        for i in np.flatnonzero(osc & longi & (rho >= COUPLED_SHARE) & (rho < RIGID_SHARE)):
            if not names[i]:
                names[i] = "body-freedom"
        for i in np.flatnonzero(rigid):  # the rest of the rigid-body motion: lag-coupled subsidence
            if not names[i]:
                names[i] = "rigid"
        return names

    def start_branches(self, eigen, n_modes: int) -> np.ndarray:
        """Every flight-dynamic and body-freedom mode (not the neutral ones), then the ``n_modes``
        lowest oscillatory elastic modes."""
        pt = SpeedPoint(self._first_speed, eigen, None)
        names = self.names(pt, eigen.values, eigen.vectors)
        flight = [i for i, n in enumerate(names) if n and n not in ("neutral", "rigid")]
        osc = [i for i in np.flatnonzero(_oscillatory(eigen.values)) if not names[i]][:n_modes]
        self._start = np.array(flight + osc, int)
        return self._start

    def branch_labels(self, point: SpeedPoint, vecs_first: np.ndarray):
        from flexwing.analysis.flutter import _branch_labels

        names = self.names(point, point.eigen.values[self._start], vecs_first)
        kinds, orders = _branch_labels(self, point, vecs_first)
        out_k, out_o, counts = [], [], {}
        for n, k, o in zip(names, kinds, orders):
            if n:
                counts[n] = counts.get(n, 0) + 1
                out_k.append(n)
                out_o.append(counts[n])
            else:
                out_k.append(k)
                out_o.append(o)
        return out_k, out_o


def free_flight_eigen(lin, translations: np.ndarray, speed: float):
    """Eigenvalues of the linearised free aircraft without its three position coordinates.

    The forces on a free aircraft do not depend on where it is (uniform air, uniform gravity), so
    the columns of the state matrix for a rigid translation of the displacements vanish, and
    each translation adds a zero eigenvalue; with the heading they form a Jordan chain (a turned
    aircraft flying steadily drifts sideways) that round-off splits into spurious eigenvalues of
    size sqrt(eps).  The displacements are therefore taken in the complement S of the
    translations (q = S q', the velocities keep all their components, q' ' = S^T v): the
    translations' zeros are gone, heading is one simple zero eigenvalue.  Returns an
    :class:`~flexwing.solvers.eigen.Eigen` with the displacement part of each eigenvector on the
    unknowns (v / s, or S q' for a zero eigenvalue)."""
    import scipy.linalg as sla

    from flexwing.solvers.eigen import Eigen

    nf, na = lin.n_free, lin.n_aero
    Tq = np.linalg.qr(np.asarray(translations, float))[0]  # orthonormal translation directions
    S = sla.null_space(Tq.T)  # (nf, nf - 3)
    A, B = lin.A, lin.B
    m = S.shape[1]
    n = m + nf + na
    A2 = np.zeros((n, n))
    A2[:m, m:m + nf] = S.T  # q' ' = S^T v
    A2[m:, :m] = A[nf:, :nf] @ S
    A2[m:, m:] = A[nf:, nf:]
    B2 = np.eye(n)
    B2[m:m + nf, m:m + nf] = B[nf:2 * nf, nf:2 * nf]
    A2[m:m + nf] = sla.solve(B2[m:m + nf, m:m + nf], A2[m:m + nf], assume_a="pos")
    w, V = sla.eig(A2, overwrite_a=True, check_finite=False)
    ok = np.isfinite(w) & (w.imag >= -1e-9 * np.maximum(np.abs(w), 1.0))
    w, V = w[ok], V[:, ok]
    vel = V[m:m + nf]
    q = np.where(np.abs(w)[None, :] > 1e-12, vel / np.where(np.abs(w) > 1e-12, w, 1.0)[None, :], S @ V[:m])
    if lin.basis is not None:
        q = lin.basis @ q
    sn = np.linalg.norm(q, axis=0)
    keep = sn > 1e-12 * np.maximum(np.linalg.norm(V, axis=0), 1e-300)
    w, q = w[keep], q[:, keep] / sn[keep]
    order = np.lexsort((w.real, np.abs(w.imag)))
    return Eigen(w[order], q[:, order], speed)


def stability_sweep(case: Case, speeds, *, model: str | None = None, n_modes: int = 6, rigid: bool = False,
                    load_factor: float = 1.0, tolerance: float = 0.01, refine: bool = True, progress=None,
                    n_basis: int | None = 40) -> StabilityResult:
    """Eigenvalues of the free aircraft about trim along ``speeds``, named (see the module
    docstring); ``flutter_speed`` is the first speed at which an elastic or body-freedom branch
    goes unstable."""
    from flexwing.analysis.flutter import _flutter_sweep, check_sweep_options, check_sweep_speeds
    from flexwing.errors import whole_number
    from flexwing.numerics import blas_threads

    speeds = check_sweep_speeds(speeds, first_zero=False, minimum=1)
    check_sweep_options(case, n_modes, None, tolerance)
    if n_basis is not None:
        whole_number(n_basis, "n_basis", 7)  # the six rigid motions and an elastic mode at least
    ev = FreeFlightEvaluator(case, model, n_modes, n_basis, rigid=rigid, load_factor=load_factor)
    ev._first_speed = float(speeds[0])
    with blas_threads(1):
        res = _flutter_sweep(case, speeds, "trim", None, model, n_modes, n_basis, tolerance, refine, progress,
                             evaluator=ev)
    fields = {f.name: getattr(res, f.name) for f in dataclasses.fields(res)}
    trims = tuple(ev.trims[float(p.speed)] for p in res.points)
    return StabilityResult(**fields, trims=trims, rigid=rigid)


__all__ = ["FLIGHT_MODES", "FreeFlightEvaluator", "stability_sweep", "flutter_sweep"]
