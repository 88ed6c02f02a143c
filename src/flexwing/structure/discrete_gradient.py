"""The strain energy's discrete gradient over a time step: the elastic forces of an
energy-momentum scheme (:mod:`flexwing.system.energy_momentum`).

Symbols (those of :mod:`flexwing.structure.beam`, and):

- ``R``   nodal rotations relative to the reference as director triads, ``(n_node, 3, 3)``
          (column k is the director d_k = R e_k); at the midpoint of a step the average
          R_m = (R_n + R_{n+1}) / 2, which is not a rotation
- ``r``   offset of a nodal body's mass centre from its node, reference axes (``S / m``; 0 for a
          node without mass); ``x_c = x + R r`` the centre's position
- ``pi``  the 12 invariants of an element, quadratic in the centres and the directors:

      A = R_1^T R_2,     b = R_1^T (x_c2 - x_c1) / L0

  unchanged by any rigid motion of the whole structure.

On the rotation group the element's strain energy is a function of its invariants,

      Lambda_1^T Lambda_2 = E^T A E = exp(hat psi),   kappa = psi / L0,
      Lambda_1^T (x_2 - x_1) = E^T (L0 b - A r_2 + r_1),
      Gamma = exp(-hat psi / 2) Lambda_1^T (x_2 - x_1) / L0 - e2,     W = 1/2 L0 eps^T C eps,

the strain energy of the beam element exactly (E the element's reference frame).  Off the group,
psi is read from the unit quaternion closest to the matrix E^T A E (its trace and skew part), a
smooth extension.

The discrete gradient of Gonzalez (1996) on the invariants,

      Wbar' = W'(pi_m) + [W(pi_1) - W(pi_0) - W'(pi_m) . dpi] / (dpi . dpi) dpi,

makes W(pi_1) - W(pi_0) = Wbar' . dpi exactly; as pi is quadratic, dpi = Dpi(q_m) dq exactly for
the increment dq of the centres and directors, so the generalised forces Dpi(q_m)^T Wbar' do the
work W_1 - W_0 over the step, whatever its size.  The directors of a node turned by the Cayley
rotation R_{n+1} = cay(c) R_n move by exactly dR = hat(c) R_m, so these forces are conjugate to
(dx_c, c) at every node.  And since Dpi(q_m) vanishes on the rigid motions of the midpoint
configuration, they have no resultant force nor moment about any point (Gonzalez 1996;
Simo, Tarnow & Doblaré 1995; Romero & Armero 2002; Betsch & Steinmann 2002).
"""

from __future__ import annotations

import numpy as np

from flexwing.structure.beam import E2, _kernel_ends
from flexwing.structure.mesh import BeamModel
from flexwing.structure.rotations import cross, matTvec, matvec, quat_sqrt, quat_to_matrix, rotvec_from_quat

#: below this size of the (scaled) invariant increment the midpoint gradient is the discrete
#: gradient: the correction it leaves out is of order |dpi|^3 of the energy
SMALL_INCREMENT = 1e-8
#: the step of the central differences of the energy's gradient at the midpoint (invariants O(1))
GRADIENT_STEP = 3e-3


def mass_centres(beam: BeamModel) -> tuple[np.ndarray, np.ndarray]:
    """(r, J_c): every nodal body's mass-centre offset ``S / m`` (n_node, 3) and its inertia tensor
    about its mass centre (n_node, 3, 3), reference axes (parallel-axis theorem): the centres of
    the kinetic energy (``beam.kinetic_S``; the weight's may differ, ``beam.S``)."""
    m = beam.mass
    has_mass = m > 0
    S = beam.kinetic_S
    r = np.zeros_like(S)
    r[has_mass] = S[has_mass] / m[has_mass, None]
    rr = np.einsum("ni,ni->n", r, r)
    Jc = beam.J - m[:, None, None] * (rr[:, None, None] * np.eye(3) - r[:, :, None] * r[:, None, :])
    return r, Jc


def _ends(beam: BeamModel):
    """The first and second node of every element (the index arrays the beam kernels keep)."""
    return _kernel_ends(beam)[:2]


def invariants(beam: BeamModel, R: np.ndarray, xc: np.ndarray) -> np.ndarray:
    """The elements' invariants (..., n_elem, 12) = [A (row-major), b] of directors ``R`` (..., n_node, 3, 3)
    and mass centres ``xc`` (..., n_node, 3)."""
    n1, n2 = _ends(beam)
    R1, R2 = R[..., n1, :, :], R[..., n2, :, :]
    A = np.einsum("...ki,...kj->...ij", R1, R2)
    b = matTvec(R1, xc[..., n2, :] - xc[..., n1, :]) / beam.L0[:, None]
    return np.concatenate((A.reshape(A.shape[:-2] + (9,)), b), axis=-1)


def _quat_of_matrix(M: np.ndarray) -> np.ndarray:
    """The unit quaternion (w >= 0) read from a matrix near a rotation of less than 180 deg:
    w = sqrt(1 + tr M) / 2, v = axial(M - M^T) / (4 w), normalised (analytic, complex-safe)."""
    w = 0.5 * np.sqrt(1.0 + M[..., 0, 0] + M[..., 1, 1] + M[..., 2, 2])
    v = np.stack((M[..., 2, 1] - M[..., 1, 2], M[..., 0, 2] - M[..., 2, 0], M[..., 1, 0] - M[..., 0, 1]),
                 axis=-1) / (4.0 * w[..., None])
    q = np.concatenate((w[..., None], v), axis=-1)
    return q / np.sqrt(np.einsum("...i,...i->...", q, q))[..., None]


def element_energy(beam: BeamModel, pi: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Strain energy of every element (..., n_elem) as a function of its invariants ``pi``."""
    n1, n2 = _ends(beam)
    E = beam.__dict__.get("_element_frames0")
    if E is None:  # (n_elem, 3, 3) the element reference frames
        E = quat_to_matrix(beam.E_quat)
        object.__setattr__(beam, "_element_frames0", E)
    L0 = beam.L0
    A = pi[..., :9].reshape(pi.shape[:-1] + (3, 3))
    b = pi[..., 9:]
    rel = np.swapaxes(E, -1, -2) @ A @ E
    q = _quat_of_matrix(rel)
    psi = rotvec_from_quat(q)
    a = L0[:, None] * b - (A @ r[n2][:, :, None])[..., 0] + r[n1]  # R_1^T (x_2 - x_1)
    half = quat_to_matrix(quat_sqrt(q))
    Gamma = (np.swapaxes(E @ half, -1, -2) @ a[..., None])[..., 0] / L0[:, None] - E2
    eps = np.concatenate((Gamma, psi / L0[:, None]), axis=-1)
    return 0.5 * L0 * np.sum(eps * (beam.C @ eps[..., None])[..., 0], axis=-1)


def energy_gradient(beam: BeamModel, pi: np.ndarray, r: np.ndarray) -> np.ndarray:
    """dW/dpi (..., n_elem, 12) at the invariants ``pi`` (..., n_elem, 12) by the fourth-order central
    difference of step ``GRADIENT_STEP``: analytic in ``pi`` (so the step's residual takes complex
    steps), within about 1e-12 of the gradient.  Any such approximation keeps the discrete gradient
    exact (its correction term makes up the difference): it only has to be consistent."""
    d = GRADIENT_STEP
    D = (d * np.eye(12)).reshape((12,) + (1,) * (pi.ndim - 1) + (12,))

    def odd(k):  # W(pi + k D) - W(pi - k D)
        return element_energy(beam, pi[None] + k * D, r) - element_energy(beam, pi[None] - k * D, r)

    return np.moveaxis((8.0 * odd(1.0) - odd(2.0)) / (12.0 * d), 0, -1)


def discrete_gradient(beam: BeamModel, pi0: np.ndarray, pi1: np.ndarray, r: np.ndarray, W0: np.ndarray | None = None):
    """(Wbar' (n_elem, 12), W_1 - W_0 (n_elem,)): Gonzalez's discrete gradient of every element's
    energy between the invariants ``pi0`` (n_elem, 12) and ``pi1`` (..., n_elem, 12: leading axes batch,
    complex-safe); ``W0``: the energies at ``pi0`` if known."""
    W0 = element_energy(beam, pi0, r) if W0 is None else W0
    W1 = element_energy(beam, pi1, r)
    g = energy_gradient(beam, 0.5 * (pi0 + pi1), r)
    d = pi1 - pi0
    dd = np.einsum("...ei,...ei->...e", d, d)
    big = dd.real > SMALL_INCREMENT**2
    corr = np.where(big, (W1 - W0 - np.einsum("...ei,...ei->...e", g, d)) / np.where(big, dd, 1.0), 0.0)
    return g + corr[..., None] * d, W1 - W0


def start_of_step(beam: BeamModel, R0: np.ndarray, xc0: np.ndarray, r: np.ndarray):
    """(invariants, element energies) of the configuration at the start of a step (real)."""
    pi0 = invariants(beam, R0, xc0)
    return pi0, element_energy(beam, pi0, r)


def step_forces(beam: BeamModel, R0: np.ndarray, R1: np.ndarray, xc0: np.ndarray, xc1: np.ndarray,
                r: np.ndarray, start=None) -> np.ndarray:
    """The discrete gradient of the strain energy over a step, on the nodes (n_node, 6): [dV/dx_c,
    dV/dc] with c the spatial Cayley parameter of each node's rotation increment, so that

        V_1 - V_0 = sum_i (f_i . (x_c1 - x_c0)_i + m_i . c_i)      exactly.

    The elastic forces of the step are minus these.  ``R0, R1``: directors at t_n and t_{n+1}
    (n_node, 3, 3; those of t_{n+1} may carry leading batch axes and be complex), ``xc0, xc1`` mass centres, ``r`` the mass-centre offsets (:func:`mass_centres`);
    ``start``: (invariants, energies) of t_n if known (:func:`start_of_step`)."""
    n1, n2 = _ends(beam)
    pi0, W0 = start_of_step(beam, R0, xc0, r) if start is None else start
    gbar, _ = discrete_gradient(beam, pi0, invariants(beam, R1, xc1), r, W0)
    Rm = 0.5 * (R0 + R1)
    xm = 0.5 * (xc0 + xc1)
    GA = gbar[..., :9].reshape(gbar.shape[:-1] + (3, 3))
    R1m, R2m = Rm[..., n1, :, :], Rm[..., n2, :, :]
    # A . dA = -ax(R_1m GA R_2m^T) . (c_2 - c_1): dA = R_1m^T hat(c_2 - c_1) R_2m
    B = R1m @ GA @ np.swapaxes(R2m, -1, -2)
    ax = np.stack((B[..., 1, 2] - B[..., 2, 1], B[..., 2, 0] - B[..., 0, 2], B[..., 0, 1] - B[..., 1, 0]), axis=-1)
    # g_b . db = f . (dx_c2 - dx_c1) - c_1 . (dx_m x f):  db = R_1m^T (d(x_c2 - x_c1) - c_1 x dx_m) / L0
    f = matvec(R1m, gbar[..., 9:]) / beam.L0[:, None]
    dxm = xm[..., n2, :] - xm[..., n1, :]
    out = np.zeros(f.shape[:-2] + (beam.n_node, 6), dtype=np.result_type(R1, xc1, float))
    np.add.at(out, (Ellipsis, n1, slice(0, 3)), -f)
    np.add.at(out, (Ellipsis, n2, slice(0, 3)), f)
    np.add.at(out, (Ellipsis, n1, slice(3, 6)), ax - cross(dxm, f))
    np.add.at(out, (Ellipsis, n2, slice(3, 6)), -ax)
    return out
