"""Rotating and orbiting cases: the turning-frame models' eigenvalues vs the FEM."""

from __future__ import annotations

import math
import time
from collections.abc import Mapping

import numpy as np

from fem_tether.analyses import exudyn_errors as err
from fem_tether.analyses.exudyn.cross_check import ExudynCrossCheck
from fem_tether.analyses.exudyn.eigen import _fem_solution, _refinement
from fem_tether.analyses.exudyn.rotating_transient import rotating_cross_check
from fem_tether.analyses.exudyn.targets import FEM_ACCURACY, FRAME_REFINEMENT_MAX
from fem_tether.analysis import AnalysisOutput
from fem_tether.checks import NotVerified, make_check
from fem_tether.errors import SolveError
from fem_tether.model import Case


def rotating_axial_omega(case: Case, count: int) -> np.ndarray:
    """Exact axial frequencies [rad/s] of a rotating tether (no Coriolis coupling).

    About the stretched equilibrium, in the material coordinate s, the axial
    displacement obeys EA u'' + rho (omega^2 + Omega^2) u = 0 (the cable law
    T = EA (|r'| - 1) is linear in u', the centrifugal force rho Omega^2 (x + u) adds
    rho Omega^2 u), with u(0) = 0 and, at the tip mass, EA u'(L) = M_E (omega^2 +
    Omega^2) u(L). With u = sin(k s), k^2 = rho (omega^2 + Omega^2)/EA:
    kL tan(kL) = rho L/M_E, one root in each ((j - 1) pi, (j - 1/2) pi); without an end
    mass kL = (j - 1/2) pi. omega^2 = EA k^2/rho - Omega^2.
    """
    from scipy.optimize import brentq

    t, model = case.tether, case.tension
    roots = []
    for j in range(1, count + 1):
        if model.end_mass == 0.0:
            roots.append((j - 0.5) * math.pi)
            continue
        beta = t.mass_per_length * t.length / model.end_mass

        def g(x, beta=beta):
            return x * math.sin(x) - beta * math.cos(x)

        lo, hi = (j - 1) * math.pi, (j - 0.5) * math.pi
        roots.append(brentq(g, lo, hi, xtol=1e-15, rtol=1e-15))
    k = np.asarray(roots) / t.length
    return np.sqrt(
        np.maximum(t.axial_stiffness * k**2 / t.mass_per_length - model.spin_rate**2, 0.0)
    )


def _run_frame(case: Case, previous: Mapping[str, AnalysisOutput], start: float) -> AnalysisOutput:
    """Rotating or orbiting case: frame eigenvalues vs the FEM; rotating: inertial run."""
    from fem_tether.exudyn_models import orbit_frame_modes, rotating_frame_modes

    tol = case.tolerances
    fem = _fem_solution(case, previous)
    orbiting = case.tension.model == "gravity_gradient"
    build = orbit_frame_modes if orbiting else rotating_frame_modes
    frame = build(case)
    # the same model at twice the elements: the change bounds the error at N (2 x it,
    # if the error at least halves), and catches what does not converge: Exudyn's
    # stiffness is a finite-difference Jacobian, whose noise reached 1e-7 on the
    # Coriolis-coupled modes of a 100 km tether (their axial bounce among them)
    fine = None
    if 2 * frame.elements <= FRAME_REFINEMENT_MAX:
        try:
            fine = build(case, elements=2 * frame.elements)
        except (SolveError, ValueError):
            fine = None
    tether = case.tether
    mean_tension = float(np.mean(fem.equilibrium.tension))
    # the orbit frame's body-force terms (gravity-gradient expansion) are project code,
    # as the FEM's: the same physics computed twice, not an independent reference
    kind = "consistency" if orbiting else "verification"

    def frame_tolerance(omega, top, count=None):
        """Per-mode tolerance: the ANCF model with the problem's own conditioning."""
        omega = np.asarray(omega, float)
        flexible = omega[omega > 0.0]
        base = np.where(omega > 0.0, omega, flexible[0] if flexible.size else 1.0)
        kappa = (top / base) ** 2 if top else None
        k = np.arange(1, omega.size + 1) if count is None else count
        return err.SAFETY * err.frame_eigen_error(k, frame.elements, tether, mean_tension, kappa)

    model = (
        f"{err.SAFETY:g} x cubic ANCF discretisation {err.FRAME_CONSTANT:g} (n/"
        f"{frame.elements})^6 (frame models, tension varying along the tether) + "
        f"round-off 4 eps [(omega_max/omega_n)^2 + (EA/T_mean) N/48], EA/T_mean = "
        f"{tether.axial_stiffness / mean_tension:.3g}) + FEM "
        f"{FEM_ACCURACY:g}"
        + (
            "; body-force terms are project code"
            if orbiting
            else "; centrifugal and Coriolis terms exact (linear)"
        )
    )
    checks: list = []
    fragment: dict = {"modal": {"in_plane": {}, "out_of_plane": {}}}
    for plane, key, omega, reference in (
        ("in_plane", "exudyn", frame.in_plane, fem.in_plane.omega),
        ("out_of_plane", "exudyn", frame.out_of_plane, fem.out_of_plane.omega),
        ("in_plane", "exudyn_coriolis", frame.in_plane_coriolis, fem.in_plane_coriolis),
    ):
        fragment["modal"][plane][key] = {
            "omega": [float(w) for w in omega],
            "elements": frame.elements,
        }
        label = "fem_coriolis" if key == "exudyn_coriolis" else "fem"
        reference = np.asarray(reference)
        flexible = reference[reference > 0.0]
        top = frame.spectrum_top.get("in_plane_coriolis" if key == "exudyn_coriolis" else plane)
        estimate = frame_tolerance(omega, top) + FEM_ACCURACY
        study = _refinement(
            omega,
            None
            if fine is None
            else {
                ("in_plane", "exudyn"): fine.in_plane,
                ("out_of_plane", "exudyn"): fine.out_of_plane,
                ("in_plane", "exudyn_coriolis"): fine.in_plane_coriolis,
            }[(plane, key)],
        )
        for i, (value, ref) in enumerate(zip(omega, reference, strict=False)):
            checks.append(
                make_check(
                    f"modal.{plane}.{key}.omega_{i + 1}.vs_{label}",
                    kind,
                    value,
                    ref,
                    max(float(estimate[i]), float(study[i]) + FEM_ACCURACY),
                    tol,
                    error_model=f"n = {i + 1}: the larger of {model}, and 2 x the change "
                    f"from {frame.elements} to {2 * frame.elements} elements "
                    + (
                        f"({study[i]:.2g})"
                        if fine is not None
                        else f"(not run: {2 * frame.elements} > {FRAME_REFINEMENT_MAX} elements)"
                    ),
                    scale=float(flexible[0]) if ref == 0.0 and flexible.size else None,
                )
            )
    # the axial modes, labelled apart (the FEM lists transverse modes only)
    fragment["modal"]["in_plane"]["exudyn"]["axial_omega"] = [float(w) for w in frame.axial]
    fragment["modal"]["in_plane"]["exudyn_coriolis"]["axial_omega"] = [
        float(w) for w in frame.coriolis_axial
    ]
    not_verified = [
        NotVerified(
            f"modal.in_plane.exudyn_coriolis.axial_omega_{j + 1}",
            "the Coriolis-coupled axial modes have no independent reference (the FEM lists "
            "transverse modes only)",
        )
        for j in range(frame.coriolis_axial.size)
    ]
    if orbiting or not tether.uniform:
        not_verified += [
            NotVerified(
                f"modal.in_plane.exudyn.axial_omega_{j + 1}",
                "no closed form for the axial modes in the gravity gradient"
                if orbiting
                else "no closed form for the axial modes of a tether with sections or point masses",
            )
            for j in range(frame.axial.size)
        ]
    else:
        axial_exact = rotating_axial_omega(case, frame.axial.size)
        axial_tol = np.maximum(
            frame_tolerance(frame.axial, frame.spectrum_top.get("axial")),
            _refinement(frame.axial, None if fine is None else fine.axial),
        )
        for j, (value, ref) in enumerate(zip(frame.axial, axial_exact, strict=True)):
            checks.append(
                make_check(
                    f"modal.in_plane.exudyn.axial_omega_{j + 1}.vs_exact",
                    "verification",
                    value,
                    ref,
                    float(axial_tol[j]),
                    tol,
                    error_model=f"j = {j + 1}: {err.SAFETY:g} x (cubic ANCF discretisation "
                    f"{err.FRAME_CONSTANT:g} (j/{frame.elements})^6 + round-off of the axial "
                    "block's conditioning (omega_max/omega_j)^2), or 2 x the change to "
                    f"{2 * frame.elements} elements if larger; reference "
                    "kL tan(kL) = rho L/M_E, omega^2 = EA k^2/rho - Omega^2",
                )
            )
    if orbiting:  # eigenvalues only: the body-force field is linearised
        data = ExudynCrossCheck({}, {}, rotating_frame=frame)
        notes = ()
    else:
        data, more, notes, entries = _inertial_transient(case, frame)
        checks += more
        for plane, entry in entries.items():
            fragment["modal"][plane]["exudyn_transient"] = entry
    return AnalysisOutput(
        "exudyn",
        fragment,
        tuple(checks),
        time.perf_counter() - start,
        data,
        not_verified=tuple(not_verified),
        notes=notes,
    )


def _inertial_transient(case: Case, frame):
    """The rotating case's inertial-frame transient (:func:`rotating_cross_check`, the
    frame model's axial modes left out of its fit): (:class:`ExudynCrossCheck`, its
    checks, notes, results.json ``modal.<plane>.exudyn_transient`` by plane: fitted
    ``omega`` [rad/s], ``step_size`` [s], ``duration`` [s], ``amplitude`` [m], ...)."""
    omegas, rot, checks = rotating_cross_check(case, frame.coriolis_axial)
    notes = () if rot is not None else ("the inertial-frame transient was " + checks[0].reason,)
    entries = {
        plane: {
            "omega": [float(w) for w in omega],
            "elements": rot.elements,
            "step_size": rot.step_size,
            "duration": float(rot.t[-1]),
            "amplitude": rot.amplitude,
            "spectral_radius": rot.spectral_radius,
        }
        for plane, omega in omegas.items()
    }
    data = ExudynCrossCheck(
        {}, {}, None, None, 0, rotating=rot, rotating_omega=omegas, rotating_frame=frame
    )
    return data, checks, notes, entries
