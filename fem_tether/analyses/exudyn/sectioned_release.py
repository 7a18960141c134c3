"""Release of a non-uniform tether (sections, tapers, point masses; uniform tension)."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from fem_tether.analyses import exudyn_errors as err
from fem_tether.analyses.exudyn.eigen import _fem_solution, modal_elements
from fem_tether.analyses.exudyn.end_mass_transient import _fit_problem
from fem_tether.analyses.exudyn.targets import FEM_ACCURACY, NONLINEAR_FACTOR
from fem_tether.analysis import AnalysisOutput
from fem_tether.checks import NotVerified
from fem_tether.exudyn_models import (
    ExudynModes,
    stretching_shift,
)
from fem_tether.model import Case
from fem_tether.profile import max_bending_stiffness
from fem_tether.signals import (
    fit_frequencies,
    generalized_alpha_correction,
)

#: Release of a non-uniform tether: modes reported, modes fitted (the release excites
#: every low mode), record in periods of mode 1, steps per period of the highest fitted
#: mode (the trapezoidal rule's period error is removed exactly, so the step sets only
#: Newton's work and the fit's sampling: measured at 20 per period, two-section string
#: and climber, 36 elements, the corrected frequencies within 2e-6 of the exact ones).
RELEASE_REPORTED = 3
RELEASE_FITTED = 5
RELEASE_PERIODS = 20.0
RELEASE_STEPS_PER_PERIOD = 20


def _has_bending(tether) -> bool:
    """EI > 0 anywhere (``tether.bending_stiffness`` or a section's own)."""
    return max_bending_stiffness(tether) > 0.0


def sectioned_release_check(
    case: Case, previous: Mapping[str, AnalysisOutput], modes: ExudynModes | None = None
):
    """Release a non-uniform tether held under a uniform tension; fit its frequencies.

    The Exudyn model of :func:`~fem_tether.exudyn_models.sectioned.build_sectioned`
    (per-element cables, point masses on doubled nodes, the tapers' correction mass),
    released from the first three string shapes at rest (``case.transient.
    initial_midspan`` if given, else a linear amplitude: stretching shift 1e-8), the
    trapezoidal rule's period error removed exactly (linear time-invariant), the lowest
    RELEASE_FITTED frequencies fitted at once from the reference spectrum's guesses.
    Checks ``modal.in_plane.exudyn_transient.omega_<n>.vs_exact`` (verification: the
    exact sectioned string) or ``...vs_fem`` (an ``axial_stiffness_end`` taper: no
    closed form), n = 1..3. Error model, SAFETY x (fit bias 24 r/(Delta T^2 omega) from
    the modes left out, r the largest left-out amplitude the residual allows, Delta the
    gap to the first mode not fitted + the spatial error of the same model, its
    linearised modes at the same elements against the reference + the nonlinear bound
    NONLINEAR_FACTOR x the stretching shift at the largest EA + Newton's increments).

    Parameters
    ----------
    case : Case
    previous : mapping
        Earlier analyses (the modal FEM, if it ran).
    modes : ExudynModes, optional
        In-plane linearised modes of the same model at the transient's elements.

    Returns
    -------
    (ndarray omega [rad/s] or None, ExudynTransient or None, list of Check or NotVerified)
    """
    from fem_tether.analyses.modal import _sectioned_reference
    from fem_tether.exudyn_models import linear_amplitude
    from fem_tether.exudyn_models.sectioned import simulate_sectioned
    from fem_tether.profile import axial_stiffness_at

    tol = case.tolerances
    tether, tr = case.tether, case.transient
    n_rep = min(RELEASE_REPORTED, case.solver.modes)
    n_fit = max(RELEASE_FITTED, n_rep)
    exact_ref = None if _has_bending(tether) else _sectioned_reference(case, n_fit + 1)
    if exact_ref is not None:
        spectrum, label, extra = np.asarray(exact_ref.omega), "exact", 0.0
    else:
        spectrum = np.asarray(_fem_solution(case, previous, n_fit + 1).in_plane.omega)
        label, extra = "fem", FEM_ACCURACY
    names = [f"modal.in_plane.exudyn_transient.omega_{k + 1}.vs_{label}" for k in range(n_rep)]
    guesses, reported = spectrum[:n_fit], spectrum[:n_rep]
    elements = modes.elements if modes is not None else modal_elements(case)
    ea_max = float(np.max(axial_stiffness_at(tether, np.linspace(0.0, tether.length, 201))))
    tension = float(case.tension.value)
    amplitude = abs(tr.initial_midspan) if tr is not None and tr.initial_midspan else 0.0
    amplitude = amplitude or linear_amplitude(ea_max, tension, tether.length)
    duration = RELEASE_PERIODS * 2.0 * math.pi / float(spectrum[0])
    if tr is not None:
        duration = max(duration, float(tr.duration))
    h = 2.0 * math.pi / (RELEASE_STEPS_PER_PERIOD * float(guesses[-1]))
    run_ = simulate_sectioned(
        case, elements=elements, step_size=h, duration=duration, amplitude=amplitude
    )
    fit = fit_frequencies(run_.t, run_.midspan, guesses, full=True)
    raw = fit.omega[:n_rep]
    problem = _fit_problem(fit.omega, guesses, fit.residual, duration)
    if problem:
        return None, run_, [NotVerified(n, problem) for n in names]
    omega = np.asarray(generalized_alpha_correction(raw, run_.step_size, 1.0))
    bias = err.fit_bias(
        reported,
        float(spectrum[n_fit] - spectrum[n_fit - 1]),
        duration,
        fit.left_out_ratio()[:n_rep],
    )
    if modes is not None and modes.elements == run_.elements:
        spatial = np.abs(np.asarray(modes.omega)[:n_rep] / reported - 1.0)
        spatial_what = f"its linearised modes at {run_.elements} elements vs the reference"
    else:
        spatial = err.eigen_error(
            np.arange(1, n_rep + 1),
            run_.elements,
            length=tether.length,
            tension=tension,
            axial_stiffness=ea_max,
            bending_stiffness=tether.bending_stiffness,
        )
        spatial_what = "the a-priori cubic ANCF model"
    nonlinear = NONLINEAR_FACTOR * stretching_shift(ea_max, tension, tether.length, amplitude)
    newton = run_.newton_tolerance / amplitude
    checks = []
    for k, (value, ref) in enumerate(zip(omega, reported, strict=True)):
        parts = {
            "fit": float(bias[k]),
            "spatial": float(spatial[k]) + extra,
            "nonlinear": nonlinear,
            "Newton": newton,
        }
        checks.append(
            err.budget_check(
                names[k],
                float(value),
                float(ref),
                parts,
                tol,
                f"spatial: {spatial_what}"
                + (f" + the FEM's accuracy {FEM_ACCURACY:g}" if extra else "")
                + f"; release a = {amplitude:.3g} m (3 string shapes), h = "
                f"{run_.step_size:.4g} s (trapezoidal period error removed exactly), record "
                f"{duration:.4g} s, {n_fit} frequencies fitted",
            )
        )
    return omega, run_, checks
