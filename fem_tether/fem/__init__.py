"""Nonlinear cable finite elements: statics, linearisation and modal analysis.

Public entry point: :func:`solve_modal` (see ``fem_tether.fem.solve``).
"""

from __future__ import annotations

from fem_tether.fem.solve import FemEquilibrium, ModalSolution, PlaneModes, solve_modal

__all__ = ["FemEquilibrium", "ModalSolution", "PlaneModes", "solve_modal"]
