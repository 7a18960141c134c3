"""Transients of a fluid line: Exudyn's ALE cable vs the Galerkin model (eq. (26))."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fem_tether import exact, galerkin
from fem_tether.analyses import exudyn_errors as err
from fem_tether.analyses.exudyn.targets import (
    GALERKIN_MODES_PULSATING,
    GALERKIN_MODES_STEADY,
    GROWTH_WINDOW_PERIODS,
    KIRCHHOFF_GAP,
    RMS_MIN_PERIODS,
    RMS_TARGET,
)
from fem_tether.checks import NotVerified, make_check
from fem_tether.exudyn_models import (
    simulate_uniform,
    stretching_shift,
)
from fem_tether.model import Case
from fem_tether.signals import (
    cumulative_rms,
    fit_damped_sine,
    normalised_rms_difference,
    windowed_growth_rate,
)


def _half_elements(elements: int) -> int:
    half = max(2, elements // 2)
    return half + half % 2


#: Highest order Exudyn's element study may claim (cubic ANCF eigenvalues: 6).
MAX_ORDER = 6.0
#: Two-level truncation estimate: error <= 2 |q_N - q_N/2| for order >= 0.58.
TRUNCATION_FACTOR = 2.0


@dataclass(frozen=True)
class _Levels:
    """Histories of one method at two or three resolutions (finest first).

    Two levels: the error of the finer is estimated as TRUNCATION_FACTOR |q_1 - q_2|,
    a bound if the error shrinks by at least 1.5 per doubling (order >= 0.58: the
    Galerkin truncation of the flow terms converges like N^-1 to N^-3 and not
    monotonically; measured on a stiff hose, 8 modes: |q_8 - q_4| = 1.7e-5, true error
    1.1e-5). Three levels: Roache's GCI with the observed order limited to
    [1, MAX_ORDER] (Exudyn's elements).
    """

    histories: tuple
    label: str

    def _estimate(self, d_fine, d_coarse=None):
        if d_coarse is None:
            return TRUNCATION_FACTOR * np.abs(d_fine)
        return err.gci(d_fine, d_coarse, max_order=MAX_ORDER)[0]

    def rms(self, scale: np.ndarray):
        """Estimate of the finest history's running RMS error over ``scale``."""
        x = [h.midspan for h in self.histories]
        d = [cumulative_rms(a - b) / scale for a, b in zip(x[:-1], x[1:], strict=True)]
        return self._estimate(*d)

    def scalar(self, values) -> float:
        """Estimate of the finest value's error [same unit as values]."""
        d = [a - b for a, b in zip(values[:-1], values[1:], strict=True)]
        return float(self._estimate(*d))


def transient_cross_check(case: Case):
    """Exudyn and Galerkin histories of a fluid line, and their agreement checks.

    The error model of every check is built from the methods' own resolution studies:
    the Galerkin truncation from N and N/2 modes (2 |q_N - q_N/2|: order >= 0.58),
    Exudyn's spatial error from N_e, N_e/2 and N_e/4 elements (Roache's GCI with the
    observed order), Exudyn's time-step error from h and 2h, or h/2 where the steps per
    sample do not allow 2h (the trapezoidal rule's order 2, GCI factor 3), plus the
    known model gap (the Galerkin model's Kirchhoff stretching vs Exudyn's full cable)
    and Newton's increments.

    Returns
    -------
    (ExudynTransient, GalerkinTransient, int, list of Check or NotVerified, float or None)
        The last item is the end of the RMS window [s].
    """
    tol = case.tolerances
    fluid = case.fluid
    pulsating = fluid.pulsation_amplitude > 0.0
    # near divergence (rho_F c^2/T >= 0.5) 8 modes are not converged (measured at 0.95
    # c_div: 2.8e-3 off in omega, 32 modes 1.9e-4): as many as for pulsating flow
    near_divergence = fluid.mass_per_length * fluid.velocity**2 >= 0.5 * case.tension.value
    n_gal = max(
        case.transient.modes,
        GALERKIN_MODES_PULSATING if pulsating or near_divergence else GALERKIN_MODES_STEADY,
    )
    gal_modes = (n_gal, max(1, n_gal // 2))
    gal_levels = _Levels(
        tuple(galerkin.simulate_case(case, modes=n) for n in gal_modes),
        f"Galerkin {'/'.join(map(str, gal_modes))} modes",
    )
    gal = gal_levels.histories[0]
    exu = simulate_uniform(case, convention="galerkin")
    h = exu.step_size
    half = _half_elements(exu.elements)
    counts = (exu.elements, half, _half_elements(half))
    exu_levels = _Levels(
        (exu,)
        + tuple(
            simulate_uniform(case, convention="galerkin", elements=n, step_size=h)
            for n in counts[1:]
        ),
        f"Exudyn {'/'.join(map(str, counts))} elements",
    )
    # the step study: twice the step where the steps per sample allow it, else half
    per_sample = int(round(exu.t[-1] / (h * (exu.t.size - 1))))
    coarser = per_sample % 2 == 0
    exu_2h = simulate_uniform(
        case, convention="galerkin", steps_per_sample=per_sample // 2 if coarser else 2 * per_sample
    )
    # error of the run at h: |q_h - q_2h| (Roache's two-level factor 3 over 2^2 - 1), or
    # 2 |q_h - q_h/2| (the same bound on the finer run, plus the difference)
    step_factor = 1.0 if coarser else 2.0
    h_other = exu_2h.step_size
    t = case.tether
    amplitude = abs(case.transient.initial_midspan)
    shift = stretching_shift(t.axial_stiffness, case.tension.value, t.length, amplitude)
    # the Galerkin model's cubic term is Kirchhoff's (quasi-static stretching, Green
    # strain): Exudyn's full cable differs by the axial inertia (T/EA of the stretching
    # shift) and the higher strain terms ((pi a/L)^2 of it); the Duffing response to the
    # cubic term itself, to every order, is in both
    model_gap = shift * (
        KIRCHHOFF_GAP * case.tension.value / t.axial_stiffness
        + (math.pi * amplitude / t.length) ** 2
    )
    newton = exu.newton_tolerance / amplitude  # Newton's increments, relative
    floor = model_gap + newton + 1e-9
    studies = (
        f"GCI of {gal_levels.label}, of {exu_levels.label} and of Exudyn's step "
        f"{h:.3g} vs {h_other:.3g} s"
    )
    checks: list = []

    # RMS over the window where the error model (growing with time) stays small
    scale = cumulative_rms(gal.midspan)
    with np.errstate(invalid="ignore", divide="ignore"):
        model_t = (
            gal_levels.rms(scale)
            + exu_levels.rms(scale)
            + step_factor * err.gci_two(cumulative_rms(exu.midspan - exu_2h.midspan) / scale, 2.0)
            + floor
        )
    omega_1 = float(
        exact.fluid_string_omega(
            1,
            t.length,
            case.tension.value,
            t.mass_per_length,
            fluid.mass_per_length,
            fluid.velocity,
        )
    )
    min_window = RMS_MIN_PERIODS * 2.0 * math.pi / omega_1
    # the longest window from t = 0 in which the model stays below the target
    bad = ~(np.isfinite(model_t) & (model_t <= RMS_TARGET))
    last = (int(np.argmax(bad)) if bad.any() else bad.size) - 1
    window = float(gal.t[last]) if last >= 0 and gal.t[last] >= min_window else None
    if window is None:
        checks.append(
            NotVerified(
                "transient.exudyn.midspan.rms_vs_galerkin",
                f"not checkable here: the error model of the RMS difference ({studies}) "
                f"exceeds {RMS_TARGET:g} within the first {RMS_MIN_PERIODS:g} periods of the "
                "first mode",
            )
        )
    else:
        sel = slice(0, last + 1)
        checks.append(
            make_check(
                "transient.exudyn.midspan.rms_vs_galerkin",
                "verification",
                normalised_rms_difference(exu.midspan[sel], gal.midspan[sel]),
                0.0,
                float(model_t[last]),
                tol,
                scale=1.0,
                error_model=f"over 0..{window:.4g} s of {gal.t[-1]:.4g} s (where the model "
                f"stays below {RMS_TARGET:g}): {studies}, as running RMS over RMS(Galerkin), + "
                f"stretching model gap {model_gap:.2g} + Newton {newton:.2g}",
            )
        )

    if pulsating:
        period = 2.0 * math.pi / fluid.pulsation_frequency
        win = GROWTH_WINDOW_PERIODS * period
        record = float(gal.t[-1] - gal.t[0])
        g_ref = windowed_growth_rate(gal.t, gal.midspan, win) if record >= 4 * win else None
        if g_ref is None:
            checks.append(
                NotVerified(
                    "transient.exudyn.growth_rate.vs_galerkin",
                    f"the record ({record:.4g} s) holds fewer than 4 windows of "
                    f"{GROWTH_WINDOW_PERIODS:g} pulsation periods ({win:.4g} s): no growth rate",
                )
            )
        elif abs(g_ref) * record > math.log(1.1):
            g_gal = [windowed_growth_rate(x.t, x.midspan, win) for x in gal_levels.histories]
            g_exu = [windowed_growth_rate(x.t, x.midspan, win) for x in exu_levels.histories]
            g_2h = windowed_growth_rate(exu_2h.t, exu_2h.midspan, win)
            parts = {
                "Galerkin": gal_levels.scalar(g_gal) / abs(g_ref),
                "Exudyn elements": exu_levels.scalar(g_exu) / abs(g_ref),
                "Exudyn step": step_factor * float(err.gci_two(g_exu[0] - g_2h, 2.0)) / abs(g_ref),
                "model gap + Newton": floor,
            }
            checks.append(
                make_check(
                    "transient.exudyn.growth_rate.vs_galerkin",
                    "verification",
                    g_exu[0],
                    g_ref,
                    sum(parts.values()),
                    tol,
                    error_model=f"{err.describe(parts)} ({studies}; the windowed fit's own bias "
                    "is common to both histories)",
                )
            )
        else:
            checks.append(
                NotVerified(
                    "transient.exudyn.growth_rate.vs_galerkin",
                    "the Galerkin response grows or decays by less than 10 % over the run: "
                    "its growth rate is not resolved",
                )
            )
    else:
        f_gal = [fit_damped_sine(x.t, x.midspan, omega_1).omega for x in gal_levels.histories]
        f_exu = [fit_damped_sine(x.t, x.midspan, omega_1).omega for x in exu_levels.histories]
        f_2h = fit_damped_sine(exu_2h.t, exu_2h.midspan, omega_1).omega
        parts = {
            "Galerkin": gal_levels.scalar(f_gal) / f_gal[0],
            "Exudyn elements": exu_levels.scalar(f_exu) / f_gal[0],
            "Exudyn step": step_factor * float(err.gci_two(f_exu[0] - f_2h, 2.0)) / f_gal[0],
            "model gap + Newton": floor,
        }
        checks.append(
            make_check(
                "transient.exudyn.omega.vs_galerkin",
                "verification",
                f_exu[0],
                f_gal[0],
                sum(parts.values()),
                tol,
                error_model=f"{err.describe(parts)} ({studies}; the fit's own bias is common to "
                "both histories)",
            )
        )
    return exu, gal, n_gal, checks, window
