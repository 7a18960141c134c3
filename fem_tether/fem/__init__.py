"""Nonlinear cable finite elements: statics, linearisation and modal analysis.

Public entry point: :func:`solve_modal` (``fem_tether.fem.solve``: the linearisation and
the eigenproblems), on the problem data of ``fem_tether.fem.setup`` (case -> mesh,
supports, field and the stretched equilibrium: :func:`fem_problem`).
"""

from __future__ import annotations

from fem_tether.fem.accuracy import solve_to_tolerance
from fem_tether.fem.setup import FemProblem, fem_problem
from fem_tether.fem.solve import FemEquilibrium, ModalSolution, PlaneModes, solve_modal

__all__ = [
    "FemEquilibrium",
    "FemProblem",
    "ModalSolution",
    "PlaneModes",
    "fem_problem",
    "solve_modal",
    "solve_to_tolerance",
]
