"""Beam kinematics -> strip inputs; strip loads -> beam loads (the one place where they meet).

One aerodynamic strip per element, at its midpoint, in the element's deformed
midpoint frame ``Lambda_m`` (e1 chordwise aft, e2 spanwise, e3 up).  Symbols
(seed Eqs. 4-9, MODEL_NOTES §2, generalised to 3-D):

- ``V_air``   air velocity at a point: free stream ``U e_x`` plus the gust
- ``v_P``     velocity of a section point P: ``v_m + omega x (r_P - x_m)``
- ``u_c, u_n`` components of ``V_air - v_P`` along e1 and e3 (the spanwise one is dropped)
- ``alpha_34`` angle of the relative wind at the three-quarter chord (plunge and
              pitch-rate downwash included); ``U_r`` its in-plane speed; ``T_u = b / U_r``
- ``theta_dot`` pitch rate ``omega . e2``

Lift is normal and drag parallel to the relative wind at the three-quarter chord.  The
model's drag tilt ``(theta_geo - alpha_E) CL`` turns the force from the effective-flow
direction into the direction the loads are resolved in, so ``theta_geo`` is the angle of
that same relative wind (``alpha_34``); with the plunge velocity in it, a plunging section
gets its Knoller-Betz thrust.
the loads act at the aerodynamic centre, ``q c (CL l + CD d)`` per unit span and
``q c^2 CM e2``, and are reduced to the elastic centre and split equally between
the element's two nodes.  Everything is complex-safe, so the load tangent is
exact (complex step).  With ``aero.apparent_mass`` the flat plate's added mass
(:meth:`StripTheory.apparent_mass_blocks`) joins the inertia of the dynamic analyses.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexwing.model import Case
from flexwing.structure.beam import BeamState, kinematics, scatter_to_nodes
from flexwing.structure.mesh import BeamModel
from flexwing.structure.rotations import cross, dot


def make_aero_model(case: Case, model_name: str | None = None, beam: BeamModel | None = None):
    """The case's aerodynamic model object and its polar.

    When stations of ``[[sections]]`` name their own airfoils, each strip (element of ``beam``,
    built from the case if not given) takes the polar blended linearly between the two stations
    around its midpoint, and the model is a :class:`~flexwing.aero.models.SpanwiseModel`; its
    ``polar`` then answers strip by strip."""
    from flexwing.aero.models import SpanwiseModel, make_model
    from flexwing.aero.polar import load_polar

    name = model_name or case.aero.model
    constants = dict(case.aero.constants)
    secs = case.wing.sections
    if not any(s.airfoil is not None for s in secs):
        polar = load_polar(case.aero.airfoil)
        return make_model(name, polar, **constants), polar
    polars = _strip_polars(case, beam)
    unique = list(dict.fromkeys(polars))  # in span order, by identity
    group = np.array([unique.index(p) for p in polars])
    if len(unique) == 1:
        return make_model(name, unique[0], **constants), unique[0]
    model = SpanwiseModel([make_model(name, p, **constants) for p in unique], group)
    return model, model.polar


def _strip_polars(case: Case, beam: BeamModel | None):
    """The polar of every strip: blended between the stations around the element's midpoint."""
    from flexwing.aero.polar import blend_polars, load_polar
    from flexwing.errors import InputError
    from flexwing.structure.mesh import build_beam

    beam = beam if beam is not None else build_beam(case)
    secs = case.wing.sections
    names = [s.airfoil if s.airfoil is not None else case.aero.airfoil for s in secs]
    loaded = []
    for i, n in enumerate(names):
        try:
            loaded.append(load_polar(n))
        except InputError as exc:
            key = f"sections[{i}].airfoil" if secs[i].airfoil is not None else "aero.airfoil"
            raise InputError(key, exc.message, value=n, hint=exc.hint) from None
    st = np.array([s.eta for s in secs])
    eta_mid = 0.5 * (beam.eta[1:] + beam.eta[:-1])
    out = []
    for em in eta_mid:
        k = int(np.clip(np.searchsorted(st, em, side="right") - 1, 0, len(st) - 2))
        w = (em - st[k]) / (st[k + 1] - st[k])
        a, b = loaded[k], loaded[k + 1]
        try:
            out.append(a if names[k] == names[k + 1] else blend_polars(a, b, float(np.clip(w, 0.0, 1.0))))
        except InputError as exc:
            raise InputError(f"sections[{k + 1}].airfoil", exc.message, value=names[k + 1], hint=exc.hint) from None
    return out


@dataclass(frozen=True, eq=False)
class StripKinematics:
    inp: object  # flexwing.aero.models.StripInput
    d: np.ndarray  # (n_elem, 3) unit relative-wind direction
    l: np.ndarray  # (n_elem, 3) unit lift direction
    e2: np.ndarray  # (n_elem, 3) spanwise axis
    r_ac: np.ndarray  # (n_elem, 3) elastic centre -> aerodynamic centre
    q: np.ndarray  # (n_elem,) dynamic pressure


class StripTheory:
    """Strip kinematics and loads of a wing for a given aerodynamic model."""

    def __init__(self, case: Case, beam: BeamModel, model, *, speed: float):
        from flexwing.aero.models import StripInput

        self._StripInput = StripInput
        self.case = case
        self.beam = beam
        self.model = model
        self.speed = float(speed)
        self.rho = case.flight.density
        self.b = 0.5 * beam.chord
        self.a_ac = (beam.aero_center - beam.elastic_axis) * beam.chord
        self.a_34 = (0.75 - beam.elastic_axis) * beam.chord

    @property
    def n_states(self) -> int:
        return self.model.n_states

    def kinematics(self, state: BeamState, v=None, omega=None, gust=None) -> StripKinematics:
        """Strip inputs from the beam state; ``v, omega`` nodal velocities (n_node, 3)."""
        beam = self.beam
        k = kinematics(beam, state)
        L = k.Lambda_m
        e1, e2, e3 = L[..., 0], L[..., 1], L[..., 2]
        x_m = 0.5 * (state.x[..., :-1, :] + state.x[..., 1:, :])
        V_air = np.zeros(x_m.shape, dtype=x_m.dtype)
        V_air[..., 0] = self.speed
        if gust is not None:
            V_air = V_air + gust(x_m + self.a_34[:, None] * e1)
        V_rel = V_air
        theta_dot = np.zeros(x_m.shape[:-1], dtype=x_m.dtype)
        if v is not None:
            v_m = 0.5 * (v[..., :-1, :] + v[..., 1:, :])
            w_m = 0.5 * (omega[..., :-1, :] + omega[..., 1:, :])
            v_34 = v_m + cross(w_m, self.a_34[:, None] * e1)
            V_rel = V_air - v_34
            theta_dot = dot(w_m, e2)
        u_c = dot(V_rel, e1)
        u_n = dot(V_rel, e3)
        U_r = np.sqrt(u_c * u_c + u_n * u_n)
        alpha_34 = np.arctan2(u_n.real, u_c.real) + _arctan2_imag(u_n, u_c)
        theta_geo = alpha_34  # the loads are resolved in the relative wind at the 3/4 chord
        d = (u_c[..., None] * e1 + u_n[..., None] * e3) / U_r[..., None]
        l = cross(d, e2)
        b = np.broadcast_to(self.b, U_r.shape)
        # the strip model sees one flat batch of strips
        inp = self._StripInput(U=U_r.reshape(-1), b=b.reshape(-1), alpha_34=alpha_34.reshape(-1),
                               theta_dot=np.broadcast_to(theta_dot, U_r.shape).reshape(-1),
                               theta_geo=theta_geo.reshape(-1))
        return StripKinematics(inp, d, l, e2, self.a_ac[:, None] * e1, 0.5 * self.rho * U_r * U_r)

    def loads(self, kin: StripKinematics, CL, CD, CM) -> np.ndarray:
        """Nodal loads (n_node, 6) from strip coefficients."""
        beam = self.beam
        c = beam.chord
        shape = kin.q.shape
        CL, CD, CM = (np.reshape(a, shape) for a in (CL, CD, CM))
        F = (kin.q * c)[..., None] * (CL[..., None] * kin.l + CD[..., None] * kin.d)
        M = (kin.q * c * c * CM)[..., None] * kin.e2 + cross(kin.r_ac, F)
        half = 0.5 * np.concatenate((F, M), axis=-1) * beam.L0[:, None]
        return scatter_to_nodes(beam, half, half)

    @property
    def apparent_mass(self) -> bool:
        return bool(self.case.aero.apparent_mass) and self.rho > 0.0

    def apparent_mass_blocks(self, state: BeamState) -> np.ndarray:
        """Nodal 6 x 6 added-mass blocks (..., n_node, 6, 6) of the flat plate, on [a, alpha].

        Per unit span, potential flow about a flat plate gives Theodorsen's acceleration terms
        (NACA Report 496): a mass m_a = pi rho b^2 at mid-chord acting along the chord normal
        e3 only, and a pitch inertia m_a b^2 / 8 about it.  With r the elastic centre -> mid-chord
        offset, the normal acceleration of the mid-chord is a_n = e3 . (a + alpha x r)
        = [e3; r x e3] . [a; alpha], so the block is m_a u u^T + (m_a b^2 / 8) [0, 0; 0, e2 e2^T]
        with u = [e3; r x e3]: for plunge w and pitch theta it is
        m_a [[1, a b], [a b, b^2 (1/8 + a^2)]], a = the elastic axis aft of mid-chord in half
        chords.  Lumped like the structural inertia (:func:`flexwing.structure.mesh.build_beam`):
        each half element's strip is a body attached to its node, in the element's midpoint
        frame, with the rotary inertia m_a (L/2)^2 / 3 that its spanwise extent gives about the
        chordwise axis (flap rotation moves it along e3).
        """
        beam = self.beam
        L = kinematics(beam, state).Lambda_m
        e1, e2, e3 = L[..., 0], L[..., 1], L[..., 2]
        m_a = np.pi * self.rho * self.b * self.b  # (n_elem,)
        r = ((0.5 - beam.elastic_axis) * beam.chord)[:, None] * e1
        u = np.concatenate((e3, cross(r, e3)), axis=-1)  # (..., n_elem, 6)
        blk = m_a[:, None, None] * u[..., :, None] * u[..., None, :]
        rot = (m_a * self.b * self.b / 8.0)[:, None, None] * e2[..., :, None] * e2[..., None, :]
        rot = rot + (m_a * (0.5 * beam.L0) ** 2 / 3.0)[:, None, None] * e1[..., :, None] * e1[..., None, :]
        blk[..., 3:, 3:] += rot
        half = 0.5 * beam.L0[:, None, None] * blk
        out = np.zeros(half.shape[:-3] + (beam.n_node, 6, 6), dtype=half.dtype)
        out[..., :-1, :, :] += half
        out[..., 1:, :, :] += half
        return out

    def evaluate(self, state, v=None, omega=None, X=None, gust=None):
        """(nodal loads, aero state derivatives, coefficients) for the full unsteady model."""
        kin = self.kinematics(state, v, omega, gust)
        shape = kin.q.shape  # (..., n_elem)
        n_s = self.n_states
        if X is None:
            Xf = self.model.steady_state(kin.inp)
        else:
            Xf = np.broadcast_to(X, shape + (n_s,)).reshape(-1, n_s)
        CL, CD, CM = self.model.coefficients(Xf, kin.inp)
        if n_s:
            dX = np.asarray(self.model.state_derivative(Xf, kin.inp)).reshape(shape + (n_s,))
        else:
            dX = np.zeros(shape + (0,))
        coeffs = tuple(np.reshape(a, shape) for a in (CL, CD, CM))
        return self.loads(kin, *coeffs), dX, coeffs, kin


def _arctan2_imag(y, x):
    """Imaginary (derivative-carrying) part of arctan2 for complex-step arguments."""
    if not (np.iscomplexobj(y) or np.iscomplexobj(x)):
        return 0.0
    y = np.asarray(y, complex)
    x = np.asarray(x, complex)
    r2 = x.real**2 + y.real**2
    return 1j * (x.real * y.imag - y.real * x.imag) / r2


class StaticAeroLoads:
    """Steady aerodynamic loads on the deformed wing at rest (static aeroelasticity).

    Uses the static polar at the local angle of attack (the ``steady`` model), as the
    seed's static paths do.
    """

    def __init__(self, case: Case, beam: BeamModel, speed: float, model_name: str = "steady", *,
                 linear: bool = False):
        model, self.polar = make_aero_model(case, model_name, beam)
        self.strips = StripTheory(case, beam, model, speed=speed)
        self.linear = linear
        if linear:  # spanwise axis at each node of the reference (mean of the adjacent elements)
            e2 = beam.E[:, :, 1]
            axis = np.concatenate((e2[:1], 0.5 * (e2[1:] + e2[:-1]), e2[-1:]))
            self._span_axis = axis / np.linalg.norm(axis, axis=1)[:, None]

    def _aero_state(self, state: BeamState) -> BeamState:
        """The configuration the air sees.  With the linear structural model (small
        displacements) the loads act on the undeformed wing, whose sections turn only by the
        elastic twist (the component of the rotation vector along the span axis)."""
        if not self.linear:
            return state
        from flexwing.structure.rotations import quat_from_rotvec

        tau = dot(state.theta, self._span_axis)
        p = quat_from_rotvec(tau[..., None] * self._span_axis)
        return BeamState(np.broadcast_to(self.strips.beam.X0, state.x.shape), p)

    def __call__(self, state: BeamState) -> np.ndarray:
        f, _, _, _ = self.strips.evaluate(self._aero_state(state))
        return f

    def strip_quantities(self, state: BeamState) -> dict:
        f, _, (CL, CD, CM), kin = self.strips.evaluate(self._aero_state(state))
        return {
            "eta": 0.5 * (self.strips.beam.eta[1:] + self.strips.beam.eta[:-1]),
            "alpha_deg": np.rad2deg(np.asarray(kin.inp.alpha_34).real),
            "cl": np.asarray(CL).real, "cd": np.asarray(CD).real, "cm": np.asarray(CM).real,
            "lift_per_span": np.asarray(kin.q * self.strips.beam.chord * CL).real,
            "f_st": np.asarray(self.polar.f_st(np.asarray(kin.inp.alpha_34).real)).real,
        }
