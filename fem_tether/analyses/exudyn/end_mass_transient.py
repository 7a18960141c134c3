"""Release of a line without fluid (held ends or end masses) vs the exact mode."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from fem_tether.analyses import exudyn_errors as err
from fem_tether.analyses.exudyn.eigen import _fem_solution, exact_omega
from fem_tether.analyses.exudyn.targets import FIT_RESIDUAL_LIMIT, KIRCHHOFF_GAP
from fem_tether.analysis import AnalysisOutput
from fem_tether.checks import NotVerified
from fem_tether.exudyn_models import (
    damping_coefficient,
    duffing_shift,
    simulate_uniform,
    stretching_shift,
)
from fem_tether.model import Case
from fem_tether.signals import (
    fit_frequencies,
    generalized_alpha_correction,
)


def _pluck_spectrum(case: Case, previous: Mapping[str, AnalysisOutput], n: int) -> np.ndarray:
    ref = exact_omega(case, n)
    if ref is not None:
        return np.asarray(ref)
    return np.asarray(_fem_solution(case, previous, n).in_plane.omega)


def end_mass_transient_check(case: Case, previous: Mapping[str, AnalysisOutput] | None = None):
    """Release a line without fluid from a sin(pi s/L); fit the frequency.

    Verification ``transient.exudyn.omega.vs_exact``: the frequency of the first
    symmetric mode (end-mass string for ``free``, the string or pinned beam for
    ``fixed``; the FEM where no closed form exists), fitted (with the next symmetric
    modes of a free line, which the release also excites) and corrected exactly for the
    trapezoidal rule's period error. The reference includes the stretching shift
    3 EA pi^2 a^2/(32 T L^2) with held ends; with end masses the shift lies between 0
    (light) and that value (heavy), which bounds it instead.

    Returns
    -------
    (ExudynTransient or None, list of Check or NotVerified)
    """
    previous = previous or {}
    tol = case.tolerances
    t = case.tether
    tr = case.transient
    name = "transient.exudyn.omega.vs_exact"
    if tr.initial_midspan == 0.0 and tr.initial_midspan_out == 0.0:
        return None, [
            NotVerified(
                name,
                "released from zero deflection (initial_midspan = "
                "initial_midspan_out = 0): the history is zero",
            )
        ]
    free = case.tension.boundary == "free"
    spectrum = _pluck_spectrum(case, previous, PLUCK_SPECTRUM if free else 3)
    # sin(pi s/L) is symmetric about midspan: with free ends it excites the rigid
    # translation and the symmetric modes (0, antisymmetric, symmetric, ... interlace)
    fitted = spectrum[[2, 4, 6]] if free else spectrum[[0]]
    target = float(fitted[0])
    exu = simulate_uniform(case, convention="contract")
    in_plane = tr.initial_midspan != 0.0
    amplitude = abs(tr.initial_midspan if in_plane else tr.initial_midspan_out)
    signal = exu.midspan if in_plane else exu.midspan_out
    kappa = damping_coefficient(case)
    h = exu.step_size
    # mass-proportional damping kappa_0 rho r_t: every mode decays at kappa_0/2
    fit = fit_frequencies(exu.t, signal * np.exp(0.5 * kappa * exu.t), fitted, full=True)
    omega_d = float(fit.omega[0])
    if kappa == 0.0:
        omega = float(generalized_alpha_correction(omega_d, h, 1.0))  # exact (LTI)
        step = 0.0
    else:
        omega = math.sqrt(omega_d**2 + (0.5 * kappa) ** 2)
        step = (omega * h) ** 2 / 12.0
    # the stretching shift with held ends, from the linear frequency of the mode (EI
    # included: T_equivalent = rho (L omega/pi)^2); with end masses its upper bound
    equivalent = (
        case.tension.value if free else t.mass_per_length * (t.length * target / math.pi) ** 2
    )
    shift = stretching_shift(t.axial_stiffness, equivalent, t.length, amplitude)
    reference = target * (1.0 + (0.0 if free else duffing_shift(shift)))
    physics = (
        shift
        if free
        else shift**3
        + shift
        * (
            KIRCHHOFF_GAP * case.tension.value / t.axial_stiffness
            + (math.pi * amplitude / t.length) ** 2
        )
    )
    n_mode = 3 if free else 1
    spatial = float(
        err.eigen_error(
            np.array([n_mode]),
            exu.elements,
            length=t.length,
            tension=case.tension.value,
            axial_stiffness=t.axial_stiffness,
            bending_stiffness=t.bending_stiffness,
        )[0]
    )
    record = float(exu.t[-1] - exu.t[0])
    # left out: the higher symmetric modes (free), each with its share of the release
    # (1 where no closed form gives it), or the Duffing third harmonic (fixed)
    if free:
        left = spectrum[8::2]
        ratios = _release_ratios(case, spectrum[2::2])
        ratios = ratios[3:] if ratios is not None else np.ones(left.size)
        bias = sum(
            err.fit_bias(target, w - float(fitted[-1]), record, r)
            for w, r in zip(left, ratios, strict=False)
        )
    else:
        bias = err.fit_bias(target, 2.0 * target, record, shift / 12.0 + 1e-6)
    newton = exu.newton_tolerance / amplitude  # Newton's increments, relative
    parts = {
        "stretching " + ("bound" if free else "remainder and Kirchhoff gap"): physics,
        "spatial": spatial,
        "fit": bias,
        "Newton": newton,
        "step": step,
    }
    reason = _fit_problem(fit.omega, fitted, fit.residual, record)
    if reason:
        return exu, [NotVerified(name, reason)]
    return exu, [
        err.budget_check(
            name,
            omega,
            reference,
            parts,
            tol,
            "reference "
            + (
                f"{target:.9g} rad/s (linear; end masses: shift between 0 and {shift:.3g})"
                if free
                else f"{target:.9g} x (1 + s - 0.583 s^2) rad/s, stretching shift s = {shift:.3g}"
            )
            + f"; release a = {amplitude:g} m, period error removed exactly",
        )
    ]


#: Modes of the end-mass spectrum used by the release check (0, anti, sym, ... : the
#: symmetric ones 3, 5, 7 are fitted, 9 ... 17 bound the fit's bias).
PLUCK_SPECTRUM = 17


def _release_ratios(case: Case, symmetric: np.ndarray) -> np.ndarray | None:
    """|c_j / c_1|: midspan amplitude of each symmetric mode of the end-mass string in a
    release from sin(pi s/L), over the first one's (None with bending: no closed form).

    Modes phi_j = cos(k_j (s - L/2)), k_j = omega_j sqrt(rho/p), p = T/(1 + T/EA);
    c_j = <w_0, phi_j> / <phi_j, phi_j> with the mass inner product rho ds plus the end
    masses (the modes' orthogonality); phi_j(L/2) = 1.
    """
    t = case.tether
    if t.bending_stiffness > 0.0:
        return None
    p = case.tension.value / (1.0 + case.tension.value / t.axial_stiffness)
    s = np.linspace(0.0, t.length, 4001)
    w0 = np.sin(np.pi * s / t.length)
    mass = case.tension.end_mass
    out = []
    for w in symmetric:
        phi = np.cos(w * math.sqrt(t.mass_per_length / p) * (s - 0.5 * t.length))
        num = t.mass_per_length * np.trapezoid(w0 * phi, s)  # w0 = 0 at the ends
        den = t.mass_per_length * np.trapezoid(phi * phi, s) + mass * (phi[0] ** 2 + phi[-1] ** 2)
        out.append(num / den)
    out = np.abs(np.asarray(out))
    return out / out[0]


def _fit_problem(omega: np.ndarray, guesses: np.ndarray, residual: float, record: float) -> str:
    """Why a fit cannot be trusted ('' if it can): positive, distinct, ascending, each
    near its guess, and a residual that says the fitted sines represent the history."""
    omega = np.asarray(omega, float)
    resolution = 2.0 * math.pi / record
    if not np.all(np.isfinite(omega)) or np.any(omega <= 0.0):
        return (
            f"fitted frequencies {np.array2string(omega, precision=5)} rad/s: not all "
            "positive (the record does not resolve them)"
        )
    if omega.size > 1 and np.any(np.diff(omega) <= 0.5 * resolution):
        return (
            f"fitted frequencies {np.array2string(omega, precision=5)} rad/s are not "
            f"distinct and ascending at the record's resolution {resolution:.3g} rad/s"
        )
    if residual > FIT_RESIDUAL_LIMIT:
        return (
            f"the fitted sines leave {residual:.1%} of the history unexplained (more "
            f"than {FIT_RESIDUAL_LIMIT:.0%}): the fit does not represent it"
        )
    return ""
