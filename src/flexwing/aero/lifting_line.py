"""Steady lifting line on the deformed wing: Weissinger's three-quarter-chord method.

Each strip j carries a horseshoe vortex of circulation ``Gamma_j``: a bound segment along the
quarter-chord line between the strip's end points ``A_j -> B_j`` and two semi-infinite trailing
legs along the free-stream direction ``d`` (into ``A_j`` from downstream infinity, out of ``B_j``
to it).  Strip i is collocated at ``P_i`` (its three-quarter-chord point, or the midpoint of its
bound segment for Prandtl's variant) with unit normal ``n_i``.

Symbols (Katz & Plotkin, *Low-Speed Aerodynamics*, 2nd ed. 2001, §2.11 and §12.3; Weissinger,
NACA TM 1120, 1947):

``r0 = B - A``, ``r1 = P - A``, ``r2 = P - B``; ``eps`` the core radius (m);
segment (Biot-Savart), per unit circulation::

    q_AB(P) = 1/(4 pi) (r1 x r2) / (|r1 x r2|^2 + eps^2 |r0|^2) r0 . (r1/|r1| - r2/|r2|)    (1)

semi-infinite leg from A along d, per unit circulation (the limit B = A + L d, L -> inf)::

    q_A,inf(P) = 1/(4 pi) (d x r1) / (|d x r1|^2 + eps^2) (1 + d . r1/|r1|)                 (2)

horseshoe ``q_j = -q_A,inf + q_AB + q_B,inf``; with a mirror plane (point p, unit normal m,
reflection ``R x = x - 2 ((x - p) . m) m``) the image horseshoe runs ``R B -> R A`` with legs
along ``R d`` (reflected and reversed, so the normal velocity through the plane vanishes)::

    A_ij = n_i . q_j(P_i)  [+ n_i . q_j^image(P_i)]                                         (3)

A 2-D strip of chord c_j already contains the normal velocity that an infinite straight bound
vortex induces at its own 3/4 chord, half a chord behind it::

    w2D_j = -Gamma_j / (pi c_j)                   (Weissinger: collocation at 3/4 chord)
    w2D_j = 0                                     (Prandtl: collocation on the bound line)    (4)

The induced angle is the rest, the part of the 3-D normal velocity the strip does not contain::

    alpha_i,i = (sum_j A_ij Gamma_j - w2D_i) / U_i = (K Gamma)_i / U_i,
    K = A + diag(1/(pi c))   (Weissinger),   K = A   (Prandtl)                               (5)

and each strip's section model takes ``alpha_34 + alpha_i`` as its angle; the circulation is
Kutta-Joukowski's ``Gamma_i = 1/2 U_i c_i CL_i``.  With the flat plate, CL = 2 pi (alpha +
alpha_i) and Eq. 5 is exactly Weissinger's flow tangency ``U alpha + (A Gamma)_i = 0`` at the
3/4 chord; for an infinite straight wing the trailing legs cancel and alpha_i = 0 for any
polar.  For the coupled problem the induced angles are unknowns of the residual::

    r_i = alpha_i,i - (K (1/2 U c CL(alpha_34 + alpha_i)))_i / U_i                           (6)

Every function is complex-step safe in every geometric input (positions, normals, free-stream
direction, chords): norms are ``sqrt(x . x)`` (analytic), no branch depends on a value, and the
core makes Eqs. 1-2 finite (zero) on the filament itself.  Eq. 1 is singular only at the
segment's end points, Eq. 2 at its start point; collocation points never lie there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum

import numpy as np

from flexwing.errors import InputError

FOUR_PI = 4.0 * math.pi
CORE_FRACTION = 1e-3  # default core radius: this fraction of the shortest bound segment or chord


class Collocation(Enum):
    """Where strip i is collocated (and so which 2-D self-induction Eq. 4 removes)."""

    THREE_QUARTER_CHORD = "weissinger"
    BOUND_LINE = "prandtl"


@dataclass(frozen=True)
class MirrorPlane:
    """A plane of symmetry (point, unit normal): the wind-tunnel wall or the aircraft centre line.
    The default is the plane y = 0 with normal e_y (a wing clamped at y = 0)."""

    point: tuple = (0.0, 0.0, 0.0)
    normal: tuple = (0.0, 1.0, 0.0)

    def __post_init__(self):
        n = np.asarray(self.normal, dtype=float)
        p = np.asarray(self.point, dtype=float)
        if n.shape != (3,) or p.shape != (3,) or not (np.all(np.isfinite(n)) and np.all(np.isfinite(p))):
            raise InputError("aero.mirror", "the mirror plane needs a finite point and normal of three components",
                             value=(self.point, self.normal))
        norm = float(np.sqrt(n @ n))
        if norm < 1e-12:
            raise InputError("aero.mirror", "the normal of the mirror plane is zero", value=self.normal)
        object.__setattr__(self, "point", tuple(p.tolist()))
        object.__setattr__(self, "normal", tuple((n / norm).tolist()))

    def reflect(self, x):
        """R x = x - 2 ((x - p) . m) m, over the last axis (points)."""
        m = np.asarray(self.normal)
        return x - 2.0 * (((x - np.asarray(self.point)) @ m)[..., None]) * m

    def reflect_vector(self, v):
        """The reflection of a direction (no translation)."""
        m = np.asarray(self.normal)
        return v - 2.0 * ((v @ m)[..., None]) * m


# ---------------------------------------------------------------------------------------------
# Biot-Savart kernels (complex-safe)
# ---------------------------------------------------------------------------------------------
def _dot(a, b):
    return np.einsum("...i,...i->...", a, b)


def _cross(a, b):
    return np.stack((a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                     a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
                     a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]), axis=-1)


def _norm(a):
    return np.sqrt(_dot(a, a))


def segment_velocity(P, A, B, *, core_radius=0.0):
    """Velocity (..., 3) induced at P per unit circulation of the straight segment A -> B
    (Eq. 1; arrays broadcast over leading axes).  ``core_radius`` eps (m): the velocity at
    distance h from the segment's line is scaled by h^2/(h^2 + eps^2)."""
    r0, r1, r2 = B - A, P - A, P - B
    c = _cross(r1, r2)
    den = _dot(c, c) + (core_radius * core_radius) * _dot(r0, r0)
    along = _dot(r0, r1 / _norm(r1)[..., None] - r2 / _norm(r2)[..., None])
    return c * (along / (FOUR_PI * den))[..., None]


def semi_infinite_velocity(P, A, d, *, core_radius):
    """Velocity (..., 3) induced at P per unit circulation of the semi-infinite straight vortex
    that starts at A and runs to infinity along the unit vector d (Eq. 2); ``core_radius`` in m."""
    r = P - A
    c = _cross(d, r)
    den = _dot(c, c) + core_radius * core_radius
    return c * ((1.0 + _dot(d, r) / _norm(r)) / (FOUR_PI * den))[..., None]


def horseshoe_velocity(P, A, B, d, *, core_radius=0.0):
    """Velocity (..., 3) at P per unit circulation of the horseshoe: a leg from downstream
    infinity into A, the bound segment A -> B and a leg from B to downstream infinity along d."""
    eps = core_radius
    return (segment_velocity(P, A, B, core_radius=eps) + semi_infinite_velocity(P, B, d, core_radius=eps)
            - semi_infinite_velocity(P, A, d, core_radius=eps))


def default_core_radius(ends, chord=None) -> float:
    """CORE_FRACTION times the shortest bound segment (and chord): a fixed number (real parts
    only, so it carries no derivative), far below every collocation distance."""
    ends = np.asarray(ends).real
    r0 = ends[..., 1, :] - ends[..., 0, :]
    scale = float(np.min(np.sqrt(np.sum(r0 * r0, axis=-1))))
    if chord is not None:
        scale = min(scale, float(np.min(np.asarray(chord).real)))
    return CORE_FRACTION * scale


# ---------------------------------------------------------------------------------------------
# influence matrix and the induced-angle operator
# ---------------------------------------------------------------------------------------------
def _as_geometry(ends, points, normals, freestream):
    ends, points, normals, d = (np.asarray(a) for a in (ends, points, normals, freestream))
    n = points.shape[0] if points.ndim == 2 else -1
    if ends.shape != (n, 2, 3) or points.shape != (n, 3) or normals.shape != (n, 3) or d.shape != (3,):
        raise InputError("lifting_line", "expected ends (n, 2, 3), points (n, 3), normals (n, 3) and a "
                         "free-stream direction (3,)",
                         value=(ends.shape, points.shape, normals.shape, d.shape))
    return ends, points, normals, d / _norm(d)


def velocity_matrix(ends, points, freestream, *, mirror: MirrorPlane | None = MirrorPlane(),
                    core_radius: float | None = None):
    """(n_points, n_strips, 3): velocity at each point per unit circulation of each horseshoe,
    with its mirror image if ``mirror`` is given."""
    ends, d = np.asarray(ends), np.asarray(freestream)
    d = d / _norm(d)
    eps = default_core_radius(ends) if core_radius is None else core_radius
    P = np.asarray(points)[:, None, :]
    A, B = ends[None, :, 0, :], ends[None, :, 1, :]
    q = horseshoe_velocity(P, A, B, d, core_radius=eps)
    if mirror is not None:
        q = q + horseshoe_velocity(P, mirror.reflect(B), mirror.reflect(A), mirror.reflect_vector(d),
                                   core_radius=eps)
    return q


def influence_matrix(ends, points, normals, freestream, *, mirror: MirrorPlane | None = MirrorPlane(),
                     core_radius: float | None = None):
    """A (n, n): normal velocity at each strip's collocation point per unit circulation of each
    strip's horseshoe (Eq. 3).

    ``ends`` (n, 2, 3) the quarter-chord end points of each strip's bound segment (root-side
    first, so that a positive circulation lifts a wing whose span runs along +y), ``points``
    (n, 3) the collocation points, ``normals`` (n, 3) unit normals (up), ``freestream`` (3,)
    the direction of the trailing legs; ``mirror`` the plane of symmetry (None: no image);
    ``core_radius`` (m) default :func:`default_core_radius`."""
    ends, points, normals, d = _as_geometry(ends, points, normals, freestream)
    q = velocity_matrix(ends, points, d, mirror=mirror, core_radius=core_radius)
    return _dot(q, normals[:, None, :])


def self_induced_2d(chord, collocation: Collocation = Collocation.THREE_QUARTER_CHORD):
    """Normal velocity per unit circulation that a 2-D strip induces at its own collocation
    point (Eq. 4): -1/(pi c) at the 3/4 chord, 0 on the bound line."""
    chord = np.asarray(chord)
    if collocation is Collocation.BOUND_LINE:
        return np.zeros_like(chord, dtype=np.result_type(chord, float))
    return -1.0 / (math.pi * chord)


def induced_operator(ends, points, normals, chord, freestream, *,
                     collocation: Collocation = Collocation.THREE_QUARTER_CHORD,
                     mirror: MirrorPlane | None = MirrorPlane(), core_radius: float | None = None):
    """K (n, n) of Eq. 5: alpha_i = (K Gamma) / U."""
    eps = default_core_radius(ends, chord) if core_radius is None else core_radius
    A = influence_matrix(ends, points, normals, freestream, mirror=mirror, core_radius=eps)
    idx = np.arange(A.shape[0])
    A[idx, idx] -= self_induced_2d(chord, collocation)
    return A


def induced_angles(K, gamma, U):
    """alpha_i = (K Gamma)_i / U_i (Eq. 5); ``U`` scalar or (n,)."""
    return (K @ gamma) / U


def circulation(cl, U, chord):
    """Kutta-Joukowski: Gamma = 1/2 U c CL."""
    return 0.5 * U * chord * cl


def induced_residual(alpha_i, cl, U, chord, K):
    """r = alpha_i - K (1/2 U c CL) / U (Eq. 6): zero when the induced angles are consistent with
    the lift the strips develop at alpha_34 + alpha_i.  Every argument may be complex."""
    return alpha_i - induced_angles(K, circulation(cl, U, chord), U)


# ---------------------------------------------------------------------------------------------
# strips of a wing
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class StripGeometry:
    """The lifting-line geometry of n strips (see :func:`influence_matrix`), with the chord and
    the free-stream direction; ``collocation`` says what ``points`` are."""

    ends: np.ndarray
    points: np.ndarray
    normals: np.ndarray
    chord: np.ndarray
    freestream: np.ndarray = field(default_factory=lambda: np.array([1.0, 0.0, 0.0]))
    collocation: Collocation = Collocation.THREE_QUARTER_CHORD
    mirror: MirrorPlane | None = MirrorPlane()
    core_radius: float | None = None

    @property
    def n(self) -> int:
        return self.points.shape[0]

    @property
    def bound(self):
        """(n, 3) the bound-segment vectors B - A."""
        return self.ends[:, 1] - self.ends[:, 0]

    def operator(self):
        """K of Eq. 5."""
        return induced_operator(self.ends, self.points, self.normals, self.chord, self.freestream,
                                collocation=self.collocation, mirror=self.mirror, core_radius=self.core_radius)


def strip_geometry(quarter_chord_ends, chord, chord_axis, normals, *, freestream=(1.0, 0.0, 0.0),
                   collocation: Collocation = Collocation.THREE_QUARTER_CHORD,
                   mirror: MirrorPlane | None = MirrorPlane(), core_radius: float | None = None) -> StripGeometry:
    """Strips from their quarter-chord end points (n, 2, 3), chords (n,), unit chordwise axes
    (n, 3, pointing aft) and unit normals (n, 3): the collocation point is the midpoint of the
    bound segment, moved aft by c/2 for the 3/4-chord method."""
    ends = np.asarray(quarter_chord_ends)
    chord = np.asarray(chord)
    mid = 0.5 * (ends[:, 0] + ends[:, 1])
    if collocation is Collocation.THREE_QUARTER_CHORD:
        mid = mid + 0.5 * chord[:, None] * np.asarray(chord_axis)
    d = np.asarray(freestream)
    return StripGeometry(ends, mid, np.asarray(normals), chord, d / _norm(d), collocation, mirror, core_radius)


def span_stations(n: int, spacing: str = "cosine", *, half: bool = True) -> np.ndarray:
    """Strip edges eta (n + 1) over [0, 1] (half wing, root to tip; ``cosine``: eta = sin(pi k/2n),
    fine at the tip) or over [-1, 1] (full wing; ``cosine``: -cos(pi k/n), fine at both tips)."""
    if n < 1:
        raise InputError("n", "need at least one strip", value=n)
    k = np.arange(n + 1) / n
    if spacing == "uniform":
        return k if half else 2.0 * k - 1.0
    if spacing == "cosine":
        return np.sin(0.5 * math.pi * k) if half else -np.cos(math.pi * k)
    raise InputError("spacing", "must be 'uniform' or 'cosine'", value=spacing)


def planform(semispan: float, chord, *, n: int = 40, spacing: str = "cosine", half: bool = True,
             sweep_deg: float = 0.0, dihedral_deg: float = 0.0,
             collocation: Collocation = Collocation.THREE_QUARTER_CHORD,
             core_radius: float | None = None) -> StripGeometry:
    """A straight wing in the global axes (x aft, y span, z up) for verification and quick
    studies: the quarter-chord line starts at the origin, swept back by ``sweep_deg`` and raised
    by ``dihedral_deg`` (y is the projected span); ``chord(eta)`` (eta = y / semispan) or a
    constant.  ``half``: the right half wing with the mirror plane y = 0; otherwise the full wing,
    no mirror.  Each strip is collocated at its mid-span station -- for ``cosine`` spacing the
    mid-angle station sin(pi (k + 1/2) / 2n) (full wing: -cos(pi (k + 1/2)/n)), which gives
    second-order convergence (Prandtl's elliptic wing: error 1e-4 relative with 20 strips) --
    moved aft by c/2 for the 3/4-chord method; the strip's chord is the chord there."""
    eta = span_stations(n, spacing, half=half)
    k = (np.arange(n) + 0.5) / n
    if spacing == "uniform":
        eta_c = 0.5 * (eta[:-1] + eta[1:])
    else:
        eta_c = np.sin(0.5 * math.pi * k) if half else -np.cos(math.pi * k)
    lam, gam = math.radians(sweep_deg), math.radians(dihedral_deg)

    def line(e):
        s = np.abs(e) * semispan
        return np.stack([s * math.tan(lam), e * semispan, s * math.tan(gam)], axis=-1)

    pts = line(eta)
    ends = np.stack([pts[:-1], pts[1:]], axis=1)
    c = np.asarray(chord(eta_c) if callable(chord) else np.full(n, float(chord)), dtype=float)
    if c.shape != (n,) or np.any(~np.isfinite(c)) or np.any(c <= 0.0):
        raise InputError("chord", "must be positive at every strip", value=c)
    sgn = np.sign(eta_c)  # up, tilted by the dihedral of each half (e_z turned about x)
    normals = np.stack([np.zeros(n), -sgn * math.sin(gam), np.full(n, math.cos(gam))], axis=1)
    P = line(eta_c)
    if collocation is Collocation.THREE_QUARTER_CHORD:
        P[:, 0] += 0.5 * c
    return StripGeometry(ends, P, normals, c, np.array([1.0, 0.0, 0.0]), collocation,
                         MirrorPlane() if half else None, core_radius)


# ---------------------------------------------------------------------------------------------
# steady solution for a given planform
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class PlanformSolution:
    """Steady lifting-line solution at one angle.  ``CL`` and ``CL_alpha`` (1/rad) refer to the
    area the strips project on the plane normal to the lift direction; ``cl`` (n,) the section
    lift coefficients, ``gamma`` (n,) the circulations (m^2/s), ``alpha_i`` (n,) the induced angles
    (rad), ``eta`` (n,) the strips' mid-span stations; ``converged`` and the final ``residual``
    (max |r| of Eq. 6, rad) after ``iterations`` Newton steps."""

    alpha: float
    CL: float
    CL_alpha: float
    cl: np.ndarray
    gamma: np.ndarray
    alpha_i: np.ndarray
    eta: np.ndarray
    converged: bool
    iterations: int
    residual: float


def _section_lift(lift_slope, polar, alpha0):
    """(cl(a), cl'(a)) of the strips' section model: a lift slope (scalar or (n,)) with a zero-lift
    angle, or a complex-safe polar (an object with ``cl`` or a callable)."""
    if (lift_slope is None) == (polar is None):
        raise InputError("solve_planform", "give exactly one of lift_slope and polar")
    if lift_slope is not None:
        a_l = np.asarray(lift_slope, dtype=float)
        if np.any(a_l <= 0.0):
            raise InputError("lift_slope", "must be positive", value=float(np.min(a_l)))
        return (lambda a: a_l * (a - alpha0)), (lambda a: a_l * np.ones_like(a))
    fun = polar.cl if hasattr(polar, "cl") else polar
    h = 1e-30

    def slope(a):
        out = np.asarray(fun(np.asarray(a, dtype=complex) + 1j * h))
        if np.iscomplexobj(out) and np.any(out.imag != 0.0):
            return out.imag / h
        step = 1e-6  # the callable is not complex-safe: central differences
        return (np.asarray(fun(a + step)) - np.asarray(fun(a - step))) / (2.0 * step)

    return (lambda a: np.asarray(fun(a)).real), slope


def lift_direction(freestream, up=(0.0, 0.0, 1.0)):
    """Unit lift direction: ``up`` less its component along the free stream."""
    d = np.asarray(freestream, dtype=float)
    d = d / np.sqrt(d @ d)
    e = np.asarray(up, dtype=float) - (np.asarray(up, dtype=float) @ d) * d
    return e / np.sqrt(e @ e)


def solve_planform(geometry: StripGeometry, alpha: float, *, lift_slope=None, polar=None,
                   alpha0: float = 0.0, twist=None, speed: float = 1.0, tol: float = 1e-12,
                   max_iter: int = 50) -> PlanformSolution:
    """The steady lifting line of a rigid wing at angle ``alpha`` (rad) in a uniform stream.

    Each strip's section angle is ``alpha + twist_j + alpha_i,j``; its lift is ``lift_slope
    (a - alpha0)`` or ``polar.cl(a)`` (complex-safe callables get an exact slope by complex
    step).  Newton on the induced angles solves Eq. 6, ``r(alpha_i) = alpha_i - K Gamma / U``,
    with the Jacobian ``I - K diag(c cl'/2)``; the slope ``dCL/dalpha`` follows from the same
    Jacobian by implicit differentiation."""
    cl_fun, cl_slope = _section_lift(lift_slope, polar, alpha0)
    K = geometry.operator()
    n = geometry.n
    c = geometry.chord
    tw = np.zeros(n) if twist is None else np.broadcast_to(np.asarray(twist, dtype=float), (n,))
    a_geo = alpha + tw
    e_L = lift_direction(geometry.freestream)
    width = _dot(_cross(geometry.freestream, geometry.bound), e_L)  # projected span of each strip
    area = float(np.sum(c * width))
    eye = np.eye(n)
    # start from the attached-flow solution (linear in alpha_i, exact for a linear lift curve):
    # from alpha_i = 0 the tip strips' residual is large and a stalling polar can lead Newton astray
    a_lin = getattr(polar, "CLa", None) if polar is not None else None
    S0 = 0.5 * c * (np.asarray(a_lin, dtype=float) if a_lin is not None else cl_slope(a_geo))
    alpha_i = np.linalg.solve(eye - K * S0[None, :], K @ (0.5 * c * cl_fun(a_geo)))
    converged, it, res = False, 0, math.inf
    for it in range(1, max_iter + 1):
        cl = cl_fun(a_geo + alpha_i)
        r = alpha_i - induced_angles(K, circulation(cl, speed, c), speed)
        res = float(np.max(np.abs(r)))
        if res <= tol:
            converged = True
            break
        J = eye - K * (0.5 * c * cl_slope(a_geo + alpha_i))[None, :]
        step = np.linalg.solve(J, r)
        for _ in range(30):  # backtracking: past stall a full Newton step can overshoot
            trial = alpha_i - step
            r_t = trial - induced_angles(K, circulation(cl_fun(a_geo + trial), speed, c), speed)
            if float(np.max(np.abs(r_t))) < res:
                break
            step = 0.5 * step
        alpha_i = trial
    cl = cl_fun(a_geo + alpha_i)
    S = 0.5 * c * cl_slope(a_geo + alpha_i)
    dai = np.linalg.solve(eye - K * S[None, :], K @ S)
    dcl = cl_slope(a_geo + alpha_i) * (1.0 + dai)
    eta_mid = 0.5 * (geometry.ends[:, 0, 1] + geometry.ends[:, 1, 1])
    span = float(np.max(np.abs(geometry.ends[:, :, 1])))
    return PlanformSolution(alpha=float(alpha), CL=float(np.sum(cl * c * width) / area),
                            CL_alpha=float(np.sum(dcl * c * width) / area), cl=cl,
                            gamma=circulation(cl, speed, c), alpha_i=alpha_i, eta=eta_mid / span,
                            converged=converged, iterations=it, residual=res)
