"""Entry point of the ``exudyn`` analysis (:func:`run`): which cross-checks a case gets."""

from __future__ import annotations

import time
from collections.abc import Mapping

import numpy as np

from fem_tether import loads
from fem_tether.analyses.exudyn.cross_check import ExudynCrossCheck
from fem_tether.analyses.exudyn.eigen import _modal_checks, exact_omega, modal_elements
from fem_tether.analyses.exudyn.end_mass_transient import end_mass_transient_check
from fem_tether.analyses.exudyn.fluid_transient import transient_cross_check
from fem_tether.analyses.exudyn.frames import _run_frame
from fem_tether.analyses.exudyn.sectioned_release import sectioned_release_check
from fem_tether.analysis import AnalysisOutput
from fem_tether.checks import NotVerified
from fem_tether.exudyn_models import (
    linearized_modes,
)
from fem_tether.model import Case


def run(case: Case, previous: Mapping[str, AnalysisOutput]) -> AnalysisOutput:
    """Exudyn cross-checks of one case (see the package docstring); a case with a
    ``[forced]`` table also gets the forced response's
    (:mod:`fem_tether.analyses.exudyn_forced`)."""
    output = _run_models(case, previous)
    if case.forced is None:
        return output
    from fem_tether.analyses import exudyn_forced

    return exudyn_forced.extend(case, output)


def _run_models(case: Case, previous: Mapping[str, AnalysisOutput]) -> AnalysisOutput:
    model = case.tension
    start = time.perf_counter()
    if loads.ends(model).dead_tension is None:  # a body-force model: the frame models
        return _run_frame(case, previous, start)
    planes = ["in_plane"] if case.fluid is not None else ["in_plane", "out_of_plane"]
    reference = exact_omega(case, case.solver.modes)
    uniform = case.tether.uniform
    if not uniform:  # sections, tapers, point masses: the exact sectioned string
        from fem_tether.analyses.modal import _sectioned_reference

        sectioned = _sectioned_reference(case, case.solver.modes)
        reference = None if sectioned is None else np.asarray(sectioned.omega)
    modes, checks, fragment, tolerances = {}, [], {"modal": {}}, {}
    references = {}
    for plane in planes:
        m = linearized_modes(case, plane, elements=modal_elements(case))
        modes[plane] = m
        fine = None if uniform else linearized_modes(case, plane, elements=2 * modal_elements(case))
        more, tolerances[plane] = _modal_checks(case, plane, m, reference, previous, fine)
        checks += more
        fragment["modal"][plane] = {
            "exudyn": {"omega": [float(w) for w in m.omega], "elements": m.elements, "dofs": m.dofs}
        }
        if reference is not None:
            references[plane] = reference
    transient = gal = None
    n_gal = 0
    window = None
    notes: list[str] = []
    if not uniform:  # the release, scheduled from the spectrum ([transient]: a, record)
        omega_tr, released, more = sectioned_release_check(case, previous, modes["in_plane"])
        checks += more
        if omega_tr is not None:
            fragment["modal"]["in_plane"]["exudyn_transient"] = {
                "omega": [float(w) for w in omega_tr],
                "elements": released.elements,
                "step_size": released.step_size,
                "duration": float(released.t[-1]),
            }
        if case.transient is not None:
            notes.append(
                "a tether with sections or point masses: the [transient] table sets the "
                "release amplitude and the shortest record of the Exudyn release "
                "(modal.in_plane.exudyn_transient.*), no transient.exudyn history"
            )
    elif case.transient is not None:
        tr = case.transient
        if case.fluid is not None and model.boundary != "fixed":
            checks.append(
                NotVerified(
                    "transient.exudyn.midspan.rms_vs_galerkin",
                    "the Galerkin model pins the ends: no reference history for a fluid line "
                    "with free ends",
                )
            )
            notes.append(
                "no transient for a fluid line with free ends (the Galerkin reference pins them)"
            )
        elif case.fluid is not None and tr.initial_midspan == 0.0:
            checks.append(
                NotVerified(
                    "transient.exudyn.midspan.rms_vs_galerkin",
                    "released from zero in-plane deflection (initial_midspan = 0): every "
                    "history is zero, and the ALE fluid line is in plane only",
                )
            )
            notes.append(
                "no fluid-line transient: initial_midspan = 0 (nothing moves; "
                "the Exudyn fluid line is in plane only)"
            )
        elif case.fluid is not None:
            transient, gal, n_gal, more, window = transient_cross_check(case)
            checks += more
        else:
            transient, more = end_mass_transient_check(case, previous)
            checks += more
        if transient is not None:
            fragment["transient"] = {
                "exudyn": {
                    "t": [float(v) for v in transient.t],
                    "midspan": [float(v) for v in transient.midspan],
                    "step_size": transient.step_size,
                    "elements": transient.elements,
                    "galerkin_modes": n_gal,
                }
            }
            if window is not None:
                fragment["transient"]["exudyn"]["rms_window"] = window
    elapsed = time.perf_counter() - start
    data = ExudynCrossCheck(
        modes, references, transient, gal, n_gal, eigen_tolerance=tolerances, rms_window=window
    )
    return AnalysisOutput("exudyn", fragment, tuple(checks), elapsed, data, notes=tuple(notes))
