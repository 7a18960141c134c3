"""The ``transient`` analysis: time history of the corrected Galerkin model (eq. (27)).

results.json fragment: ``transient.galerkin`` with the contract keys ``t`` [s],
``midspan`` [m] (v at x = l/2), ``midspan_out`` [m] (w at x = l/2), plus ``omega1``
(eq. (30) at c_0, the paper's time scale of eq. (29)) [rad/s], ``omega1_rest`` [rad/s],
``steady_omega`` [rad/s] (the N undamped frequencies of the model's linear part at the
steady speed c_0), ``method``, ``modes``, ``steps`` (accepted steps), ``growth_rate``
[1/s] with its ``growth_window`` [s] (log-envelope fit where growth is exponential, before
the stretching term saturates it), ``omega1_history`` [rad/s] (steady flow: the frequency
of the history's mode-1 coordinate) with ``amplitude_shift`` [-] (the expected stretching
shift of the backbone curve), ``min_local_tension`` and ``min_effective_tension`` [N] (the
c_dot term changes the local tension by rho_F c_dot (x - l/2)), ``divergence_speed`` and
``max_speed`` [m/s], and ``notes`` (warnings, e.g. a locally negative tension).

Checks (error models in each check's ``error_model``):

- ``transient.galerkin.steady_omega_<k>.vs_exact`` (verification, every flow case, modes
  k <= max(1, N // 4)): the model's steady-flow frequencies at c_0 against the exact
  gyroscopic string; tolerance the a-priori truncation bound of the sine basis
  (``galerkin.frequency_truncation_bound``: 16 k^2 gamma^2 / (3 pi^2 N^3) times a measured
  safety factor) plus round-off. Not the model's own error: a model without its
  gyroscopic term fails it.
- ``transient.galerkin.omega_1.one_mode_vs_eq30`` (verification): the one-mode model's
  frequency against the closed form of eq. (30) (its exact solution), round-off tolerance.
- ``transient.galerkin.omega_1.vs_exact`` (verification, steady flow): the frequency of the
  history (phase of the mode-1 coordinate) against the exact damped string times the
  backbone ratio of the release amplitude (``galerkin.backbone_frequency_ratio``);
  tolerance truncation bound + backbone model error + estimator + integrator. When that
  tolerance is above the verification ceiling (strongly nonlinear release), the check
  is refused and ``transient.galerkin.omega_1.vs_backbone`` (comparison) takes its place.
- ``transient.galerkin.omega_1.vs_model`` (consistency, steady flow): the same frequency
  against the model's own linear eigenvalue times the backbone ratio (no truncation term).
- ``transient.galerkin.energy.drift`` (consistency, steady flow without damping): the
  energy-like invariant H (``GalerkinModel.energy``); tolerance from the integrator's
  error model (accepted steps x 2 (rtol + atol / state scale) for the adaptive methods,
  steps x ((omega_N h)^6 / 72 + 10 eps) for rk4).
- ``transient.galerkin.omega_1.vs_pinned_beam`` (comparison, EI > 0): the model (no EI)
  against the frequency with EI, the expected size being the left-out bending effect.

A release from zero in both planes (nothing moves) and the pulsating-flow history (no
independent reference) are recorded as not verified, with the reason.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from fem_tether import exact
from fem_tether.analysis import AnalysisOutput
from fem_tether.checks import Check, NotVerified, make_check
from fem_tether.errors import SolveError
from fem_tether.galerkin import (
    FlowParameters,
    GalerkinModel,
    GalerkinTransient,
    backbone_frequency_ratio,
    backbone_shift_error,
    bending_frequency_shift,
    check_divergence,
    frequency_truncation_bound,
    linear_steady_matrix,
    modal_phase_frequency,
    simulate_case,
    steady_flow_omega,
    string_eigenvalue,
)
from fem_tether.model import Case
from fem_tether.signals import GrowthFit, fit_growth_rate, least_squares_slope_of_integral

EPS = float(np.finfo(float).eps)


@dataclass(frozen=True)
class TransientData:
    """Rich output of the transient analysis (for figures and the report).

    Parameters
    ----------
    history : GalerkinTransient
    growth : GrowthFit or None
        None when the history has too few envelope peaks (a note says why).
    params : FlowParameters
    """

    history: GalerkinTransient
    growth: GrowthFit | None
    params: FlowParameters


def is_steady(params: FlowParameters) -> bool:
    """No pulsation: mu = 0 or lambda = 0."""
    return params.pulsation_amplitude == 0.0 or params.pulsation_frequency == 0.0


def release_amplitude(case: Case) -> float:
    """sqrt(a^2 + b^2) [m] of the release from rest (both planes: the motion is planar)."""
    tr = case.transient
    return math.hypot(tr.initial_midspan, tr.initial_midspan_out)


def _exact_flow_omega(params: FlowParameters, k: int) -> float:
    """omega_k [rad/s] of the exact pinned string with steady flow, gyroscopic term
    included (:func:`fem_tether.exact.fluid_string_omega`), on the Galerkin model's line."""
    return float(params.exact_omega(k))


def _steady_frequency_checks(params: FlowParameters, omega: np.ndarray, tol) -> list:
    """The model's steady-flow frequencies against the exact string (a-priori bound)."""
    n = omega.size
    items: list = []
    if n == 1:
        items.append(
            NotVerified(
                "transient.galerkin.steady_omega",
                "one mode per plane: the Galerkin frequency is eq. (30) itself (the gyroscopic "
                "coupling needs N >= 2), checked as transient.galerkin.omega_1.one_mode_vs_eq30; "
                "no truncation bound against the exact string",
            )
        )
        return items
    k_max = max(1, n // 4)
    gamma = params.gyroscopic_parameter
    for k in range(1, k_max + 1):
        reference = _exact_flow_omega(params, k)
        bound = frequency_truncation_bound(params, n, k)
        roundoff = 100.0 * EPS * (omega[-1] / omega[k - 1]) ** 2
        items.append(
            make_check(
                f"transient.galerkin.steady_omega_{k}.vs_exact",
                "verification",
                float(omega[k - 1]),
                reference,
                bound + roundoff,
                tol,
                error_model=(
                    f"a-priori truncation bound of the sine basis against the exact "
                    f"gyroscopic string, S 16 k^2 gamma^2 / (3 pi^2 N^3) = {bound:.3g} "
                    f"(gamma = {gamma:.4g}, N = {n}, measured safety S; "
                    "tests/galerkin_truncation_constant.py) + round-off of the 2N "
                    f"eigenproblem 100 eps (omega_N / omega_k)^2 = {roundoff:.2g}"
                ),
            )
        )
    if n > k_max:
        items.append(
            NotVerified(
                f"transient.galerkin.steady_omega_{k_max + 1}-{n}",
                f"the a-priori truncation bound is measured for modes k <= max(1, N // 4) = "
                f"{k_max} only (the asymptotic regime needs N >> k)",
            )
        )
    return items


def _one_mode_check(params: FlowParameters, tol) -> Check | NotVerified:
    """N = 1: the model's frequency is the closed form of eq. (30)."""
    value = float(steady_flow_omega(params, 1)[0])
    reference = float(
        exact.fluid_string_omega_no_gyro(
            1,
            params.length,
            params.tension,
            params.tether_mass_per_length,
            params.fluid_mass_per_length,
            params.velocity,
        )
    )
    conditioning = params.tension / params.effective_tension
    return make_check(
        "transient.galerkin.omega_1.one_mode_vs_eq30",
        "verification",
        value,
        reference,
        100.0 * EPS * conditioning,
        tol,
        error_model=(
            "round-off: 100 eps times the cancellation T / (T - rho_F c_0^2) = "
            f"{conditioning:.3g} (2 x 2 eigenproblem against the closed form)"
        ),
    )


def _integrator_phase_error(
    case: Case, tr: GalerkinTransient, omega: float, amplitude: float
) -> tuple[float, str]:
    """Relative frequency error of the integration over the record, and its statement."""
    span = omega * (tr.t[-1] - tr.t[0])
    if tr.method == "rk4":
        h = (tr.t[-1] - tr.t[0]) / tr.steps
        per_step = (omega * h) ** 5 / 120.0 + 10.0 * EPS
        return tr.steps * per_step / span, (
            f"RK4 phase error steps (omega_1 h)^5 / 120 + 10 eps per step over {span:.3g} rad"
        )
    rtol, atol = case.transient.rtol, case.transient.atol
    scale = omega * amplitude
    per_step = rtol + atol / scale
    return tr.steps * per_step / span, (
        f"{tr.method} phase error <= steps (rtol + atol / (omega_1 A)) over {span:.3g} rad"
    )


def _history_frequency_checks(
    case: Case, params: FlowParameters, tr: GalerkinTransient, tol
) -> tuple[list, dict]:
    """Steady flow: the history's frequency against the exact string and the model."""
    amplitude = release_amplitude(case)
    name = "transient.galerkin.omega_1"
    if amplitude == 0.0:
        return [
            NotVerified(
                name,
                "released from rest at zero deflection in both planes "
                "(initial_midspan = initial_midspan_out = 0): nothing "
                "moves, no frequency to measure",
            )
        ], {}
    model = GalerkinModel.from_params(params, tr.modes)
    try:
        phase = modal_phase_frequency(model, tr.t, tr.coordinates)
    except SolveError as exc:
        return [NotVerified(name, f"the history's frequency could not be measured: {exc}")], {}
    try:
        exact_s = string_eigenvalue(params, 1)
    except ValueError as exc:
        return [NotVerified(name, f"no exact oscillation frequency: {exc}")], {}
    # the amplitude decays at Re s: the backbone shift follows it over the record
    amplitudes = amplitude * np.exp(exact_s.real * (tr.t - tr.t[0]))
    ratios = np.array([backbone_frequency_ratio(params, a) for a in amplitudes])
    weighted = least_squares_slope_of_integral(tr.t, ratios)  # LSQ-weighted mean ratio
    shift = weighted - 1.0
    shift_max = float(ratios.max() - 1.0)
    span = phase.eigenvalue.imag * (tr.t[-1] - tr.t[0])
    model_err = backbone_shift_error(params, shift_max) * shift_max
    wobble = 3.0 * shift_max / span  # LSQ slope of a bounded phase error e: <= 3 e / T
    integ, integ_text = _integrator_phase_error(case, tr, phase.eigenvalue.imag, amplitude)
    common = (
        f"backbone model {model_err:.2g} (shift {shift:.3g} from the Duffing backbone "
        f"with the gyroscopic shape factor, measured error "
        f"{backbone_shift_error(params, shift_max):.2g} of the shift) + estimator "
        f"{wobble:.2g} (LSQ phase slope 3 e / span, phase wobble e <= shift, measured "
        f"<= 0.69 shift, over {span:.3g} rad) + "
        f"integration {integ:.2g} ({integ_text})"
    )
    items: list = []
    reference = exact_s.imag * weighted
    if tr.modes >= 2:
        bound = frequency_truncation_bound(params, tr.modes, 1)
        tolerance = bound + model_err + wobble + integ
        error_model = f"truncation bound {bound:.3g} + " + common
        check = make_check(
            f"{name}.vs_exact",
            "verification",
            phase.omega,
            reference,
            tolerance,
            tol,
            error_model=error_model,
        )
        items.append(check)
        if isinstance(check, NotVerified):
            items.append(
                make_check(
                    f"{name}.vs_backbone",
                    "comparison",
                    phase.omega,
                    reference,
                    tolerance,
                    tol,
                    error_model=error_model,
                )
            )
    else:
        items.append(
            NotVerified(
                f"{name}.vs_exact",
                "one mode per plane: no truncation bound against the exact "
                "string (the one-mode model is eq. (30))",
            )
        )
    items.append(
        make_check(
            f"{name}.vs_model",
            "consistency",
            phase.omega,
            phase.eigenvalue.imag * weighted,
            model_err + wobble + integ,
            tol,
            error_model="the model's own linear eigenvalue x backbone: " + common,
        )
    )
    return items, {"omega1_history": phase.omega, "amplitude_shift": shift}


def _energy_check(case: Case, params: FlowParameters, tr: GalerkinTransient, tol):
    """Steady flow without damping: the energy-like invariant (consistency)."""
    name = "transient.galerkin.energy.drift"
    model = GalerkinModel.from_params(params, tr.modes)
    h = model.energy(tr.coordinates)
    if not h[0] > 0.0:
        return NotVerified(
            name,
            "released from rest at zero deflection in both planes: the "
            "invariant is 0 by construction, its drift says nothing",
        )
    drift = float(np.max(np.abs(h - h[0])) / h[0])
    if tr.method == "rk4":
        hstep = (tr.t[-1] - tr.t[0]) / tr.steps
        omega_n = float(np.max(np.abs(np.linalg.eigvals(linear_steady_matrix(model)))))
        per_step = (omega_n * hstep) ** 6 / 72.0 + 10.0 * EPS
        tolerance = tr.steps * per_step
        text = (
            f"RK4: {tr.steps} steps x ((omega_N h)^6 / 72 + 10 eps) (energy error of "
            f"RK4 on the fastest mode, omega_N = {omega_n:.4g} rad/s the spectral radius "
            "of the linear model, plus round-off)"
        )
    else:
        rtol, atol = case.transient.rtol, case.transient.atol
        omega1 = string_eigenvalue(params, 1).imag  # the state's velocity scale
        scale = omega1 * release_amplitude(case)
        tolerance = 2.0 * tr.steps * (rtol + atol / scale)
        text = (
            f"{tr.method}: {tr.steps} accepted steps x 2 (rtol + atol / (omega_1 A)) "
            "(local error per step within the error control, energy quadratic in the "
            "state, accumulated linearly)"
        )
    return make_check(name, "consistency", drift, 0.0, tolerance, tol, scale=1.0, error_model=text)


def _bending(case: Case, params: FlowParameters, omega: np.ndarray, tol) -> tuple[list, list]:
    """EI > 0: what the Galerkin model leaves out (note) and its size (comparison)."""
    ei = case.tether.bending_stiffness
    if not ei > 0.0:
        return [], []
    omega = np.zeros(0) if omega is None else omega
    shift = bending_frequency_shift(params, ei)
    beam = float(
        exact.pinned_beam_string_omega(1, params.length, params.tension, params.mass_per_length, ei)
    )
    string = float(
        exact.taut_string_omega(1, params.length, params.tension, params.mass_per_length)
    )
    note = (
        f"the Galerkin model of eq. (27) leaves out the bending stiffness EI = {ei:g} N m^2 "
        f"(a string): omega_1 is {100 * shift:.3g} % low at c_0 = {params.velocity:g} m/s "
        f"({100 * (beam / string - 1):.3g} % at rest, the exact pinned beam with tension); "
        "the transient and stability results are those of the string"
    )
    items: list = []
    if omega.size >= 2:
        exact1 = _exact_flow_omega(params, 1)
        bound = frequency_truncation_bound(params, omega.size, 1)
        g2 = params.gyroscopic_parameter**2
        layer = (
            shift
            * 8.0
            * g2
            * math.sqrt(ei / params.effective_tension)
            / (params.length * ((1.0 + g2) ** 2 + 4.0 * g2))
        )
        items.append(
            make_check(
                "transient.galerkin.omega_1.vs_pinned_beam",
                "comparison",
                float(omega[0]),
                exact1 * (1.0 + shift),
                shift + shift**2 + 3.0 * layer + bound,
                tol,
                error_model=(
                    f"expected size: the left-out bending effect {shift:.3g} (first "
                    "order in EI on the exact gyroscopic mode; at c_0 = 0 the pinned "
                    f"beam with tension) + its second order {shift**2:.2g} + 3 x the "
                    f"end boundary layer {layer:.2g} + truncation {bound:.2g}"
                ),
            )
        )
    return [note], items


def _checks(
    case: Case, params: FlowParameters, tr: GalerkinTransient, omega: np.ndarray | None
) -> tuple[list, dict]:
    tol = case.tolerances
    extra: dict = {}
    if omega is None:
        items: list = [
            NotVerified(
                "transient.galerkin.steady_omega",
                "the steady-flow eigenproblem of the model failed (see notes)",
            )
        ]
    else:
        items = _steady_frequency_checks(params, omega, tol)
        items.append(_one_mode_check(params, tol))
    if is_steady(params):
        freq, extra = _history_frequency_checks(case, params, tr, tol)
        items += freq
        if params.damping_ratio == 0.0:
            items.append(_energy_check(case, params, tr, tol))
        else:
            items.append(
                NotVerified(
                    "transient.galerkin.energy.drift",
                    "damped: the energy-like invariant is not conserved",
                )
            )
    else:
        items.append(
            NotVerified(
                "transient.galerkin.midspan",
                "pulsating flow: no independent reference for the history; its growth rate is "
                "compared with the Floquet exponent (stability analysis) when that runs",
            )
        )
    return items, extra


def run(case: Case, previous: Mapping[str, AnalysisOutput]) -> AnalysisOutput:
    """Integrate the Galerkin model of the case (uniform tension + fluid + [transient])."""
    t0 = time.perf_counter()
    params = FlowParameters.from_case(case)
    check_divergence(params)
    tr = simulate_case(case)
    analysis_notes: list[str] = []
    try:
        omega = steady_flow_omega(params, tr.modes)
    except SolveError as exc:  # the history is kept; its frequency checks are refused
        omega = None
        analysis_notes.append(f"steady-flow frequencies not computed: {exc}")
    try:
        growth = fit_growth_rate(tr.t, tr.midspan)
    except SolveError as exc:
        growth = None
        analysis_notes.append(f"growth rate not computed (diagnostic): {exc}")
    elapsed = time.perf_counter() - t0
    local = params.min_local_tension()
    notes = []
    if local.tension <= 0.0:
        notes.append(
            f"warning: the c_dot term makes the local tension T + rho_F c_dot (x - l/2) "
            f"negative (min {local.tension:.4g} N at an end): the tether goes slack there "
            "and the model (taut line) does not apply"
        )
    if local.effective <= 0.0:
        notes.append(
            f"warning: the local effective tension T - rho_F c^2 - rho_F c_dot (l/2 - x) "
            f"becomes negative (min {local.effective:.4g} N): locally divergent"
        )
    items, extra = _checks(case, params, tr, omega)
    bending_notes, bending_items = _bending(case, params, omega, case.tolerances)
    analysis_notes += bending_notes
    items += bending_items
    galerkin = {
        "t": tr.t,
        "midspan": tr.midspan,
        "midspan_out": tr.midspan_out,
        "omega1": tr.omega1,
        "omega1_rest": tr.omega1_rest,
        **({} if omega is None else {"steady_omega": omega}),
        "method": tr.method,
        "modes": tr.modes,
        "steps": tr.steps,
        "min_local_tension": local.tension,
        "min_effective_tension": local.effective,
        "divergence_speed": params.divergence_speed,
        "max_speed": params.max_speed,
        **extra,
    }
    if notes:  # left out when there is nothing to say (no placeholders in results.json)
        galerkin["notes"] = notes
    if growth is not None:
        galerkin["growth_rate"] = growth.rate
        galerkin["growth_window"] = list(growth.window)
        galerkin["growth_fit_residual"] = growth.residual
        items.append(
            NotVerified(
                "transient.galerkin.growth_rate",
                "a diagnostic fit of the envelope; compared (not verified) with the Floquet "
                "exponent by the stability analysis of a pulsating flow",
            )
        )
    return AnalysisOutput(
        name="transient",
        results={"transient": {"galerkin": galerkin}},
        checks=tuple(items),
        timing=elapsed,
        data=TransientData(tr, growth, params),
        notes=tuple(analysis_notes),
    )
