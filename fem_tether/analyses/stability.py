"""The ``stability`` analysis: Floquet multipliers of the linearised pulsating flow.

results.json fragment: ``stability`` with the contract keys ``max_floquet_multiplier``
[-] and ``stable`` (no |multiplier| above 1 + 1e-9), plus ``multipliers_abs`` [-],
``floquet_exponent`` [1/s] (ln max|multiplier| / period: the growth rate of the
linearised amplitude), ``period`` [s], ``modes``, ``rk4_steps``, ``divergence_speed``
and ``max_speed`` [m/s], ``omega1`` [rad/s] (exact steady-flow fundamental at c_0),
``frequency_ratio`` (lambda / omega1) and ``chart`` (largest multiplier over an n x n
lambda/omega1 x mu grid at c_0, n = ``stability.chart_points`` of the case, default 40,
with at most ``CHART_MODES`` = 4 modes per plane, for speed; null where c_0 (1 + mu)
reaches divergence; left out with ``chart_points = 0``).

Steady flow (mu = 0 or lambda = 0): the "period" is 2 pi / omega1 (no pulsation), the
multipliers are exp(s 2 pi / omega1) of the eigenvalues s of the steady system.

Checks (error models in each check's ``error_model``):

- ``stability.floquet.max_multiplier.vs_exact`` (verification, steady flow): the largest
  multiplier exp(s T) against the exact string with flow and damping
  (``galerkin.string_eigenvalue``: every mode decays at P m d / (2 D)); tolerance the
  a-priori truncation bound of the decay rate (``galerkin.frequency_truncation_bound``)
  plus round-off. Refused (not verified) when the largest multiplier belongs to another
  mode than mode 1, where no bound is measured.
- ``stability.floquet.max_multiplier.vs_dop853`` (consistency, pulsating flow): the batched
  RK4 monodromy against adaptive DOP853 (rtol 1e-11) on the same model; tolerance the RK4
  error model steps (h rho)^5 / 120 (``stability.rk4_monodromy_error``) times the
  condition number of the largest multiplier, plus the DOP853 tolerance.
- ``stability.floquet.one_mode_mathieu.exponent`` (verification, pulsating flow): the
  one-mode reduction at the case's c_0, at the centre of its principal tongue, against
  the first-order Mathieu growth rate (``stability.mathieu_limit``); tolerance the
  measured second-order terms 0.5 eps^2 + 0.15 eps mu plus the RK4 error.
- ``stability.floquet.exponent.vs_transient`` (comparison, when the transient ran and is
  linear in its fit window: stretching shift x omega_1 <= 0.1 |exponent|, the shift
  being ``galerkin.stretching_frequency_shift`` ~ EA (a/L)^2 / (T - rho_F c^2), not a/L):
  the Floquet exponent against the growth rate fitted to the transient envelope;
  tolerance: the other Floquet modes' share of the midspan at the window start (the
  release projected on the monodromy's eigenvectors; refused when it is 0.5 or more), the
  envelope's wobble (6 x fit residual / window) and the stretching detuning.

The N-mode multipliers of a pulsating flow and the chart have no independent reference:
they are listed as not verified, with the reason. A diagnostic that cannot be computed
(the DOP853 reference, the chart) becomes a note; the case's own result is kept.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, replace

import numpy as np
from scipy.linalg import expm

from fem_tether.analysis import AnalysisOutput
from fem_tether.checks import Check, NotVerified, make_check
from fem_tether.errors import SolveError
from fem_tether.galerkin import (
    FlowParameters,
    GalerkinModel,
    bending_frequency_shift,
    check_divergence,
    frequency_truncation_bound,
    linear_steady_matrix,
    stretching_frequency_shift,
    string_eigenvalue,
)
from fem_tether.model import Case
from fem_tether.stability import (
    MARGINAL,
    FloquetResult,
    StabilityChart,
    floquet_multipliers,
    mathieu_limit,
    multiplier_condition,
    rk4_monodromy_error,
    stability_chart,
)

EPS = float(np.finfo(float).eps)

#: Chart grid: lambda / omega_1 and mu (ends, default points per axis; the case's
#: ``stability.chart_points`` sets the points, 0 none).
CHART_RATIOS = (0.5, 4.5, 40)
CHART_AMPLITUDES = (0.0, 0.8, 40)
#: Modes per plane of the chart (at most; the case's point itself uses all its modes).
CHART_MODES = 4


@dataclass(frozen=True)
class StabilityData:
    """Rich output of the stability analysis.

    Parameters
    ----------
    floquet : FloquetResult
    chart : StabilityChart
    frequency_ratio : float [-]
        The case's lambda / omega_1 (0 for steady flow).
    """

    floquet: FloquetResult
    chart: StabilityChart
    frequency_ratio: float


def chart_to_json(chart: StabilityChart) -> dict:
    """JSON-ready chart; divergent points (inf) become None."""
    grid = [
        [None if not math.isfinite(x) else float(x) for x in row] for row in chart.max_multiplier
    ]
    return {
        "frequency_ratio": chart.frequency_ratio.tolist(),
        "amplitude": chart.amplitude.tolist(),
        "max_multiplier": grid,
        "omega1": chart.omega1,
        "velocity": chart.velocity,
        "modes": chart.modes,
        "damping_ratio": chart.damping_ratio,
    }


def steady_result(model: GalerkinModel, omega1: float) -> FloquetResult:
    """Steady flow (no pulsation): the multipliers over the period 2 pi / omega_1.

    exp(s T) of the eigenvalues s of the steady first-order system, T = 2 pi / omega_1:
    what the analysis reports for a steady case and the sweep's batch executor for a
    steady point (one function: their rows cannot drift).

    Parameters
    ----------
    model : GalerkinModel
    omega1 : float [rad/s]
        First frequency of the exact string with flow (sets the period).

    Returns
    -------
    FloquetResult
        ``monodromy`` = expm(A T), ``steps`` = 0 (no period integration).
    """
    a = linear_steady_matrix(model)
    period = 2.0 * np.pi / omega1
    mult = np.exp(np.linalg.eigvals(a) * period)
    mult = mult[np.argsort(-np.abs(mult), kind="stable")]
    max_abs = float(np.abs(mult[0]))
    return FloquetResult(
        mult,
        max_abs,
        bool(max_abs <= 1.0 + MARGINAL),
        period,
        math.log(max_abs) / period,
        expm(a * period),
        0,
    )


def steady_check(model: GalerkinModel, res: FloquetResult, tol) -> Check | NotVerified:
    """Steady flow: the largest multiplier against the exact damped string with flow.

    Parameters
    ----------
    model : GalerkinModel
    res : FloquetResult
        :func:`steady_result` of ``model``.
    tol : mapping
        The case's tolerance overrides (``case.tolerances``).

    Returns
    -------
    Check or NotVerified
        ``stability.floquet.max_multiplier.vs_exact`` (verification).
    """
    name = "stability.floquet.max_multiplier.vs_exact"
    params = model.params
    a = linear_steady_matrix(model)
    s = np.linalg.eigvals(a)
    s = s[s.imag > 0.0]
    s = s[np.argsort(s.imag)]  # mode 1, 2, ... by frequency
    try:
        exact_s = string_eigenvalue(params, 1)  # the same decay rate for every mode
    except ValueError as exc:
        return NotVerified(name, f"no exact oscillating mode to compare with: {exc}")
    reference = math.exp(exact_s.real * res.period)
    norm = float(np.linalg.norm(a, 2))
    roundoff = 100.0 * EPS * norm * res.period
    if params.damping_ratio == 0.0:
        return make_check(
            name,
            "verification",
            res.max_abs,
            reference,
            roundoff,
            tol,
            error_model=(
                "undamped: every exact multiplier has modulus 1 (the "
                "gyroscopic matrix is skew); round-off of the 2N "
                f"eigenvalues 100 eps ||A|| T = {roundoff:.2g}"
            ),
        )
    mode = int(np.argmax(s.real)) + 1
    if model.modes < 2 or mode != 1:
        return NotVerified(
            name,
            f"the largest multiplier belongs to Galerkin mode {mode} of "
            f"N = {model.modes}; the decay-rate truncation bound is "
            "measured for mode 1 with N >= 2 only; the exact string's "
            f"multipliers all have modulus {reference:.6g}",
        )
    bound = frequency_truncation_bound(params, model.modes, mode, part="decay")
    tolerance = bound * abs(exact_s.real) * res.period + roundoff
    return make_check(
        name,
        "verification",
        res.max_abs,
        reference,
        tolerance,
        tol,
        error_model=(
            f"a-priori truncation bound of the decay rate {bound:.3g} "
            f"(mode {mode}, N = {model.modes}) x |Re s| T = "
            f"{abs(exact_s.real) * res.period:.3g} + round-off "
            f"{roundoff:.2g}"
        ),
    )


def _dop853_check(model: GalerkinModel, res: FloquetResult, tol) -> tuple[list, list]:
    """Pulsating flow: RK4 vs DOP853 on the same model (consistency); a note if DOP853 fails."""
    params = model.params
    try:
        ref = floquet_multipliers(model, method="DOP853")
    except SolveError as exc:
        return [], [
            f"the DOP853 reference of the Floquet multipliers could not be computed "
            f"(diagnostic, the RK4 result is kept): {exc}"
        ]
    rk4 = rk4_monodromy_error(
        model, params.pulsation_amplitude, params.pulsation_frequency, res.steps
    )
    kappa = multiplier_condition(res.monodromy)
    norm = float(np.linalg.norm(res.monodromy, 2))
    dop = 1e-11 * res.steps
    tolerance = kappa * norm * (rk4 + dop) / res.max_abs
    return [
        make_check(
            "stability.floquet.max_multiplier.vs_dop853",
            "consistency",
            res.max_abs,
            ref.max_abs,
            tolerance,
            tol,
            error_model=(
                f"RK4 error model steps (h rho)^5 / 120 = {rk4:.2g} ({res.steps} steps) + "
                f"DOP853 rtol 1e-11 x steps = {dop:.2g}, times ||Phi|| / |mu| = "
                f"{norm / res.max_abs:.3g} and the multiplier's condition number "
                f"{kappa:.3g}"
            ),
        )
    ], []


#: Target eps of the one-mode Mathieu verification, and the largest pulsation amplitude used.
MATHIEU_EPSILON = 0.01
MATHIEU_MAX_AMPLITUDE = 0.3


def _mathieu_amplitude(params: FlowParameters) -> float:
    """mu giving eps = MATHIEU_EPSILON (at most MATHIEU_MAX_AMPLITUDE, below divergence)."""
    rf, c0 = params.fluid_mass_per_length, params.velocity
    q = rf * c0**2  # > 0: mathieu_check refuses rho_F c_0^2 = 0 first
    # eps = 2 mu q / (T - q (1 + mu^2/2)): q eps mu^2 / 2 + 2 q mu - eps (T - q) = 0
    e = MATHIEU_EPSILON
    mu = (-2.0 * q + math.sqrt(4.0 * q * q + 2.0 * q * e * e * (params.tension - q))) / (q * e)
    mu_div = 0.95 * params.divergence_speed / c0 - 1.0
    return min(mu, MATHIEU_MAX_AMPLITUDE, mu_div)


def mathieu_check(model: GalerkinModel, tol) -> Check | NotVerified:
    """Pulsating flow: the one-mode reduction against the first-order Mathieu tongue.

    Independent of the case's own mu and lambda (it picks its own amplitude at the
    model's c_0), so the sweep's batch executor runs it once per group of points.

    Parameters
    ----------
    model : GalerkinModel
    tol : mapping
        The case's tolerance overrides (``case.tolerances``).

    Returns
    -------
    Check or NotVerified
        ``stability.floquet.one_mode_mathieu.exponent`` (verification).
    """
    name = "stability.floquet.one_mode_mathieu.exponent"
    params = model.params
    # the modulation is rho_F c_0^2, not c_0: a c_0 of 1e-300 m/s underflows it to 0
    if not params.fluid_mass_per_length * params.velocity**2 > 0.0:
        return NotVerified(
            name,
            f"rho_F c_0^2 = 0 (c_0 = {params.velocity:.3g} m/s): no parametric modulation "
            "of the stiffness by the pulsation",
        )
    mu = _mathieu_amplitude(params)
    try:
        limit = mathieu_limit(params, mu)
    except ValueError as exc:
        return NotVerified(name, f"no one-mode Mathieu limit: {exc}")
    if mu <= 0.0 or limit.epsilon < 1e-4:
        return NotVerified(
            name,
            f"the modulation eps = {limit.epsilon:.2g} reachable below "
            "divergence is too small to measure a growth rate",
        )
    one = GalerkinModel.from_params(params, 1)
    res = floquet_multipliers(one, pulsation_amplitude=mu, pulsation_frequency=limit.frequency)
    rk4 = rk4_monodromy_error(one, mu, limit.frequency, res.steps) / (limit.growth * res.period)
    second = 0.5 * limit.epsilon**2 + 0.15 * limit.epsilon * mu
    return make_check(
        name,
        "verification",
        res.exponent,
        limit.exponent,
        second + rk4,
        tol,
        scale=limit.growth,
        error_model=(
            f"second-order Mathieu terms 0.5 eps^2 + 0.15 eps mu = {second:.2g} "
            f"(eps = {limit.epsilon:.3g}, mu = {mu:.3g}, measured <= 0.1 eps^2 + 0.033 "
            f"eps mu) + RK4 error {rk4:.2g}, relative to the first-order growth "
            f"{limit.growth:.4g} 1/s at lambda = {limit.frequency:.5g} rad/s"
        ),
    )


def _transient_comparison(
    params: FlowParameters, res: FloquetResult, tr_out, omega1: float, tol
) -> Check | NotVerified | None:
    """The Floquet exponent against the transient's fitted growth rate, if it is linear."""
    name = "stability.floquet.exponent.vs_transient"
    if tr_out is None or tr_out.data is None:
        return None
    growth = tr_out.data.growth
    if growth is None:
        return NotVerified(name, "the transient's growth-rate fit could not be computed")
    hist = tr_out.data.history
    sel = (hist.t >= growth.window[0]) & (hist.t <= growth.window[1])
    amplitude = math.hypot(
        float(np.max(np.abs(hist.midspan[sel]))), float(np.max(np.abs(hist.midspan_out[sel])))
    )
    shift = stretching_frequency_shift(params, amplitude)
    if shift * omega1 > 0.1 * abs(res.exponent):
        return NotVerified(
            name,
            (
                f"the transient is not linear in its fit window: the stretching shift "
                f"{shift:.3g} (3 EA pi^2 A^2 F / (32 L^2 (T - rho_F c^2)), A = {amplitude:.3g} m) "
                f"detunes omega_1 by {shift * omega1:.3g} rad/s, more than 0.1 |exponent| = "
                f"{0.1 * abs(res.exponent):.3g} 1/s"
            ),
        )
    t0, t1 = growth.window
    contamination = _floquet_contamination(res, hist)
    if contamination is None:
        return NotVerified(
            name,
            "the release does not excite the largest Floquet mode at "
            "midspan: no growth rate to compare",
        )
    ratio_t0 = contamination(t0)
    if ratio_t0 >= 0.5:
        return NotVerified(
            name,
            (
                f"the other Floquet modes still hold {ratio_t0:.2g} of the largest one's midspan "
                f"amplitude at the start of the fit window ({t0:.4g} s): the envelope's slope "
                "is not the largest exponent there (a longer record separates them)"
            ),
        )
    # a contamination ratio R bends or beats the log-envelope by up to log((1+R)/(1-R))
    # ~ 2R: LSQ slope of a bounded error e over the window <= 3 e / window
    mixing = 3.0 * math.log((1.0 + ratio_t0) / (1.0 - ratio_t0)) / (t1 - t0)
    wobble = 6.0 * growth.residual / (t1 - t0)  # LSQ slope of a bounded wobble 2 x RMS
    tolerance = (mixing + wobble + shift * omega1) / abs(res.exponent)
    return make_check(
        name,
        "comparison",
        res.exponent,
        growth.rate,
        tolerance,
        tol,
        error_model=(
            f"the other Floquet modes at {ratio_t0:.2g} of the largest at the "
            f"window start {t0:.4g} s (projection of the release on the "
            f"monodromy's eigenvectors): 3 log((1+R)/(1-R)) / window = "
            f"{mixing:.2g} 1/s, the envelope's wobble 6 x residual / window: "
            f"{wobble:.2g} 1/s, the stretching detuning {shift * omega1:.2g} "
            f"rad/s (<= 0.1 |exponent|, guard), over |exponent| = "
            f"{abs(res.exponent):.3g} 1/s"
        ),
    )


def _floquet_contamination(res: FloquetResult, hist):
    """R(t): midspan amplitude of the other Floquet modes over the largest one's [-].

    The release (the history's initial state, in the plane that moves most) is projected
    on the eigenvectors of the monodromy matrix; each Floquet mode's weight is |c_i| times
    its midspan displacement, and decays relative to the largest at
    (|mu_i| / |mu_1|)^(t / T). None when the largest mode is not excited.
    """
    n = hist.modes
    y0 = hist.coordinates[:, 0]
    planes = (
        np.concatenate([y0[:n], y0[2 * n : 3 * n]]),
        np.concatenate([y0[n : 2 * n], y0[3 * n :]]),
    )
    state = max(planes, key=lambda y: float(np.linalg.norm(y)))
    mult, vecs = np.linalg.eig(res.monodromy)
    coef = np.linalg.solve(vecs, state)
    phi = np.sin(np.arange(1, n + 1) * np.pi / 2.0)
    weight = np.abs(coef) * np.abs(phi @ vecs[:n])
    moduli = np.abs(mult)
    top = moduli >= moduli.max() * (1.0 - 1e-6)
    main = float(weight[top].sum())
    if not main > 0.0:
        return None
    rates = np.log(moduli[~top] / moduli.max()) / res.period
    ratios = weight[~top] / main

    def contamination(t: float) -> float:
        return float(np.sum(ratios * np.exp(rates * t)))

    return contamination


def run(case: Case, previous: Mapping[str, AnalysisOutput]) -> AnalysisOutput:
    """Floquet multipliers at the case's (mu, lambda) and the chart at its c_0."""
    t0 = time.perf_counter()
    params = FlowParameters.from_case(case)
    check_divergence(params)
    model = GalerkinModel.from_case(case)
    steady = params.pulsation_amplitude == 0.0 or params.pulsation_frequency == 0.0
    tol = case.tolerances
    items: list = []
    notes: list[str] = []
    omega1_exact = float(params.exact_omega(1))
    if steady:
        res = steady_result(model, omega1_exact)
        items.append(steady_check(model, res, tol))
        ratio = 0.0
    else:
        res = floquet_multipliers(model)
        checks, dop_notes = _dop853_check(model, res, tol)
        items += checks
        notes += dop_notes
        items.append(mathieu_check(model, tol))
        items.append(
            NotVerified(
                "stability.max_floquet_multiplier",
                "pulsating flow: no independent reference for the N-mode multipliers; RK4 is "
                "checked against DOP853 (consistency) and the one-mode reduction against the "
                "first-order Mathieu tongue (verification)",
            )
        )
        ratio = params.pulsation_frequency / omega1_exact
    chart = None
    points = case.stability.chart_points  # 0: no chart (stability.chart_points)
    try:
        if points:
            lo, hi, _ = CHART_RATIOS
            mu_lo, mu_hi, _ = CHART_AMPLITUDES
            chart_model = GalerkinModel.from_params(
                replace(params, pulsation_amplitude=0.0), min(model.modes, CHART_MODES)
            )
            chart = stability_chart(
                chart_model,
                frequency_ratios=np.linspace(lo, hi, points),
                amplitudes=np.linspace(mu_lo, mu_hi, points),
            )
    except SolveError as exc:
        notes.append(f"the stability chart could not be computed (diagnostic): {exc}")
    elapsed = time.perf_counter() - t0
    if not steady:
        comparison = _transient_comparison(
            params, res, previous.get("transient"), omega1_exact, tol
        )
        if comparison is not None:
            items.append(comparison)
    ei = case.tether.bending_stiffness
    if ei > 0.0:
        notes.append(
            f"the Galerkin model of eq. (27) leaves out the bending stiffness EI = "
            f"{ei:g} N m^2: omega_1 is {100 * bending_frequency_shift(params, ei):.3g} % "
            "low, and the multipliers and the chart are those of the string"
        )
    results = {
        "stability": {
            "max_floquet_multiplier": res.max_abs,
            "stable": res.stable,
            "multipliers_abs": np.abs(res.multipliers).tolist(),
            "floquet_exponent": res.exponent,
            "period": res.period,
            "modes": model.modes,
            "rk4_steps": res.steps,
            "omega1": omega1_exact,
            "frequency_ratio": ratio,
            "steady_flow": steady,
            "divergence_speed": params.divergence_speed,
            "max_speed": params.max_speed,
        }
    }
    if chart is not None:
        results["stability"]["chart"] = chart_to_json(chart)
        items.append(
            NotVerified(
                "stability.chart",
                f"each point is the same RK4 monodromy as the case's point with at most "
                f"{CHART_MODES} modes per plane; no independent reference over the grid",
            )
        )
    if steady:  # no pulsation: no pulsation frequency and no RK4 period integration
        for key in ("rk4_steps", "frequency_ratio"):
            results["stability"].pop(key)
    return AnalysisOutput(
        name="stability",
        results=results,
        checks=tuple(items),
        timing=elapsed,
        data=StabilityData(res, chart, ratio),
        notes=tuple(notes),
    )
