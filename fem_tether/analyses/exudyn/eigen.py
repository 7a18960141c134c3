"""Eigenvalue checks of the Exudyn models: linearised modes vs the closed form or the FEM."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from fem_tether import exact
from fem_tether.analyses import exudyn_errors as err
from fem_tether.analyses.exudyn.targets import FEM_ACCURACY
from fem_tether.analysis import AnalysisOutput
from fem_tether.checks import NotVerified, make_check
from fem_tether.exudyn_models import (
    ExudynModes,
)
from fem_tether.model import Case
from fem_tether.profile import max_bending_stiffness


def exact_omega(case: Case, n_modes: int) -> np.ndarray | None:
    """Closed form of a ``uniform`` case in the contract convention [rad/s], or None where
    there is none (the FEM is then the reference): ``exact.uniform_case_omega``."""
    return exact.uniform_case_omega(case, n_modes)


def modal_elements(case: Case) -> int:
    """Elements of the eigen cross-check: at least 6 per reported mode (even).

    The cubic ANCF cable converges at order 6 in the eigenvalues (measured rate
    5.9-6.1); with N >= 6 n the n-th frequency is within 0.016 (1/6)^6 = 3.4e-7
    (taut string, end-mass string alike). The ALE fluid line converges more slowly
    (near divergence, see ``exudyn_errors.flow_factor``): 8 per mode; with bending
    stiffness 16 per mode (order 4).
    """
    per_mode = 8 if case.fluid is not None else 6
    if max_bending_stiffness(case.tether) > 0.0:
        per_mode = 16
    n = max(case.exudyn.elements, per_mode * case.solver.modes)
    return n + n % 2


def _flow_factor(case: Case) -> float:
    if case.fluid is None:
        return 1.0
    return err.flow_factor(case.tension.value, case.fluid.mass_per_length, case.fluid.velocity)


def eigen_tolerances(case: Case, modes: ExudynModes) -> tuple[np.ndarray, list[str]]:
    """Per-mode tolerance [-] of a uniform case's Exudyn eigenfrequencies, and its model."""
    t = case.tether
    elements = modes.elements
    n = np.arange(1, modes.omega.size + 1)
    flow = _flow_factor(case)
    # conditioning (omega_max/omega_n)^2 of the discrete problem; a rigid mode (0) takes
    # the first flexible one's
    flexible = modes.omega[modes.omega > 0.0]
    base = np.where(modes.omega > 0.0, modes.omega, flexible[0] if flexible.size else 1.0)
    kappa = (modes.spectrum_top / base) ** 2 if modes.spectrum_top > 0 else None
    estimate = err.eigen_error(
        n,
        elements,
        length=t.length,
        tension=case.tension.value,
        axial_stiffness=t.axial_stiffness,
        bending_stiffness=max_bending_stiffness(t),
        flow=flow,
        conditioning=kappa,
    )
    rounding = err.roundoff(
        t.axial_stiffness,
        case.tension.value,
        elements,
        kappa if kappa is not None else 5.0 * (elements / n) ** 2,
        flow,
    )
    models = [
        f"{err.SAFETY:g} x (cubic ANCF discretisation {err.STRING_CONSTANT:g} "
        f"({k}/{elements})^6"
        + (f" x flow factor {flow:.3g}" if flow > 1.0 else "")
        + (
            f" + {err.BEAM_CONSTANT:g} b_n ({k}/{elements})^4 (bending)"
            if max_bending_stiffness(t) > 0.0
            else ""
        )
        + f" + round-off {r:.2g}: conditioning and EA/T = "
        f"{t.axial_stiffness / case.tension.value:.3g})"
        for k, r in zip(n, rounding, strict=True)
    ]
    return err.SAFETY * estimate, models


def _fem_solution(case: Case, previous: Mapping[str, AnalysisOutput], n_modes: int | None = None):
    """The FEM modes: the modal analysis's if it ran (and has enough), else solved here."""
    from fem_tether.fem import solve_modal

    modal = previous.get("modal")
    if (
        modal is not None
        and modal.data is not None
        and (n_modes is None or len(modal.data.in_plane.omega) >= n_modes)
    ):
        return modal.data
    return solve_modal(case, n_modes=n_modes)


def _modal_checks(
    case: Case,
    plane: str,
    modes: ExudynModes,
    reference: np.ndarray | None,
    previous: Mapping[str, AnalysisOutput],
    fine: ExudynModes | None = None,
) -> tuple[list, np.ndarray]:
    tol = case.tolerances
    tolerance, models = eigen_tolerances(case, modes)
    if fine is not None:
        # a non-uniform tether (per-element cables, tied twin nodes at the point masses,
        # the tapers' correction mass): the a-priori order-6 model of the uniform cable
        # is joined by 2 x the change to twice the elements, which bounds the error if
        # it at least halves and catches a construction that does not converge
        study = _refinement(modes.omega, fine.omega)
        tolerance = np.maximum(tolerance, study)
        models = [
            f"the larger of {text}, and 2 x the change from {modes.elements} to "
            f"{fine.elements} elements ({d:.2g})"
            for text, d in zip(models, study, strict=True)
        ]
    checks: list = []
    if reference is not None:
        checks += _frequency_checks(
            f"modal.{plane}.exudyn.omega_{{}}.vs_exact",
            "verification",
            modes.omega,
            reference,
            tolerance,
            tol,
            models,
            strict=True,
        )
    # without a closed form the FEM is the independent reference (verification); with
    # one it is the same model discretised twice (consistency), if the modal analysis ran
    fem = None
    if reference is None and case.fluid is not None and case.tension.boundary != "fixed":
        checks += [
            NotVerified(
                f"modal.{plane}.exudyn.omega_{i + 1}",
                "no closed form for a fluid line with free ends, and the FEM's "
                "fluid model holds the ends",
            )
            for i in range(modes.omega.size)
        ]
    elif reference is None:
        fem = getattr(_fem_solution(case, previous, modes.omega.size), plane)
    elif previous.get("modal") is not None and previous["modal"].data is not None:
        fem = getattr(previous["modal"].data, plane)
    if fem is not None:
        checks += _frequency_checks(
            f"modal.{plane}.exudyn.omega_{{}}.vs_fem",
            "verification" if reference is None else "consistency",
            modes.omega,
            np.asarray(fem.omega),
            tolerance + FEM_ACCURACY,
            tol,
            [text + f" + the FEM's default-mesh accuracy {FEM_ACCURACY:g}" for text in models],
            strict=False,
        )
    return checks, tolerance


def _frequency_checks(
    name: str, kind: str, omega, reference, tolerance, overrides, models, *, strict: bool
) -> list:
    """One check per mode: ``omega`` [rad/s] against ``reference`` [rad/s] with
    ``tolerance`` [-] and the error model ``models`` of each mode; ``name`` takes the mode
    number (``str.format``). A rigid reference mode (0 rad/s) is judged on the scale of
    the lowest flexible reference frequency [rad/s]. ``strict``: both lists as long."""
    reference = np.asarray(reference)
    flexible = reference[reference > 0.0]
    scale = float(flexible[0]) if flexible.size else None
    return [
        make_check(
            name.format(i + 1),
            kind,
            value,
            ref,
            tolerance[i],
            overrides,
            error_model=models[i],
            scale=scale if ref == 0.0 else None,
        )
        for i, (value, ref) in enumerate(zip(omega, reference, strict=strict))
    ]


def _refinement(coarse, fine) -> np.ndarray:
    """2 |omega_N / omega_2N - 1| per mode [-] (0 where the fine model is missing): the
    error at N if it at least halves from N to 2N elements."""
    coarse = np.asarray(coarse, float)
    if fine is None:
        return np.zeros(coarse.size)
    fine = np.asarray(fine, float)[: coarse.size]
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where(fine > 0.0, 2.0 * np.abs(coarse / fine - 1.0), 0.0)
    return np.pad(out, (0, coarse.size - out.size))
