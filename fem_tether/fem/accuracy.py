"""Accuracy-targeted modal solve: the a-priori mesh checked a-posteriori (issue 14).

``solver.tolerance`` (relative, default 1e-10) sizes the default mesh by the measured
error law of :func:`fem_tether.fem.setup.default_mesh` (the a-priori estimate). The
check: the same case on the default mesh plus one element (same order, same grading);
for a mesh of E elements of order p whose error falls as E^(-2p), the error of the
coarser frequencies is

    e_E ~ |omega_E - omega_(E+1)| / omega_(E+1) / (1 - (E/(E+1))^(2p)),

the a-posteriori estimate (per plane, max over the non-rigid ``fem`` frequencies). When it
exceeds the tolerance the mesh grows by one element and is checked again (at most
``MAX_REFINEMENTS`` times; the estimate is reported either way). A mesh given in
``[solver]`` (``elements``) is used as given and not estimated.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from fem_tether.fem.solve import PLANES, ModalSolution, solve_modal
from fem_tether.limits import DEFAULT_TOLERANCE
from fem_tether.model import Case

#: Largest number of one-element refinements when the estimate exceeds the tolerance.
MAX_REFINEMENTS = 4


def error_estimate(coarse: ModalSolution, fine: ModalSolution) -> dict[str, float]:
    """Estimated max relative error of ``coarse``'s ``fem`` frequencies per plane [-].

    ``fine``: the same case on a finer mesh of the same order (module docstring). Rigid
    modes (omega = 0 on the fine mesh) are left out; a plane with none left gets 0.
    """
    ratio = coarse.elements / fine.elements
    if ratio >= 1.0:
        raise ValueError(
            f"the check mesh ({fine.elements} elements) must be finer than "
            f"the mesh checked ({coarse.elements})"
        )
    rate = 1.0 - ratio ** (2 * coarse.order)
    out = {}
    for plane in PLANES:
        w_c = np.asarray(getattr(coarse, plane).omega, dtype=float)
        w_f = np.asarray(getattr(fine, plane).omega, dtype=float)[: w_c.size]
        moving = w_f > 0.0
        d = np.abs(w_c[moving] - w_f[moving]) / w_f[moving]
        out[plane] = float(np.max(d) / rate) if d.size else 0.0
    return out


def solve_to_tolerance(case: Case, *, max_refinements: int = MAX_REFINEMENTS) -> ModalSolution:
    """:func:`fem_tether.fem.solve.solve_modal` on the a-priori mesh of
    ``case.solver.tolerance``, checked (and refined) a-posteriori.

    Returns
    -------
    ModalSolution
        With ``error_estimate`` set (None when ``solver.elements`` is given); its
        ``timing`` is that of the accepted solve, plus ``error_estimate`` [s], the time of
        the checks.
    """
    solution = solve_modal(case)
    if case.solver.elements is not None:
        return solution
    tolerance = getattr(case.solver, "tolerance", DEFAULT_TOLERANCE)
    checking = 0.0
    refine = 0
    while True:
        step = 1
        fine = solve_modal(case, coriolis=False, refine=refine + step)
        checking += fine.timing["total"]
        # a mesh aligned with sections may round both counts to the same mesh: grow
        # until the check mesh is finer (else the estimate would be a false 0)
        while fine.elements <= solution.elements and step < 2 * MAX_REFINEMENTS:
            step += 1
            fine = solve_modal(case, coriolis=False, refine=refine + step)
            checking += fine.timing["total"]
        estimate = error_estimate(solution, fine)
        if max(estimate.values()) <= tolerance or refine >= max_refinements:
            break
        refine += 1
        solution = solve_modal(case, refine=refine)
        checking += solution.timing["total"]
    timing = dict(solution.timing)
    timing["error_estimate"] = checking
    return dataclasses.replace(solution, error_estimate=estimate, timing=timing)


__all__ = ["MAX_REFINEMENTS", "error_estimate", "solve_to_tolerance"]
