"""Rotating tether: the inertial-frame transient, its schedule and its fit."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fem_tether.analyses import exudyn_errors as err
from fem_tether.analyses.exudyn.end_mass_transient import _fit_problem
from fem_tether.analyses.exudyn.targets import (
    NONLINEAR_FACTOR,
    ROTATING_EXTRA,
    ROTATING_FIT_MODES,
    ROTATING_FIT_TARGET,
    ROTATING_LEFT_OUT_SHARE,
    ROTATING_MAX_STEPS,
    ROTATING_MIN_PERIODS,
    ROTATING_SPECTRAL_RADIUS,
    ROTATING_STEP_TARGET,
    ROTATING_STEPS_PER_PERIOD,
)
from fem_tether.checks import NotVerified
from fem_tether.errors import SolveError
from fem_tether.exudyn_models import (
    stretching_shift,
)
from fem_tether.model import Case
from fem_tether.signals import (
    fit_frequencies,
    generalized_alpha_correction,
    generalized_alpha_frequency,
)


@dataclass(frozen=True)
class RotatingSchedule:
    """Step, record and the a-priori error parts of a rotating transient.

    Parameters
    ----------
    step_size : float [s]
    duration : float [s]
    guesses : dict of str to ndarray [rad/s]
        Frequencies fitted per plane (reported modes first, then the extra transverse
        and the axial modes in range).
    reported : dict of str to ndarray [rad/s]
        The references of the reported (flexible) modes per plane.
    rigid : dict of str to int
        Rigid modes (omega = 0) per plane, listed before the fitted ones.
    gaps : dict of str to ndarray [rad/s]
        Per reported mode, the distance from the highest fitted frequency to the nearest
        one left out (transverse or axial): the fit's bias is ~ 1/(gap T^2).
    reason : str
        Why the transient is not run ('' if it is).
    """

    step_size: float
    duration: float
    guesses: dict
    reported: dict
    rigid: dict
    gaps: dict
    reason: str = ""


def _inplane_step_error(omega: np.ndarray, spin: float, h: float, rho: float) -> np.ndarray:
    """Relative in-plane frequency error of the integrator [-]: the inertial frame sees a
    rotating-frame mode at omega + Omega and |omega - Omega|, each with the
    integrator's (exactly known) period error; not removable after the demodulation, so
    bounded by the larger of the two absolute errors over omega."""
    out = []
    for w in np.atleast_1d(omega):
        seen = np.array([w + spin, abs(w - spin)])
        seen = seen[seen > 0.0]
        shift = np.abs(seen - generalized_alpha_frequency(seen, h, rho))
        out.append(float(np.max(shift)) / w)
    return np.asarray(out)


def rotating_schedule(
    case: Case,
    fem,
    axial: np.ndarray,
    step_size: float | None = None,
) -> RotatingSchedule:
    """Step and record of the inertial-frame transient from the case's frequencies.

    Record: ROTATING_MIN_PERIODS periods of the lowest reported flexible mode, longer if
    the fit's bias bound ``24 / (Delta omega T^2)`` (a mode left out, at Delta from the
    reported one, of relative amplitude <= 1) would exceed ROTATING_FIT_TARGET. Step:
    the in-plane period error (:func:`_inplane_step_error`) of every reported mode below
    ROTATING_STEP_TARGET, and ROTATING_STEPS_PER_PERIOD steps per period of the highest
    fitted frequency; ``case.exudyn.step_size`` replaces it when given. A schedule of
    more than ROTATING_MAX_STEPS steps is not run (``reason`` says why): a longer step
    would degrade the very frequencies it checks.
    """
    spin = case.tension.spin_rate
    n_fit = min(ROTATING_FIT_MODES, case.solver.modes)
    rho = ROTATING_SPECTRAL_RADIUS
    planes = {
        "out_of_plane": np.asarray(fem.out_of_plane.omega),
        "in_plane": np.asarray(fem.in_plane_coriolis),
    }
    guesses, reported, rigid, gaps = {}, {}, {}, {}
    for plane, omega in planes.items():
        flexible = omega[omega > 0.0]
        rigid[plane] = int(np.count_nonzero(omega == 0.0))
        fitted = flexible[: n_fit + ROTATING_EXTRA]
        left = flexible[n_fit + ROTATING_EXTRA :]
        if plane == "in_plane":  # the axial modes couple in by Coriolis: fit those in range
            top = fitted[-1] if fitted.size else 0.0
            fitted = np.concatenate([fitted, axial[axial <= top]])
            left = np.concatenate([left, axial[axial > top]])
        guesses[plane] = fitted
        reported[plane] = flexible[:n_fit]
        nearest = float(left.min()) if left.size else math.inf
        # the bias constant was measured with the gap from the highest fitted frequency
        gaps[plane] = np.full(reported[plane].size, nearest - float(np.max(fitted)))
    lowest = min(float(r[0]) for r in reported.values())
    duration = ROTATING_MIN_PERIODS * 2.0 * math.pi / lowest
    for plane in planes:
        need = (
            err.FIT_BIAS_CONSTANT
            * ROTATING_LEFT_OUT_SHARE
            / (ROTATING_FIT_TARGET * reported[plane] * gaps[plane])
        )
        duration = max(duration, float(np.sqrt(np.max(need))))
    highest = max(float(np.max(g)) for g in guesses.values())
    if step_size is None:
        h = 2.0 * math.pi / (ROTATING_STEPS_PER_PERIOD * highest)
        while (
            np.max(_inplane_step_error(reported["in_plane"], spin, h, rho)) > ROTATING_STEP_TARGET
        ):
            h *= 0.8
    else:
        h = float(step_size)
    reason = ""
    if duration / h > ROTATING_MAX_STEPS:
        reason = (
            f"not run: the record ({duration:.4g} s, {ROTATING_MIN_PERIODS:g} periods "
            f"of the lowest mode at least) needs {duration / h:.3g} steps of "
            f"{h:.3g} s (the in-plane period error), more than {ROTATING_MAX_STEPS}"
        )
    return RotatingSchedule(h, duration, guesses, reported, rigid, gaps, reason)


def rotating_cross_check(case: Case, axial: np.ndarray | None = None):
    """Inertial-frame Exudyn simulation of a rotating tether; fitted frequencies.

    The schedule (step, record) and every tolerance come from the case's frequencies
    before the run (:func:`rotating_schedule`). Per reported mode the tolerance is
    SAFETY x (fit bias bound + integrator period error + ANCF discretisation + stretching
    shift of the release + Newton): out of plane (Z, the same in both frames) the period
    error is removed exactly (:func:`generalized_alpha_correction`); in plane it cannot
    be after the demodulation and is bounded. Fitted frequencies that are not positive,
    distinct and ascending, or a fit that leaves the history unexplained, give
    NotVerified entries instead of checks.

    Parameters
    ----------
    case : Case
    axial : ndarray, optional [rad/s]
        Coriolis-coupled axial frequencies (from the rotating-frame model): fitted as
        nuisance components of the in-plane history.

    Returns
    -------
    (dict of plane -> ndarray omega [rad/s], RotatingTransient or None (not run), list of
    Check or NotVerified)
    """
    from fem_tether.exudyn_models import simulate_rotating
    from fem_tether.fem import solve_modal
    from fem_tether.profile import axial_stiffness_at

    tol = case.tolerances
    n_fit = min(ROTATING_FIT_MODES, case.solver.modes)
    fem = solve_modal(case, n_modes=n_fit + ROTATING_EXTRA + 2)
    axial = np.zeros(0) if axial is None else np.asarray(axial, float)
    plan = rotating_schedule(case, fem, axial, case.exudyn.step_size)
    rho = ROTATING_SPECTRAL_RADIUS
    if plan.reason:
        names = [
            f"modal.{plane}.exudyn_transient.omega_{plan.rigid[plane] + k + 1}.vs_{label}"
            for plane, label in (("out_of_plane", "fem"), ("in_plane", "fem_coriolis"))
            for k in range(plan.reported[plane].size)
        ]
        return {}, None, [NotVerified(n, plan.reason) for n in names]
    run_ = simulate_rotating(
        case, step_size=plan.step_size, duration=plan.duration, spectral_radius=rho, newmark=False
    )
    h = run_.step_size
    spin = case.tension.spin_rate
    tether = case.tether
    try:
        from fem_tether.exudyn_models import rotating_frame_modes

        # the same mesh as the run (a non-uniform tether: the same aligned mesh of the
        # same target count)
        coarse = rotating_frame_modes(
            case, elements=case.exudyn.elements, n_modes=n_fit + ROTATING_EXTRA + 1
        )
    except SolveError:
        coarse = None
    mean_tension = float(np.mean(fem.equilibrium.tension))
    ea_max = float(
        np.max(axial_stiffness_at(tether, np.linspace(0.0, tether.length, 201)))
        if not tether.uniform
        else tether.axial_stiffness
    )
    shift = stretching_shift(ea_max, mean_tension, tether.length, run_.amplitude)
    newton = run_.newton_tolerance / run_.amplitude  # Newton's increments, relative
    omegas, checks = {}, []
    for plane, signal, label in (
        ("out_of_plane", run_.out_of_plane, "fem"),
        ("in_plane", run_.in_plane, "fem_coriolis"),
    ):
        guesses, reported = plan.guesses[plane], plan.reported[plane]
        fit = fit_frequencies(run_.t, signal, guesses, trend=True, full=True)
        raw = fit.omega[: reported.size]
        names = [
            f"modal.{plane}.exudyn_transient.omega_{plan.rigid[plane] + k + 1}.vs_{label}"
            for k in range(reported.size)
        ]
        problem = _fit_problem(raw, guesses[: reported.size], fit.residual, plan.duration)
        bias = err.fit_bias(
            reported, plan.gaps[plane], plan.duration, fit.left_out_ratio()[: reported.size]
        )
        if problem:
            checks += [NotVerified(n, problem) for n in names]
            continue
        if plane == "out_of_plane":
            fitted = generalized_alpha_correction(raw, h, rho)  # exact for Z
            step = np.zeros(reported.size)
        else:
            fitted = raw
            step = _inplane_step_error(reported, spin, h, rho)
        omegas[plane] = np.concatenate([np.zeros(plan.rigid[plane]), fitted])
        n_mode = plan.rigid[plane] + np.arange(1, reported.size + 1)
        # Exudyn's spatial error at the transient's elements: its rotating-frame model
        # with as many elements against the FEM (measured 3.7e-8 for mode 1 of a
        # 100 km tether with 16 elements, where the a-priori constant gives 5e-9), or
        # the a-priori model if larger
        spatial = err.frame_eigen_error(n_mode, run_.elements, tether, mean_tension)
        if coarse is not None:
            same = np.asarray(
                coarse.out_of_plane if plane == "out_of_plane" else coarse.in_plane_coriolis
            )[plan.rigid[plane] :][: reported.size]
            spatial = np.maximum(spatial, np.abs(same / reported - 1.0))
        for k, (value, ref) in enumerate(zip(fitted, reported, strict=True)):
            parts = {
                "fit": float(bias[k]),
                "step": float(step[k]),
                "spatial": float(spatial[k]),
                "nonlinear": NONLINEAR_FACTOR * shift,
                "Newton": newton,
            }
            checks.append(
                err.budget_check(
                    names[k],
                    value,
                    ref,
                    parts,
                    tol,
                    f"h = {h:.4g} s, record {plan.duration:.4g} s, {run_.elements} elements, "
                    f"generalized-alpha rho = {rho:g}",
                )
            )
    return omegas, run_, checks
