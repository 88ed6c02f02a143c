"""The parts of a whole aircraft as data: free flight, control surfaces and thrust.

A case with a :class:`Body` is **free**: no clamp holds it; its six rigid-body motions are
unknowns like its deformation, and gravity, the strips and the thrust act on it.  The free
stream is the aircraft's motion through still air: the analyses work in the inertial frame
that moves with the trimmed flight velocity (so a trimmed aircraft is at rest in it, and the
air flows past at ``flight.speed`` along +x).

A :class:`Control` is a trailing-edge flap on a span range of a member; surfaces with the same
``name`` deflect together, each by ``gain`` times the control's deflection (ailerons as an
antisymmetric pair: gains +1 and -1; an elevator from two halves: two surfaces of gain 1).
A :class:`Thrust` is a point force; thrusts with the same name share one magnitude.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

from flexwing.model.case import MemberPoint, Vec3


def path_gravity(g, gamma: float) -> tuple[float, float, float]:
    """The gravity vector ``g`` (the case's, m/s^2) in the axes of a flight whose straight path
    climbs at ``gamma`` (rad; < 0 descends), the air along +x: turned about the y axis so that a
    climb gives it the component |g| sin(gamma) along +x (for g = (0, 0, -g): (g sin gamma, 0,
    -g cos gamma)).  Trim solves a climb or glide in these axes (:mod:`flexwing.analysis.trim`)."""
    gx, gy, gz = (float(v) for v in g)
    c, s = math.cos(gamma), math.sin(gamma)
    return (c * gx - s * gz, gy, s * gx + c * gz)


@dataclass(frozen=True)
class Body:
    """Free flight.  ``reference`` is the point whose attitude is the aircraft's (None: the first
    member's first point): ``flight.root_aoa_deg`` pitches the structure about it, trim holds its
    position and heading and finds its pitch.  ``trim_control`` is the control that trim uses to
    balance lift and pitching moment together (None: the control named ``elevator`` if there is
    one)."""

    reference: Optional[MemberPoint] = None
    trim_control: Optional[str] = None


def thin_airfoil_flap(hinge: float) -> tuple[float, float]:
    """(dCL/ddelta, dCM/ddelta about the quarter chord), per rad, of a trailing-edge flap hinged at
    chord fraction ``hinge`` from the leading edge, by thin-airfoil theory (Glauert 1927; Abbott &
    von Doenhoff, *Theory of Wing Sections*, 1959, §8.8):

        cos theta_h = 1 - 2 x_h,   CL_d = 2 (pi - theta_h + sin theta_h),
        CM_d = -sin(theta_h) (1 - cos theta_h) / 2.
    """
    th = math.acos(1.0 - 2.0 * hinge)
    return 2.0 * (math.pi - th + math.sin(th)), -0.5 * math.sin(th) * (1.0 - math.cos(th))


@dataclass(frozen=True)
class Control:
    """A trailing-edge control surface on ``member`` between span fractions ``eta`` (start, end),
    hinged at chord fraction ``hinge`` from the leading edge.  Its increments per radian of
    deflection (positive trailing edge down): ``cl_delta`` (lift, entering the strip's unsteady
    model as an equivalent angle of attack), ``cm_delta`` (moment about the aerodynamic centre,
    nose-up positive) and ``cd_delta`` (drag, on |delta|); None: thin-airfoil theory for the lift
    and moment, no drag.  ``gain`` multiplies the control's deflection on this surface;
    ``deflection_deg`` is the deflection when nothing else sets it."""

    name: str
    member: str
    eta: tuple[float, float] = (0.0, 1.0)
    hinge: float = 0.75
    cl_delta: Optional[float] = None
    cm_delta: Optional[float] = None
    cd_delta: float = 0.0
    gain: float = 1.0
    deflection_deg: float = 0.0

    @property
    def increments(self) -> tuple[float, float, float]:
        """(dCL, dCM, dCD) per rad of this surface's deflection."""
        cl, cm = thin_airfoil_flap(self.hinge)
        return (cl if self.cl_delta is None else self.cl_delta, cm if self.cm_delta is None else self.cm_delta,
                self.cd_delta)


@dataclass(frozen=True)
class Thrust:
    """A point force at ``at`` along the unit ``direction`` (global axes of the undeformed
    structure; default forward, -x), turning with the section there when ``follower``.
    ``magnitude`` (N) None: found by trim (thrust = drag)."""

    name: str
    at: MemberPoint
    direction: Vec3 = (-1.0, 0.0, 0.0)
    follower: bool = True
    magnitude: Optional[float] = None
