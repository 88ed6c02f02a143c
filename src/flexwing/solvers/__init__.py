"""Solvers: Newton with load stepping, continuation, time integration, eigen solvers, periodic orbits.

:mod:`~flexwing.solvers.continuation` follows the solutions of F(u, lam) = 0 by pseudo-arclength
continuation for any problem that gives its residual and Jacobian; :mod:`~flexwing.solvers.periodic`
makes periodic orbits of an autonomous system (a flow map with its sensitivities) such a problem
(shooting, phase condition, Floquet multipliers, the start at a Hopf point).  Neither knows about
wings: :mod:`flexwing.analysis.periodic` builds the wing's period map on the time integrator.
"""
