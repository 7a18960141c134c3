"""Floquet stability of the pulsating-flow Galerkin model: integrators, the steady limit,
a direct long transient, the one-mode Mathieu tongue, and the chart."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.linalg import expm
from scipy.optimize import brentq

from fem_tether.errors import SolveError
from fem_tether.exact import fluid_string_omega
from fem_tether.galerkin import (
    FlowParameters,
    GalerkinModel,
    simulate_case,
    string_eigenvalue,
)
from fem_tether.model import Case, Fluid, Tether, Transient, UniformTension
from fem_tether.signals import fit_growth_rate
from fem_tether.stability import (
    MARGINAL,
    floquet_chart,
    floquet_multipliers,
    mathieu_limit,
    monodromy_batch,
    monodromy_points,
    multiplier_condition,
    rk4_monodromy_error,
    rk4_steps,
    stability_chart,
)

L, T, RHO_T, RHO_F, EA = 100.0, 40.0, 0.5, 0.3, 1.0e5
M = RHO_T + RHO_F


def params(c0=5.0, mu=0.4, lam=0.565, zeta=0.01):
    return FlowParameters(L, T, RHO_T, RHO_F, EA, c0, mu, lam, zeta)


def test_batched_rk4_monodromy_agrees_with_adaptive_dop853():
    for c0, lam in [(5.0, 0.565), (5.0, 0.38), (1.0, 0.9)]:
        p = params(c0=c0, lam=lam)
        a = floquet_multipliers(GalerkinModel.from_params(p, 4))
        b = floquet_multipliers(GalerkinModel.from_params(p, 4), method="DOP853")
        assert_allclose(a.monodromy, b.monodromy, rtol=0, atol=1e-6)
        assert_allclose(a.max_abs, b.max_abs, rtol=1e-6)


def test_rk4_monodromy_converges_at_order_4():
    p = params()
    model = GalerkinModel.from_params(p, 4)
    ref = floquet_multipliers(GalerkinModel.from_params(p, 4), method="DOP853").monodromy
    steps = np.array([100, 200, 400])
    err = [np.max(np.abs(monodromy_batch(model, [0.4], 0.565, n)[0] - ref)) for n in steps]
    slope = np.polyfit(np.log(steps), np.log(err), 1)[0]
    assert abs(slope + 4.0) < 0.2, f"observed order {-slope:.3f}, expected 4"


def test_steady_flow_limit_is_the_matrix_exponential():
    """mu = 0: Phi = expm(A T_period) exactly, whatever lambda."""
    p = params(c0=5.0, mu=0.0, lam=0.5)
    model = GalerkinModel.from_params(p, 4)
    res = floquet_multipliers(model, pulsation_amplitude=0.0, pulsation_frequency=0.5)
    a = model.first_order_matrix(0.0)
    assert_allclose(res.monodromy, expm(a * 2 * np.pi / 0.5), rtol=0, atol=1e-6)
    # multipliers exp(s T) of the eigenvalues s of A
    s = np.linalg.eigvals(a)
    assert_allclose(res.max_abs, np.exp(s.real.max() * res.period), rtol=1e-7)
    # mass damping d I with the gyroscopic c G: q = exp(-d t/2) p gives a circulatory
    # -c d G/2 term, so the decay rates spread around d/2 (the mean stays d/2)
    assert_allclose(s.real.mean(), -0.5 * model.damping, rtol=1e-10)
    assert s.real.max() > -0.5 * model.damping


def test_multipliers_are_independent_of_the_batch():
    p = params()
    model = GalerkinModel.from_params(p, 4)
    steps = rk4_steps(model, 0.6, 0.565)
    phi = monodromy_batch(model, [0.1, 0.4, 0.6], 0.565, steps)
    single = monodromy_batch(model, [0.4], 0.565, steps)[0]
    assert_allclose(phi[1], single, rtol=0, atol=1e-14)


def test_floquet_exponent_equals_growth_rate_of_a_long_direct_transient():
    p = params(c0=5.0, mu=0.4, lam=0.565, zeta=0.01)
    res = floquet_multipliers(GalerkinModel.from_params(p, 4))
    assert res.max_abs > 1.05
    case = Case(
        name="floquet-vs-transient",
        tether=Tether(L, RHO_T, EA, damping_ratio=0.01),
        tension=UniformTension(T),
        fluid=Fluid(RHO_F, 5.0, 0.4, 0.565),
        transient=Transient(900.0, 1e-6, 4, rtol=1e-9, atol=1e-16),
    )
    tr = simulate_case(case)
    fit = fit_growth_rate(tr.t, tr.midspan, window=(200.0, 900.0))
    assert np.max(np.abs(tr.midspan)) < 1e-2  # still linear: EA term negligible
    assert fit.residual < 0.2
    assert_allclose(fit.rate, res.exponent, rtol=0.03)


def _one_mode(c0, mu):
    """Mathieu form of the one-mode model: mean frequency and relative modulation."""
    p_mean = T - RHO_F * c0**2 * (1.0 + 0.5 * mu**2)
    omega_bar = np.pi / L * np.sqrt(p_mean / M)
    eps = 2.0 * mu * RHO_F * c0**2 / p_mean
    return omega_bar, eps


def _onset(zeta, c0=5.0):
    """Smallest mu at which a multiplier leaves the unit circle near lambda = 2 omega_bar."""
    mus = np.linspace(0.0, 0.3, 301)
    model = GalerkinModel.from_params(params(c0=c0, zeta=zeta), 1)
    omega_bar0, _ = _one_mode(c0, 0.0)
    worst = np.zeros_like(mus)
    for lam in np.linspace(1.95, 2.01, 31) * omega_bar0:
        phi = monodromy_batch(model, mus, lam, 200)
        worst = np.maximum(worst, np.max(np.abs(np.linalg.eigvals(phi)), axis=1))
    return mus[np.argmax(worst >= 1.0)]


def test_one_mode_principal_tongue_at_twice_the_mean_frequency():
    """N = 1, no damping: the most unstable lambda is 2 omega_bar (Mathieu)."""
    mu = 0.3
    omega_bar, eps = _one_mode(5.0, mu)
    model = GalerkinModel.from_params(params(zeta=0.0), 1)
    lams = np.linspace(1.8, 2.2, 161) * omega_bar
    growth = [monodromy_batch(model, [mu], lam, 200)[0] for lam in lams]
    growth = np.array(
        [
            np.log(np.max(np.abs(np.linalg.eigvals(g)))) * lam / (2 * np.pi)
            for g, lam in zip(growth, lams, strict=True)
        ]
    )
    assert_allclose(lams[np.argmax(growth)], 2 * omega_bar, rtol=5e-3)
    # first-order Mathieu growth rate at the centre: eps omega_bar / 4
    assert_allclose(growth.max(), eps * omega_bar / 4, rtol=0.05)
    # tongue half width eps omega_bar / 2 in lambda (first order)
    unstable = lams[growth > 1e-6]
    assert_allclose(unstable.max() - unstable.min(), eps * omega_bar, rtol=0.1)


def test_one_mode_onset_amplitude_grows_with_damping_as_mathieu_predicts():
    """Onset where eps omega_bar / 4 = zeta omega_1,rest (damping rate of the contract)."""
    omega_rest = np.pi / L * np.sqrt(T / M)
    onsets = []
    for zeta in (0.005, 0.01, 0.02):
        theory = brentq(
            lambda mu, z=zeta: _one_mode(5.0, mu)[1] * _one_mode(5.0, mu)[0] / 4 - z * omega_rest,
            1e-6,
            0.9,
        )
        numeric = _onset(zeta)
        assert_allclose(numeric, theory, rtol=0.06, err_msg=f"zeta = {zeta}")
        onsets.append(numeric)
    assert onsets[0] < onsets[1] < onsets[2]


def test_chart_parallel_equals_serial_and_the_point_solver():
    p = params(c0=5.0)
    ratios = np.array([1.5, 2.0, 2.95, 3.5, 3.95])
    mus = np.array([0.0, 0.2, 0.4])
    model = GalerkinModel.from_params(p, 3)
    serial = stability_chart(
        model, frequency_ratios=ratios, amplitudes=mus, workers=1, progress=False
    )
    parallel = stability_chart(
        model, frequency_ratios=ratios, amplitudes=mus, workers=2, progress=False
    )
    assert_allclose(parallel.max_multiplier, serial.max_multiplier, rtol=1e-13)
    point = floquet_multipliers(
        model, pulsation_amplitude=0.4, pulsation_frequency=2.95 * serial.omega1
    )
    assert_allclose(serial.max_multiplier[2, 2], point.max_abs, rtol=1e-7)
    # mu = 0 row: the steady system, exp(max Re s * 2 pi / lambda) < 1
    s = np.linalg.eigvals(GalerkinModel.from_params(params(mu=0.0), 3).first_order_matrix(0.0))
    assert_allclose(
        serial.max_multiplier[0],
        np.exp(s.real.max() * 2 * np.pi / (ratios * serial.omega1)),
        rtol=1e-6,
    )
    # the (omega_1 + omega_2) combination tongue near lambda = 3 omega_1 is open at mu = 0.4
    assert serial.max_multiplier[2, 2] > 1.05
    assert serial.max_multiplier[2, 0] < 1.0


def test_chart_progress_callback_and_divergence():
    calls = []
    stability_chart(
        GalerkinModel.from_params(params(), 2),
        frequency_ratios=[2.0, 3.0],
        amplitudes=[0.1],
        workers=1,
        progress=lambda done, total: calls.append((done, total)),
    )
    assert calls == [(1, 2), (2, 2)]
    near = params(c0=10.0)  # c_div = 11.55 m/s: mu = 0.3 diverges
    chart = stability_chart(
        GalerkinModel.from_params(near, 2),
        frequency_ratios=[2.0],
        amplitudes=[0.0, 0.3],
        workers=1,
        progress=False,
    )
    assert np.isfinite(chart.max_multiplier[0, 0]) and np.isinf(chart.max_multiplier[1, 0])
    with pytest.raises(SolveError, match="divergence"):
        floquet_multipliers(GalerkinModel.from_params(near, 2), pulsation_amplitude=0.3)


# --------------------------------------------------------------------------------------
# Checks of the stability analysis: kinds, error models, independent references, notes.
# --------------------------------------------------------------------------------------


def _case(
    c0=5.0,
    mu=0.4,
    lam=0.565,
    zeta=0.01,
    modes=4,
    duration=600.0,
    a=1e-3,
    analyses=("transient", "stability"),
):
    return Case(
        name="stability-check",
        tether=Tether(L, RHO_T, EA, damping_ratio=zeta),
        tension=UniformTension(T),
        analyses=analyses,
        fluid=Fluid(RHO_F, c0, mu, lam),
        transient=Transient(duration, a, modes, initial_midspan_out=0.5 * a),
    )


@pytest.fixture
def small_chart(monkeypatch):
    """A 4 x 3 chart: the chart is not what these tests look at."""
    from fem_tether.analyses import stability as stability_analysis

    monkeypatch.setattr(stability_analysis, "CHART_RATIOS", (1.0, 4.0, 4))
    monkeypatch.setattr(stability_analysis, "CHART_AMPLITUDES", (0.0, 0.4, 3))


def test_rk4_monodromy_error_model_bounds_the_actual_error():
    """steps (h rho)^5 / 120 (relative to ||Phi||) is an upper bound of RK4's error."""
    p = params()
    model = GalerkinModel.from_params(p, 4)
    ref = floquet_multipliers(GalerkinModel.from_params(p, 4), method="DOP853").monodromy
    for steps in (64, 128, 256, rk4_steps(model, 0.4, 0.565)):
        phi = monodromy_batch(model, [0.4], 0.565, steps)[0]
        actual = np.linalg.norm(phi - ref, 2) / np.linalg.norm(ref, 2)
        assert actual <= rk4_monodromy_error(model, 0.4, 0.565, steps)


@pytest.mark.parametrize("c0", [1.0, 5.0, 9.0])
@pytest.mark.parametrize("zeta", [0.0, 0.02])
def test_one_mode_mathieu_limit_within_its_second_order_error_model(c0, zeta):
    """The one-mode model at the centre of its principal tongue: Floquet exponent (DOP853,
    independent of the RK4 path) against eps omega_bar^2 / (4 omega_d) - d/2, within the
    stated 0.5 eps^2 + 0.15 eps mu (measured <= 0.1 eps^2 + 0.033 eps mu)."""
    from fem_tether.analyses.stability import _mathieu_amplitude

    p = params(c0=c0, zeta=zeta)
    mu = _mathieu_amplitude(p)
    limit = mathieu_limit(p, mu)
    res = floquet_multipliers(
        GalerkinModel.from_params(p, 1),
        pulsation_amplitude=mu,
        pulsation_frequency=limit.frequency,
        method="DOP853",
    )
    err = abs(res.exponent - limit.exponent) / limit.growth
    assert err <= 0.5 * limit.epsilon**2 + 0.15 * limit.epsilon * mu
    assert limit.epsilon > 4e-3  # a growth rate large enough to measure


def test_the_mathieu_check_fails_for_a_wrong_flow_stiffness(monkeypatch, small_chart):
    from fem_tether import stability
    from fem_tether.analyses import stability as stability_analysis

    case = _case(analyses=("stability",))
    out = stability_analysis.run(case, {})
    check = {c.name: c for c in out.checks}["stability.floquet.one_mode_mathieu.exponent"]
    assert check.kind == "verification" and check.passed
    original = stability._plane_parts

    def wrong(model):  # c^2 K_F 10 % too large in the monodromy
        a0, ac, acc, acd = original(model)
        return a0, ac, 1.1 * acc, acd

    monkeypatch.setattr(stability, "_plane_parts", wrong)
    out = stability_analysis.run(case, {})
    assert not {c.name: c for c in out.checks}["stability.floquet.one_mode_mathieu.exponent"].passed


def test_rk4_vs_dop853_is_consistency_with_the_rk4_error_model(small_chart):
    from fem_tether.analyses import stability as stability_analysis

    out = stability_analysis.run(_case(analyses=("stability",)), {})
    check = {c.name: c for c in out.checks}["stability.floquet.max_multiplier.vs_dop853"]
    assert check.kind == "consistency" and check.passed
    assert 1e-8 < check.tolerance < 1e-4
    assert "stability.max_floquet_multiplier" in {n.name for n in out.not_verified}


def test_steady_flow_multipliers_are_verified_against_the_exact_damped_string(
    monkeypatch, small_chart
):
    """Steady flow: |multiplier| = exp(Re s T) with Re s = -P m d / (2 D) of the exact string
    (the same for every mode); a model with 10 % too much damping fails."""
    from fem_tether.analyses import stability as stability_analysis

    case = _case(mu=0.0, lam=0.0, zeta=0.01, analyses=("stability",))
    out = stability_analysis.run(case, {})
    check = {c.name: c for c in out.checks}["stability.floquet.max_multiplier.vs_exact"]
    assert check.kind == "verification" and check.passed
    p = FlowParameters.from_case(case)
    period = 2 * np.pi / fluid_string_omega(1, L, T, RHO_T, RHO_F, 5.0)  # the undamped one
    assert_allclose(check.reference, np.exp(string_eigenvalue(p, 1).real * period), rtol=1e-14)
    original = GalerkinModel.damping_matrix
    monkeypatch.setattr(
        GalerkinModel,
        "damping_matrix",
        lambda self, c: original(self, c) + 0.1 * self.damping * np.eye(self.modes),
    )
    out = stability_analysis.run(case, {})
    assert not {c.name: c for c in out.checks}["stability.floquet.max_multiplier.vs_exact"].passed


def test_a_failed_dop853_reference_is_a_note_and_the_finished_results_are_kept(
    monkeypatch, small_chart
):
    """Issue 9: a diagnostic that cannot be computed is a note, not the loss of the case."""
    from fem_tether import stability
    from fem_tether.errors import ConvergenceError
    from fem_tether.pipeline import EXIT_OK, solve_case

    def fails(*args, **kwargs):
        raise ConvergenceError(
            "monodromy (DOP853) failed: Required step size is less than spacing between numbers."
        )

    monkeypatch.setattr(stability, "monodromy_reference", fails)
    result = solve_case(_case(duration=100.0))
    assert result.exit_code == EXIT_OK
    assert "transient" in result.results and "max_floquet_multiplier" in result.results["stability"]
    assert any(n.startswith("stability: the DOP853 reference") for n in result.results["notes"])
    assert "stability.floquet.max_multiplier.vs_dop853" not in {
        c["name"] for c in result.results["checks"]
    }


def test_a_failed_chart_is_a_note_and_the_point_is_kept(monkeypatch, small_chart):
    from fem_tether.analyses import stability as stability_analysis

    def fails(*args, **kwargs):
        raise SolveError("divergence: the chart's largest speed reaches c_div")

    monkeypatch.setattr(stability_analysis, "stability_chart", fails)
    out = stability_analysis.run(_case(analyses=("stability",)), {})
    assert "chart" not in out.results["stability"]
    assert out.results["stability"]["max_floquet_multiplier"] > 1.0
    assert any("chart could not be computed" in n for n in out.notes)


def test_the_linear_guard_of_the_transient_comparison_uses_the_stretching_shift(small_chart):
    """Issue 9: the guard was max |v| < 0.05 L (a/L); a release of 1 m (a/L = 1e-2, inside
    the old guard) is strongly nonlinear for this hose (shift 0.3 against exponent / omega_1
    = 0.05): the comparison is refused with the reason, not computed."""
    from fem_tether.analyses import stability as stability_analysis
    from fem_tether.analyses import transient as transient_analysis

    case = _case(a=1.0, duration=600.0)
    tr = transient_analysis.run(case, {})
    assert np.max(np.abs(tr.data.history.midspan)) < 0.05 * L  # the old guard compared
    out = stability_analysis.run(case, {"transient": tr})
    refused = {n.name: n.reason for n in out.not_verified}
    assert "not linear in its fit window" in refused["stability.floquet.exponent.vs_transient"]
    linear = _case(a=1e-3, duration=600.0)
    out = stability_analysis.run(linear, {"transient": transient_analysis.run(linear, {})})
    check = {c.name: c for c in out.checks}["stability.floquet.exponent.vs_transient"]
    assert check.kind == "comparison" and check.passed


def test_the_transient_comparison_is_refused_when_the_release_holds_other_floquet_modes(
    small_chart,
):
    """The envelope's slope is the largest exponent only once the other Floquet modes are
    small at midspan: the release is projected on the monodromy's eigenvectors. Here the
    largest pair has (almost) no midspan displacement, so the midspan envelope shows
    another mode: the comparison is refused with the reason instead of failing."""
    from fem_tether.analyses import stability as stability_analysis
    from fem_tether.analyses import transient as transient_analysis

    length, rho_t, rho_f, tension = 30.0, 0.45, 0.5, 200.0
    c0 = 0.19 * np.sqrt(tension / rho_f)
    omega1 = np.pi / length * np.sqrt((tension - rho_f * c0**2) / (rho_t + rho_f))
    case = Case(
        name="principal",
        tether=Tether(length, rho_t, 3.8e5, damping_ratio=0.01),
        tension=UniformTension(tension),
        analyses=("transient", "stability"),
        fluid=Fluid(rho_f, c0, 0.3, 2 * omega1),
        transient=Transient(10 * 2 * np.pi / omega1, 4.8e-5, 8),
    )
    tr = transient_analysis.run(case, {})
    out = stability_analysis.run(case, {"transient": tr})
    refused = {n.name: n.reason for n in out.not_verified}
    assert (
        "the other Floquet modes still hold" in refused["stability.floquet.exponent.vs_transient"]
    )


def test_batched_chart_equals_the_point_solver_point_by_point():
    """floquet_chart integrates the whole grid at once; each point against
    floquet_multipliers at that (mu, lambda) and the column's steps (an integration of
    that point alone). A point's arithmetic is the same in any batch, so the monodromy
    agrees to a few ulps of its entries (8 eps ||Phi||_max: room for BLAS kernels that
    order a sum differently) and the multipliers to that perturbation times their
    condition number (eigenvalue perturbation |d rho| <= kappa ||dPhi||_2, with
    ||dPhi||_2 <= 2N x the entry bound); the stable / unstable verdicts are identical."""
    p = params(c0=5.0, zeta=0.01)
    model = GalerkinModel.from_params(p, 3)
    omega1 = float(fluid_string_omega(1, L, T, RHO_T, RHO_F, 5.0))
    lams = np.array([1.2, 2.0, 2.95, 3.9]) * omega1
    mus = np.array([0.0, 0.25, 0.5])
    chart = floquet_chart(model, lams, mus)
    eps = np.finfo(float).eps
    assert chart.multipliers.shape == (3, 4, 6) and chart.steps.shape == (4,)
    # the steps of each column are those of its largest mu (the old per-column rule)
    assert list(chart.steps) == [rk4_steps(model, 0.5, lam) for lam in lams]
    for i, mu in enumerate(mus):
        for j, lam in enumerate(lams):
            point = floquet_multipliers(
                model, pulsation_amplitude=mu, pulsation_frequency=lam, steps=chart.steps[j]
            )
            phi_tol = 8.0 * eps * np.max(np.abs(point.monodromy))
            assert_allclose(chart.monodromy[i, j], point.monodromy, rtol=0, atol=phi_tol)
            kappa = multiplier_condition(point.monodromy)
            assert_allclose(
                chart.multipliers[i, j], point.multipliers, rtol=0, atol=6 * kappa * phi_tol
            )
            assert chart.stable[i, j] == point.stable
            res = chart.point(i, j)
            assert res.steps == point.steps and res.stable == point.stable
            assert_allclose(res.exponent, point.exponent, rtol=1e-12)
    # the grid holds both verdicts (the (omega_1 + omega_2) tongue is open at mu = 0.5)
    assert chart.stable[0].all() and not chart.stable[2, 2]
    assert np.all(chart.max_abs[chart.stable] <= 1.0 + MARGINAL)


def test_monodromy_points_mixes_frequencies_and_steps_in_one_batch():
    """Points with different lambda and steps in one batch (the running ones shrink as
    the points finish) against each point integrated alone: the same to a few ulps."""
    model = GalerkinModel.from_params(params(c0=5.0, zeta=0.02), 2)
    mus = np.array([0.4, 0.1, 0.3, 0.0, 0.2])
    lams = np.array([0.5, 0.9, 0.3, 0.7, 0.5])
    steps = np.array([64, 300, 65, 1, 130])
    batch = monodromy_points(model, mus, lams, steps)
    for p_ in range(mus.size):
        alone = monodromy_batch(model, [mus[p_]], lams[p_], steps[p_])[0]
        assert_allclose(
            batch[p_], alone, rtol=0, atol=8 * np.finfo(float).eps * np.abs(alone).max()
        )
    with pytest.raises(ValueError, match=">= 1"):
        monodromy_points(model, [0.1], 0.5, 0)


def test_chart_divergent_rows_and_steps_are_reported():
    near = params(c0=10.0)  # c_div = 11.55 m/s: mu = 0.3 diverges
    model = GalerkinModel.from_params(near, 2)
    chart = floquet_chart(model, [0.6, 0.9], [0.0, 0.1, 0.3])
    assert chart.divergent.tolist() == [[False, False], [False, False], [True, True]]
    assert np.all(np.isinf(chart.max_abs[2])) and np.all(np.isfinite(chart.max_abs[:2]))
    assert list(chart.steps) == [rk4_steps(model, 0.1, lam) for lam in (0.6, 0.9)]
    with pytest.raises(ValueError, match="divergence"):
        chart.point(2, 0)
