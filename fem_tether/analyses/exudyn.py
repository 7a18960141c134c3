"""The ``exudyn`` analysis: the independent multibody cross-checks (opt-in).

results.json fragment (contract): ``modal.in_plane.exudyn.omega``,
``modal.out_of_plane.exudyn.omega`` (not for a fluid line: the ALE cable is in plane
only), ``transient.exudyn`` (t, midspan) for a line with a ``[transient]`` table.

Every tolerance comes from an error model (:mod:`fem_tether.analyses.exudyn_errors`,
stated in each check's ``error_model``), never from the difference it judges:

- ``modal.<plane>.exudyn.omega_<n>.vs_exact`` (verification): Exudyn's linearised
  system at the equilibrium against the stretched taut string, the end-mass string,
  the tensioned pinned beam or the gyroscopic string with flow; tolerance per mode from
  the cubic ANCF discretisation (order 6 in the elements, 4 with bending) and the
  round-off of EA/T. Without a closed form (free ends with EI, a fluid line with free
  ends) the FEM is the reference (``vs_fem``, verification); with one, ``vs_fem`` is a
  consistency check of the two discretisations.
- Fluid line, ``transient.exudyn.*`` (verification) against the Galerkin model (the
  paper's model, on its own line: no stretch, T_EFF at length L): the error model is the
  Galerkin truncation measured between N/2 and N modes plus Exudyn's discretisation
  measured between (N_e/2 elements, 2h) and (N_e, h), each a bound of the error at the
  finer resolution when the method converges at least linearly.
  ``omega.vs_galerkin`` (steady flow: damped-sine fit of both histories),
  ``growth_rate.vs_galerkin`` (pulsating flow that grows or decays by > 10 %), and
  ``midspan.rms_vs_galerkin`` over the window where that error model stays below
  1 % (a phase error grows with time; results.json ``transient.exudyn.rms_window``).
- Line without fluid, ``transient.exudyn.omega.vs_exact`` (verification): a release from
  a sin(pi s/L), the fitted frequency (the integrator's period error removed exactly)
  against the exact mode, amplitude-corrected for the stretching shift
  3 EA pi^2 a^2/(32 T L^2) with held ends, bounded by it with end masses.
- Rotating cases: (1) the rotating-frame model (Exudyn cables, the linear centrifugal
  and Coriolis forces added as a consistent ``ObjectGenericODE2``):
  ``modal.<plane>.exudyn.omega_<n>.vs_fem`` and
  ``modal.in_plane.exudyn_coriolis.omega_<n>.vs_fem_coriolis`` (verification), the
  Coriolis-coupled modes classified by kinetic energy so that the tip mass's axial
  bounce is not compared with a transverse mode; the axial modes are listed apart
  (``modal.in_plane.exudyn.axial_omega``, ``exudyn_coriolis.axial_omega``) and the
  uncoupled ones verified against kL tan(kL) = rho L/M_E
  (``modal.in_plane.exudyn.axial_omega_<j>.vs_exact``). (2) A transient in the inertial
  frame with Exudyn's own inertia forces; step and record follow from the case's
  frequencies (:func:`rotating_schedule`), the fitted frequencies are validated
  (positive, distinct, ascending, a fit that represents the history) or recorded as not
  verified: ``modal.out_of_plane.exudyn_transient.omega_<n>.vs_fem`` and
  ``modal.in_plane.exudyn_transient.omega_<n>.vs_fem_coriolis``.
- Gravity-gradient cases: the orbit-frame model, whose body-force terms are project code
  (their expansion about the equilibrium): the same names as (1), kind consistency.
- A case with a ``[forced]`` table: ``forced.in_plane.direct.vs_exudyn`` (verification),
  the cable driven by the point force or the support's motion to steady state against
  the FEM's direct harmonic solve (:mod:`fem_tether.analyses.exudyn_forced`; results.json
  ``forced.in_plane.exudyn``); not verified, with the reason, where the driven cable does
  not apply (body-force tension, free ends, sections, point masses, fluid).
- Sections, tapers, point masses (per-element cables, point masses as mass points on
  doubled nodes where a string may kink, the tapers' correction mass): the eigenvalue
  checks above (uniform tension: against the exact sectioned string, or the FEM where it
  has no closed form), on a uniform tension the release
  ``modal.in_plane.exudyn_transient.omega_<n>.vs_exact`` (:func:`sectioned_release_check`),
  and on a rotating tether the inertial-frame transient as for a uniform one.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from fem_tether import exact, galerkin, loads
from fem_tether.analyses import exudyn_errors as err
from fem_tether.analysis import AnalysisOutput
from fem_tether.checks import NotVerified, make_check
from fem_tether.errors import SolveError
from fem_tether.exudyn_models import (
    ExudynModes,
    ExudynTransient,
    damping_coefficient,
    duffing_shift,
    linearized_modes,
    simulate_uniform,
    stretching_shift,
)
from fem_tether.model import Case
from fem_tether.profile import max_bending_stiffness
from fem_tether.signals import (
    cumulative_rms,
    fit_damped_sine,
    fit_frequencies,
    generalized_alpha_correction,
    generalized_alpha_frequency,
    normalised_rms_difference,
    windowed_growth_rate,
)

#: The FEM's accuracy on its default mesh (its own target), in a consistency check.
FEM_ACCURACY = 1e-8
#: The frame models' refinement study (2N elements) runs up to this many elements: its
#: dense coupled eigenproblem costs ~3 s at 80 elements, ~13 s at 160 (2 cores, loaded)
FRAME_REFINEMENT_MAX = 96
#: Kirchhoff's stretching term (and the Duffing reference) against Exudyn's full cable:
#: the shift differs by O(T/EA) of itself, this many times (measured 1.7 on a Dyneema
#: rope, EA/T = 370, at two amplitudes a factor 10 apart)
KIRCHHOFF_GAP = 3.0
#: Galerkin modes used for the reference history (pulsating flow converges slowly in
#: the number of modes: the rho_F c_t (l/2 - x) term of eq. (26); measured 8 modes
#: -24 %, 16 modes -5 %, 32 modes 0.05 % from the converged growth rate).
GALERKIN_MODES_STEADY = 8
GALERKIN_MODES_PULSATING = 32
#: Pulsation periods per RMS window of the growth-rate fit.
GROWTH_WINDOW_PERIODS = 2.0
#: The RMS comparison is made over the window in which its error model stays below this
#: (the verification ceiling: a 1 % RMS difference is a phase error of 0.01 rad).
RMS_TARGET = 1e-2
#: ... which must hold at least this many periods of the first mode.
RMS_MIN_PERIODS = 2.0
#: Rotating tether: modes reported and fitted per plane, and the schedule's targets.
ROTATING_FIT_MODES = 3
ROTATING_EXTRA = 2
ROTATING_SPECTRAL_RADIUS = 0.9
#: Record: at least this many periods of the lowest fitted mode, and long enough for
#: the fit's bias (a mode left out, of relative amplitude ROTATING_LEFT_OUT_SHARE) to
#: stay below FIT_TARGET. The release is the first three string shapes, so the modes
#: above the five fitted carry a few per cent at most (measured: the fit leaves 0.3 %
#: of the history, bundled case); the tolerance uses the share the fit actually left.
ROTATING_MIN_PERIODS = 20.0
ROTATING_FIT_TARGET = 5e-5
ROTATING_LEFT_OUT_SHARE = 0.03
#: Step: the in-plane period error of the reported modes below STEP_TARGET, and at
#: least this many steps per period of the highest fitted frequency.
ROTATING_STEP_TARGET = 1e-4
ROTATING_STEPS_PER_PERIOD = 40
#: Most steps a rotating transient may take (cost ~1-3 ms per step with 16 elements).
ROTATING_MAX_STEPS = 30_000
#: Geometric nonlinearity of the spinning release over its stretching estimate (the
#: tip mass moving radially as the tether bows out: measured 8x on a 100 km tether).
NONLINEAR_FACTOR = 20.0
#: A fit whose residual exceeds this fraction of the signal does not represent it.
FIT_RESIDUAL_LIMIT = 0.05


@dataclass(frozen=True)
class ExudynCrossCheck:
    """Everything the Exudyn analysis computed (for figures and the report).

    Parameters
    ----------
    modes : dict of str to ExudynModes
        By plane.
    exact_omega : dict of str to ndarray [rad/s]
        The reference of each plane's eigen checks (closed form, or the FEM).
    transient : ExudynTransient or None
    galerkin : galerkin.GalerkinTransient or None
        The reference history (``galerkin_modes`` modes).
    galerkin_modes : int
    rotating : RotatingTransient or None
        The inertial-frame history of a rotating case.
    rotating_omega : dict of str to ndarray or None [rad/s]
        Its fitted frequencies by plane (rigid modes as 0).
    rotating_frame : RotatingFrameModes or None
        Rotating-frame eigenvalues of a rotating case.
    eigen_tolerance : dict of str to ndarray [-]
        Per-mode tolerance of each plane's eigen checks.
    rms_window : float or None [s]
        End of the window of the RMS comparison.
    """

    modes: dict
    exact_omega: dict
    transient: ExudynTransient | None = None
    galerkin: object | None = None
    galerkin_modes: int = 0
    rotating: object | None = None
    rotating_omega: dict | None = None
    rotating_frame: object | None = None
    eigen_tolerance: dict = field(default_factory=dict)
    rms_window: float | None = None


# ---------------------------------------------------------------------------
# Eigenvalues of uniform cases
# ---------------------------------------------------------------------------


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
        flexible = reference[reference > 0.0]
        scale = float(flexible[0]) if flexible.size else None
        for i, (value, ref) in enumerate(zip(modes.omega, reference, strict=True)):
            checks.append(
                make_check(
                    f"modal.{plane}.exudyn.omega_{i + 1}.vs_exact",
                    "verification",
                    value,
                    ref,
                    tolerance[i],
                    tol,
                    error_model=models[i],
                    scale=scale if ref == 0.0 else None,
                )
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
        kind = "verification" if reference is None else "consistency"
        fem_omega = np.asarray(fem.omega)
        flexible = fem_omega[fem_omega > 0.0]
        scale = float(flexible[0]) if flexible.size else None
        for i, (value, ref) in enumerate(zip(modes.omega, fem_omega, strict=False)):
            checks.append(
                make_check(
                    f"modal.{plane}.exudyn.omega_{i + 1}.vs_fem",
                    kind,
                    value,
                    ref,
                    tolerance[i] + FEM_ACCURACY,
                    tol,
                    error_model=models[i] + f" + the FEM's default-mesh accuracy {FEM_ACCURACY:g}",
                    scale=scale if ref == 0.0 else None,
                )
            )
    return checks, tolerance


# ---------------------------------------------------------------------------
# Transients of a fluid line vs the Galerkin model
# ---------------------------------------------------------------------------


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


# ---------------------------------------------------------------------------
# Release of a line without fluid
# ---------------------------------------------------------------------------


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
        make_check(
            name,
            "verification",
            omega,
            reference,
            err.SAFETY * sum(parts.values()),
            tol,
            error_model=f"{err.SAFETY:g} x ({err.describe(parts)}); reference "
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


# ---------------------------------------------------------------------------
# Release of a non-uniform tether (sections, tapers, point masses; uniform tension)
# ---------------------------------------------------------------------------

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
            make_check(
                names[k],
                "verification",
                float(value),
                float(ref),
                err.SAFETY * sum(parts.values()),
                tol,
                error_model=f"{err.SAFETY:g} x ({err.describe(parts)}); spatial: "
                f"{spatial_what}"
                + (f" + the FEM's accuracy {FEM_ACCURACY:g}" if extra else "")
                + f"; release a = {amplitude:.3g} m (3 string shapes), h = "
                f"{run_.step_size:.4g} s (trapezoidal period error removed exactly), record "
                f"{duration:.4g} s, {n_fit} frequencies fitted",
            )
        )
    return omega, run_, checks


# ---------------------------------------------------------------------------
# Rotating tether: the inertial-frame transient
# ---------------------------------------------------------------------------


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
        spatial = err.eigen_error(
            n_mode,
            run_.elements,
            length=tether.length,
            tension=mean_tension,
            axial_stiffness=tether.axial_stiffness,
            bending_stiffness=tether.bending_stiffness,
            constant=err.FRAME_CONSTANT,
        )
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
                make_check(
                    names[k],
                    "verification",
                    value,
                    ref,
                    err.SAFETY * sum(parts.values()),
                    tol,
                    error_model=f"{err.SAFETY:g} x ({err.describe(parts)}); h = {h:.4g} s, "
                    f"record {plan.duration:.4g} s, {run_.elements} elements, generalized-alpha "
                    f"rho = {rho:g}",
                )
            )
    return omegas, run_, checks


# ---------------------------------------------------------------------------
# Rotating and orbiting cases
# ---------------------------------------------------------------------------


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
        return err.SAFETY * err.eigen_error(
            k,
            frame.elements,
            length=tether.length,
            tension=mean_tension,
            axial_stiffness=tether.axial_stiffness,
            bending_stiffness=tether.bending_stiffness,
            constant=err.FRAME_CONSTANT,
            conditioning=kappa,
        )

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
        return AnalysisOutput(
            "exudyn",
            fragment,
            tuple(checks),
            time.perf_counter() - start,
            data,
            not_verified=tuple(not_verified),
        )
    omegas, rot, more = rotating_cross_check(case, frame.coriolis_axial)
    checks += more
    notes = () if rot is not None else ("the inertial-frame transient was " + more[0].reason,)
    for plane, omega in omegas.items():
        fragment["modal"][plane]["exudyn_transient"] = {
            "omega": [float(w) for w in omega],
            "elements": rot.elements,
            "step_size": rot.step_size,
            "duration": float(rot.t[-1]),
            "amplitude": rot.amplitude,
            "spectral_radius": rot.spectral_radius,
        }
    data = ExudynCrossCheck(
        {}, {}, None, None, 0, rotating=rot, rotating_omega=omegas, rotating_frame=frame
    )
    return AnalysisOutput(
        "exudyn",
        fragment,
        tuple(checks),
        time.perf_counter() - start,
        data,
        not_verified=tuple(not_verified),
        notes=notes,
    )


# ---------------------------------------------------------------------------
# Entry point
# ---------------------------------------------------------------------------


def run(case: Case, previous: Mapping[str, AnalysisOutput]) -> AnalysisOutput:
    """Exudyn cross-checks of one case (see the module docstring); a case with a
    ``[forced]`` table also gets the forced response's (:mod:`.exudyn_forced`)."""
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
