"""Beam kinematics -> strip inputs; strip loads -> beam loads (the one place where they meet).

One aerodynamic strip per element of every member that carries strips, at the element's
midpoint, in the element's deformed midpoint frame ``Lambda_m`` with the section axes
(e1 chordwise aft, e2 spanwise, e3 up; ``chord_sign`` of the mesh turns the structural e1, e2
of a member that runs toward -y).  Symbols (seed Eqs. 4-9, generalised to 3-D):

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
The loads act at the aerodynamic centre, ``q c (CL l + CD d)`` per unit span and
``q c^2 CM e2``, and are reduced to the elastic centre and split equally between
the element's two nodes.  Everything is complex-safe, so the load tangent is
exact (complex step).  With ``aero.apparent_mass`` the flat plate's added mass
(:meth:`StripTheory.apparent_mass_blocks`) joins the inertia of the dynamic analyses.

Three-dimensional corrections (docs/three-dimensional-aerodynamics.md):

- ``aero.induced = "lifting-line"``: each strip's model takes ``alpha_34 + alpha_i``, the induced
  angles of the lifting line on the current shape (:mod:`flexwing.aero.induced`, eliminated here,
  so every strip's loads depend on every strip); ``theta_geo`` stays the geometric angle, so the
  lag models' drag tilt carries the induced drag, which the steady model gets as ``-alpha_i CL``;
- ``aero.tip_loss``: the circulatory lift (CL less the pitch-rate term ``pi T_u theta_dot``) is
  multiplied by F(eta) of the strip's midpoint (:mod:`flexwing.aero.tip_loss`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from flexwing import compiled
from flexwing.model import Case
from flexwing.structure.beam import BeamState, element_ends, kinematics, scatter_to_nodes
from flexwing.structure.mesh import BeamModel
from flexwing.structure.rotations import cross, dot


def make_aero_model(case: Case, model_name: str | None = None, beam: BeamModel | None = None):
    """The case's aerodynamic model object and its polar.

    When members or the stations of their sections name their own airfoils, each strip (element
    of ``beam``, built from the case if not given) takes the polar blended linearly between the
    two stations around its midpoint, and the model is a
    :class:`~flexwing.aero.models.SpanwiseModel`; its ``polar`` then answers strip by strip."""
    from flexwing.aero.models import SpanwiseModel, make_model
    from flexwing.aero.polar import load_polar

    name = model_name or case.aero.model
    constants = dict(case.aero.constants)
    own = any(m.airfoil is not None or any(s.airfoil is not None for s in m.sections) for m in case.members)
    if not own:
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
    """The polar of every strip: blended between the stations of its member around the element's
    midpoint (a station without its own airfoil has the member's, else the case's)."""
    from flexwing.aero.polar import blend_polars, load_polar
    from flexwing.errors import InputError
    from flexwing.structure.mesh import build_beam

    beam = beam if beam is not None else build_beam(case)
    cache: dict[str, object] = {}

    def polar(name, key):
        if name not in cache:
            try:
                cache[name] = load_polar(name)
            except InputError as exc:
                raise InputError(key, f"{exc.key}: {exc.message}", value=name, hint=exc.hint) from None
        return cache[name]

    single = case.is_single_wing
    out = []
    for e in beam.aero_elements:
        m = case.members[beam.elem_member[e]]
        prefix = "" if single else f"member.{m.name}."
        default = m.airfoil if m.airfoil is not None else case.aero.airfoil
        default_key = f"member.{m.name}.airfoil" if m.airfoil is not None else "aero.airfoil"
        secs = m.sections
        names = [s.airfoil if s.airfoil is not None else default for s in secs]
        keys = [f"{prefix}sections[{i}].airfoil" if s.airfoil is not None else default_key for i, s in enumerate(secs)]
        em = beam.eta_mid[e]
        if len(secs) == 1:
            out.append(polar(names[0], keys[0]))
            continue
        st = np.array([s.eta for s in secs])
        k = int(np.clip(np.searchsorted(st, em, side="right") - 1, 0, len(st) - 2))
        w = (em - st[k]) / (st[k + 1] - st[k])
        a, b = polar(names[k], keys[k]), polar(names[k + 1], keys[k + 1])
        try:
            out.append(a if names[k] == names[k + 1] else blend_polars(a, b, float(np.clip(w, 0.0, 1.0))))
        except InputError as exc:
            raise InputError(keys[k + 1], f"{exc.key}: {exc.message}", value=names[k + 1], hint=exc.hint) from None
    return out


@dataclass(frozen=True, eq=False)
class StripKinematics:
    inp: object  # flexwing.aero.models.StripInput
    d: np.ndarray  # (n_strip, 3) unit relative-wind direction
    l: np.ndarray  # (n_strip, 3) unit lift direction
    e2: np.ndarray  # (n_strip, 3) spanwise axis
    r_ac: np.ndarray  # (n_strip, 3) elastic centre -> aerodynamic centre
    q: np.ndarray  # (n_strip,) dynamic pressure
    e3: np.ndarray = None  # (n_strip, 3) the strips' normals (for the lifting line)
    alpha_i: np.ndarray = None  # (n_strip,) induced angles (lifting line), None without


class StripTheory:
    """Strip kinematics and loads of the members that carry strips, for a given aerodynamic model."""

    def __init__(self, case: Case, beam: BeamModel, model, *, speed: float):
        from flexwing.aero.models import StripInput

        self._StripInput = StripInput
        self.case = case
        self.beam = beam
        self.model = model
        self.speed = float(speed)
        self.rho = case.flight.density
        elements = beam.aero_elements
        self.all_elements = elements.size == beam.n_elem
        self.elements = elements
        pick = (lambda a: a) if self.all_elements else (lambda a: a[elements])
        self.chord = pick(beam.chord)
        self.L0 = pick(beam.L0)
        self.b = 0.5 * self.chord
        self.elastic_axis = pick(beam.elastic_axis)
        self.a_ac = (pick(beam.aero_center) - self.elastic_axis) * self.chord
        self.a_34 = (0.75 - self.elastic_axis) * self.chord
        sign = pick(beam.chord_sign)
        self.sign = None if np.all(sign == 1.0) else sign
        if self.all_elements:
            self._ends = element_ends(beam)
        else:
            self._ends = (beam.conn[elements, 0], beam.conn[elements, 1])
        self._noncirculatory = getattr(model, "name", "") != "steady"  # the model has the pi T_u theta_dot lift
        self._setup_3d(case.aero)

    def _setup_3d(self, aero):
        """Tip loss (a factor on the circulatory lift) or the lifting line (induced angles)."""
        from flexwing.aero.tip_loss import NoTipLoss, make_tip_loss
        from flexwing.errors import InputError

        induced = getattr(aero, "induced", "none")
        table = getattr(aero, "tip_loss_table", ()) or None
        self.tip_loss = make_tip_loss(getattr(aero, "tip_loss", "none"), tau=getattr(aero, "tip_loss_tau", None),
                                      table=table)
        self._factor = None
        if not isinstance(self.tip_loss, NoTipLoss):
            if induced != "none":
                raise InputError("aero.tip_loss", "a tip-loss factor and the lifting line both reduce the lift near "
                                 "the tip: choose one", value=getattr(aero, "tip_loss", "table"),
                                 hint="set aero.tip_loss = \"none\" (and no tip_loss_table), or aero.induced = \"none\"")
            self._factor = np.asarray(self.tip_loss.factor(self.beam.eta_mid[self.elements]), float)
        self.lifting_line = None
        if induced == "lifting-line":
            from flexwing.aero.induced import LiftingLine

            self.lifting_line = LiftingLine(self, mirror=bool(getattr(aero, "mirror", True)))
        elif induced != "none":
            raise InputError("aero.induced", "must be \"none\" or \"lifting-line\"", value=induced)

    @property
    def coupled(self) -> bool:
        """Whether the strips' loads depend on one another (the lifting line)."""
        return self.lifting_line is not None

    @property
    def n_strips(self) -> int:
        return int(self.elements.size)

    @property
    def n_states(self) -> int:
        return self.model.n_states

    def _axes(self, L):
        """(e1 aft, e2 spanwise, e3 up) of the strips from the elements' midpoint frames."""
        if not self.all_elements:
            L = L[..., self.elements, :, :]
        e1, e2, e3 = L[..., 0], L[..., 1], L[..., 2]
        if self.sign is not None:
            e1, e2 = self.sign[:, None] * e1, self.sign[:, None] * e2
        return e1, e2, e3

    def midpoints(self, x):
        n1, n2 = self._ends
        return 0.5 * (x[..., n1, :] + x[..., n2, :])

    def kinematics(self, state: BeamState, v=None, omega=None, gust=None, flap=None) -> StripKinematics:
        """Strip inputs from the beam state; ``v, omega`` nodal velocities (n_node, 3); ``flap`` the
        control surfaces' equivalent angles of attack (..., n_strip) (:mod:`flexwing.aero.controls`)."""
        K = compiled.kernels("aero")
        if K is not None and self.lifting_line is None:  # the same by the compiled kernel
            kin = K.kinematics(self, state, v, omega, gust)
            return kin if flap is None else _with_flap(kin, flap)
        k = kinematics(self.beam, state)
        e1, e2, e3 = self._axes(k.Lambda_m)
        x_m = self.midpoints(state.x)
        V_air = np.zeros(x_m.shape, dtype=x_m.dtype)
        V_air[..., 0] = self.speed
        if gust is not None:
            V_air = V_air + gust(x_m + self.a_34[:, None] * e1)
        V_rel = V_air
        theta_dot = np.zeros(x_m.shape[:-1], dtype=x_m.dtype)
        if v is not None:
            v_m = self.midpoints(v)
            w_m = self.midpoints(omega)
            v_34 = v_m + cross(w_m, self.a_34[:, None] * e1)
            V_rel = V_air - v_34
            theta_dot = dot(w_m, e2)
        u_c = dot(V_rel, e1)
        u_n = dot(V_rel, e3)
        U_r = np.sqrt(u_c * u_c + u_n * u_n)
        alpha_34 = np.arctan2(u_n.real, u_c.real) + _arctan2_imag(u_n, u_c)
        if flap is not None:  # a deflected flap: its lift as an equivalent angle of attack
            alpha_34 = alpha_34 + flap
        theta_geo = alpha_34  # the loads are resolved in the relative wind at the 3/4 chord
        d = (u_c[..., None] * e1 + u_n[..., None] * e3) / U_r[..., None]
        l = cross(d, e2)
        b = np.broadcast_to(self.b, U_r.shape)
        # the strip model sees one flat batch of strips
        inp = self._StripInput(U=U_r.reshape(-1), b=b.reshape(-1), alpha_34=alpha_34.reshape(-1),
                               theta_dot=np.broadcast_to(theta_dot, U_r.shape).reshape(-1),
                               theta_geo=theta_geo.reshape(-1))
        return StripKinematics(inp, d, l, e2, self.a_ac[:, None] * e1, 0.5 * self.rho * U_r * U_r,
                               e3 if self.lifting_line is not None else None)

    def _to_nodes(self, half: np.ndarray) -> np.ndarray:
        """Per-strip contributions (..., n_strip, k) added at both nodes of each strip's element."""
        if self.all_elements:
            return scatter_to_nodes(self.beam, half, half)
        n1, n2 = self._ends
        out = np.zeros(half.shape[:-2] + (self.beam.n_node,) + half.shape[-1:], dtype=half.dtype)
        np.add.at(out, (Ellipsis, n1, slice(None)), half)
        np.add.at(out, (Ellipsis, n2, slice(None)), half)
        return out

    def loads(self, kin: StripKinematics, CL, CD, CM) -> np.ndarray:
        """Nodal loads (n_node, 6) from strip coefficients."""
        K = compiled.kernels("aero")
        if K is not None and self.lifting_line is None:  # the same by the compiled kernel
            return K.loads(self, kin, CL, CD, CM)
        c = self.chord
        shape = kin.q.shape
        CL, CD, CM = (np.reshape(a, shape) for a in (CL, CD, CM))
        F = (kin.q * c)[..., None] * (CL[..., None] * kin.l + CD[..., None] * kin.d)
        M = (kin.q * c * c * CM)[..., None] * kin.e2 + cross(kin.r_ac, F)
        half = 0.5 * np.concatenate((F, M), axis=-1) * self.L0[:, None]
        return self._to_nodes(half)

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
        e1, e2, e3 = self._axes(kinematics(self.beam, state).Lambda_m)
        m_a = np.pi * self.rho * self.b * self.b  # (n_strip,)
        r = ((0.5 - self.elastic_axis) * self.chord)[:, None] * e1
        u = np.concatenate((e3, cross(r, e3)), axis=-1)  # (..., n_strip, 6)
        blk = m_a[:, None, None] * u[..., :, None] * u[..., None, :]
        rot = (m_a * self.b * self.b / 8.0)[:, None, None] * e2[..., :, None] * e2[..., None, :]
        rot = rot + (m_a * (0.5 * self.L0) ** 2 / 3.0)[:, None, None] * e1[..., :, None] * e1[..., None, :]
        blk[..., 3:, 3:] += rot
        half = 0.5 * self.L0[:, None, None] * blk
        flat = half.reshape(half.shape[:-2] + (36,))
        return self._to_nodes(flat).reshape(half.shape[:-3] + (self.beam.n_node, 6, 6))

    def evaluate(self, state, v=None, omega=None, X=None, gust=None, controls=None):
        """(nodal loads, aero state derivatives, coefficients, kinematics) for the full unsteady model;
        with the lifting line the section models take ``alpha_34 + alpha_i`` (``kin.alpha_i``).
        ``controls``: (alpha, CM, CD) increments per strip of deflected control surfaces."""
        flap, dcm, dcd = controls if controls is not None else (None, None, None)
        kin = self.kinematics(state, v, omega, gust, flap)
        shape = kin.q.shape  # (..., n_strip)
        n_s = self.n_states
        Xf = None if X is None else np.broadcast_to(X, shape + (n_s,)).reshape(-1, n_s)
        inp = kin.inp
        if self.lifting_line is not None:
            alpha_i = self._induced(state, kin, Xf)
            inp = self._with_angle(inp, alpha_i.reshape(-1))
            kin = replace(kin, alpha_i=alpha_i)
        _, dX, CL, CD, CM = self.model.evaluate(Xf, inp)
        dX = np.asarray(dX).reshape(shape + (n_s,)) if n_s else np.zeros(shape + (0,))
        if self.lifting_line is not None and not self._noncirculatory:
            # the steady model resolves its polar in the flow it sees: turn it back into the geometric
            # relative wind the loads are resolved in (the other models' drag tilt does it): induced drag
            CD = CD - kin.alpha_i.reshape(-1) * CL
        if self._factor is not None:
            nc = self._pitch_rate_lift(inp)
            F = np.tile(self._factor, int(np.size(CL)) // self.n_strips)
            CL = nc + F * (CL - nc)
        coeffs = tuple(np.reshape(a, shape) for a in (CL, CD, CM))
        if controls is not None:
            coeffs = (coeffs[0], coeffs[1] + dcd, coeffs[2] + dcm)
        return self.loads(kin, *coeffs), dX, coeffs, kin

    # ---- three-dimensional corrections -------------------------------------------------------------
    def _with_angle(self, inp, alpha_i):
        """The strip inputs with the induced angles added to the section models' angle (the loads
        stay resolved in the geometric relative wind: ``theta_geo`` unchanged)."""
        return self._StripInput(U=inp.U, b=inp.b, alpha_34=inp.alpha_34 + alpha_i, theta_dot=inp.theta_dot,
                                theta_geo=inp.theta_geo)

    def _pitch_rate_lift(self, inp):
        """The models' non-circulatory lift pi T_u theta_dot (none in the steady model)."""
        if not self._noncirculatory:
            return 0.0
        return math.pi * inp.T_u * inp.theta_dot

    def _induced(self, state, kin: StripKinematics, Xf):
        """The induced angles (..., n_strip) of the lifting line (:mod:`flexwing.aero.induced`)."""
        ll = self.lifting_line
        n = self.n_strips
        shape = kin.q.shape
        inp = kin.inp
        K = ll.operator(state, kin.e3)
        model = self.model

        def circulation(a, base):
            if base is None:
                ip, X = self._with_angle(inp, a.reshape(-1)), Xf
            else:
                sl = slice(base * n, (base + 1) * n)
                ip = self._StripInput(U=inp.U[sl].real, b=inp.b[sl].real, alpha_34=inp.alpha_34[sl].real + a,
                                      theta_dot=inp.theta_dot[sl].real, theta_geo=inp.theta_geo[sl].real)
                X = None if Xf is None else Xf[sl].real
            CL = model.coefficients(model.steady_state(ip) if X is None else X, ip)[0]
            G = ip.U * ip.b * (CL - self._pitch_rate_lift(ip))  # 1/2 U c CL_c
            return G.reshape(shape if base is None else (n,))

        parts = [inp.U, inp.alpha_34, inp.theta_dot] + ([] if Xf is None else list(Xf.T))
        inputs_real = np.stack([np.asarray(p).real for p in parts], axis=-1).reshape(shape + (-1,))
        complex_step = any(np.iscomplexobj(p) for p in parts + [K])
        return ll.solve(K, inp.U.reshape(shape), circulation, inputs_real, complex_step=complex_step)

    def steady_states(self, state, controls=None) -> np.ndarray:
        """The lag states (n_strip, n_s) at rest in ``state`` (where their derivatives vanish)."""
        if self.n_states == 0:
            return np.zeros((self.n_strips, 0))
        kin = self.kinematics(state, flap=None if controls is None else controls[0])
        inp = kin.inp
        if self.lifting_line is not None:
            inp = self._with_angle(inp, self._induced(state, kin, None).reshape(-1))
        return np.asarray(self.model.steady_state(inp)).real

    def stations(self, state) -> np.ndarray:
        """Chordwise (x) station of every strip's three-quarter chord in ``state``."""
        e1, _, _ = self._axes(kinematics(self.beam, state).Lambda_m)
        return (self.midpoints(state.x).real + self.a_34[:, None] * e1.real)[:, 0]

    def quantities(self, state: BeamState, controls=None) -> dict:
        """What the strips see and give in ``state`` at rest (the static output)."""
        _, _, (CL, CD, CM), kin = self.evaluate(state, controls=controls)
        alpha = np.asarray(kin.inp.alpha_34).real
        induced = np.zeros_like(alpha) if kin.alpha_i is None else np.asarray(kin.alpha_i).real
        seen = alpha if kin.alpha_i is None else alpha + induced  # the angle the section models take
        return {
            "eta": self.beam.eta_mid[self.elements],
            "alpha_deg": np.rad2deg(alpha),
            "induced_alpha_deg": np.rad2deg(induced),
            "cl": np.asarray(CL).real, "cd": np.asarray(CD).real, "cm": np.asarray(CM).real,
            "lift_per_span": np.asarray(kin.q * self.chord * CL).real,
            "f_st": np.asarray(self.model.polar.f_st(seen)).real,
        }


def _with_flap(kin: StripKinematics, flap) -> StripKinematics:
    """The same kinematics with the flaps' equivalent angles added to the 3/4-chord angle (and to the
    angle the loads are resolved in, which is that same relative wind)."""
    from dataclasses import replace

    a = kin.inp.alpha_34 + np.broadcast_to(flap, kin.q.shape).reshape(-1)
    return replace(kin, inp=replace(kin.inp, alpha_34=a, theta_geo=a))


def _arctan2_imag(y, x):
    """Imaginary (derivative-carrying) part of arctan2 for complex-step arguments."""
    if not (np.iscomplexobj(y) or np.iscomplexobj(x)):
        return 0.0
    y = np.asarray(y, complex)
    x = np.asarray(x, complex)
    r2 = x.real**2 + y.real**2
    return 1j * (x.real * y.imag - y.real * x.imag) / r2
