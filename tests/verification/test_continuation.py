"""Pseudo-arclength continuation (flexwing.solvers.continuation) on problems with known answers.

- The cubic u^3 - u - lam = 0 (an S-shaped branch): folds at u = -+1/sqrt(3), lam = +-2/(3 sqrt 3),
  exactly; every point on the curve.
- A circle u^2 + lam^2 = 1 in two unknowns (u, w) with w = u^2: the branch turns through both folds
  lam = +-1 and returns.
- The pitchfork lam u - u^3 = 0 followed along u = 0: a branch point at lam = 0 (the determinant of
  the bordered Jacobian changes sign, the parameter's tangent component does not).
- A problem whose residual cannot be evaluated beyond lam = 0.5: the branch ends with
  ``solver-failure`` there, by name.

The refinement tolerances are those asked of the continuation (1e-10 on the arclength bracket);
the asserted tolerances are a little above them.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from flexwing.errors import InputError
from flexwing.solvers.continuation import (
    BRANCH_POINT, FOLD, ContinuationOptions, Evaluation, EvaluationFailure, Point, follow,
)


class Cubic:
    """F(u, lam) = u^3 - u - lam, one unknown."""

    def evaluate(self, u, lam, *, jacobian):
        F = np.array([u[0] ** 3 - u[0] - lam])
        if not jacobian:
            return Evaluation(F)
        return Evaluation(F, np.array([[3 * u[0] ** 2 - 1.0]]), np.array([-1.0]))


class Circle:
    """F(u, w, lam) = [u^2 + lam^2 - 1, w - u^2]: two unknowns, folds at lam = +-1."""

    def evaluate(self, x, lam, *, jacobian):
        u, w = x
        F = np.array([u * u + lam * lam - 1.0, w - u * u])
        if not jacobian:
            return Evaluation(F)
        return Evaluation(F, np.array([[2 * u, 0.0], [-2 * u, 1.0]]), np.array([2 * lam, 0.0]))


class Pitchfork:
    """F(u, lam) = lam u - u^3 (the trivial branch u = 0 meets u^2 = lam at lam = 0)."""

    def evaluate(self, u, lam, *, jacobian):
        F = np.array([lam * u[0] - u[0] ** 3])
        if not jacobian:
            return Evaluation(F)
        return Evaluation(F, np.array([[lam - 3 * u[0] ** 2]]), np.array([u[0]]))


def _start(u, lam):
    return Point(np.atleast_1d(np.array(u, float)), float(lam), np.zeros(0))


def test_both_folds_of_the_s_curve_are_found_and_refined_exactly():
    opt = ContinuationOptions(step=0.05, max_step=0.2, max_points=200, tolerance=1e-12, bounds=(-1.0, 1.0),
                              refine_tolerance=1e-10)
    u0 = -1.3247179572447458  # the real root of u^3 - u + 1 = 0, lam = -1
    br = follow(Cubic(), _start(u0, -1.0), options=opt, direction=1.0)
    assert br.end == "parameter-bound"
    folds = [s for s in br.special if s.kind == FOLD]
    assert len(folds) == 2 and all(s.refined for s in folds)
    lam_f = 2.0 / (3.0 * math.sqrt(3.0))
    (a, b) = sorted(folds, key=lambda s: s.index)
    # going up from lam = -1 on the lower branch, the first fold is the one at u = -1/sqrt(3)
    assert a.point.lam == pytest.approx(lam_f, abs=1e-9)
    assert a.point.u[0] == pytest.approx(-1 / math.sqrt(3), abs=1e-4)  # flat: u is O(sqrt) of lam's error
    assert b.point.lam == pytest.approx(-lam_f, abs=1e-9)
    assert b.point.u[0] == pytest.approx(1 / math.sqrt(3), abs=1e-4)
    for p in br.points:  # every point on the curve
        assert abs(p.u[0] ** 3 - p.u[0] - p.lam) < 1e-10
    assert abs(np.linalg.norm(br.points[-1].tangent) - 1.0) < 1e-12  # unit weights: a unit tangent


def test_chord_with_broyden_follows_the_same_branch():
    common = dict(step=0.05, max_step=0.2, max_points=200, tolerance=1e-12, bounds=(-1.0, 1.0),
                  refine_tolerance=1e-10)
    u0 = -1.3247179572447458
    newton = follow(Cubic(), _start(u0, -1.0), options=ContinuationOptions(**common))
    chord = follow(Cubic(), _start(u0, -1.0), options=ContinuationOptions(chord=True, **common))
    lam_n = sorted(s.point.lam for s in newton.special if s.kind == FOLD)
    lam_c = sorted(s.point.lam for s in chord.special if s.kind == FOLD)
    assert lam_c == pytest.approx(lam_n, abs=1e-9)
    for p in chord.points:
        assert abs(p.u[0] ** 3 - p.u[0] - p.lam) < 1e-10


def test_a_closed_branch_turns_through_both_folds():
    opt = ContinuationOptions(step=0.05, max_step=0.1, max_points=90, tolerance=1e-12, refine_tolerance=1e-10)
    br = follow(Circle(), _start([1.0, 1.0], 0.0), options=opt, direction=1.0)
    folds = sorted(s.point.lam for s in br.special if s.kind == FOLD)
    assert len(folds) >= 2
    assert folds[0] == pytest.approx(-1.0, abs=1e-9)
    assert folds[-1] == pytest.approx(1.0, abs=1e-9)
    for p in br.points:
        assert abs(p.u[0] ** 2 + p.lam ** 2 - 1.0) < 1e-10 and abs(p.u[1] - p.u[0] ** 2) < 1e-10


def test_a_branch_point_is_reported_where_the_determinant_changes_sign():
    opt = ContinuationOptions(step=0.1, max_step=0.1, max_points=40, tolerance=1e-12, bounds=(-1.0, 1.0))
    br = follow(Pitchfork(), _start(0.0, -1.0), options=opt, direction=1.0)
    bps = [s for s in br.special if s.kind == BRANCH_POINT]
    assert len(bps) == 1 and not bps[0].refined
    i = bps[0].index
    assert br.points[i - 1].lam < 0.0 <= br.points[i].lam  # between the two points around lam = 0
    assert not any(s.kind == FOLD for s in br.special)


def test_a_problem_test_function_is_refined_and_can_end_the_branch():
    class WithTest(Cubic):
        def tests(self, point):
            return {"u-crosses-zero": float(point.u[0])}

    opt = ContinuationOptions(step=0.05, max_step=0.2, max_points=200, tolerance=1e-12, bounds=(-1.0, 1.0),
                              refine_tolerance=1e-10, stop_at=("u-crosses-zero",))
    br = follow(WithTest(), _start(-1.3247179572447458, -1.0), options=opt)
    assert br.end == "u-crosses-zero"
    sp = br.special[-1]
    assert sp.kind == "u-crosses-zero" and sp.refined
    assert sp.point.u[0] == pytest.approx(0.0, abs=1e-8)
    assert sp.point.lam == pytest.approx(0.0, abs=1e-8)  # u = 0 on the curve: lam = 0
    assert br.points[-1] is sp.point


def test_the_branch_ends_by_name_where_the_residual_cannot_be_evaluated():
    class Wall(Cubic):
        def evaluate(self, u, lam, *, jacobian):
            if lam > 0.5:
                raise EvaluationFailure("no solution beyond 0.5")
            return super().evaluate(u, lam, jacobian=jacobian)

    opt = ContinuationOptions(step=0.05, max_step=0.2, min_step=1e-4, max_points=500, tolerance=1e-12)
    br = follow(Wall(), _start(1.0, 0.0), options=opt, direction=1.0)  # the upper branch, lam increasing
    assert br.end == "solver-failure"
    assert "no solution beyond 0.5" in br.message
    assert 0.5 - 1e-3 < max(p.lam for p in br.points) <= 0.5


def test_options_are_checked():
    with pytest.raises(InputError):
        ContinuationOptions(step=0.5, max_step=0.1)
    with pytest.raises(InputError):
        ContinuationOptions(bounds=(1.0, 0.0))
    with pytest.raises(InputError):
        ContinuationOptions(tolerance=-1.0)
