"""The error models behind the Exudyn checks, each against an independent computation:
the integrator's period error against Exudyn on a mass-spring oscillator, the Duffing
series against a numerical integration, the fit's bias against synthetic signals, the
ANCF eigenvalue constants against exact strings and beams, the release's modal shares
against a reconstruction of the initial shape."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

from fem_tether import exact, exudyn_models, signals
from fem_tether.analyses import exudyn as plugin
from fem_tether.analyses import exudyn_errors as err
from fem_tether.exudyn_models import engine
from fem_tether.model import Case, Fluid, Tether, UniformTension

L, RHO, EA, T = 100.0, 0.5, 1.0e6, 100.0


def _exudyn_oscillator(omega: float, step: float, spectral_radius: float) -> float:
    """Frequency at which Exudyn's generalized-alpha integrates a mass-spring oscillator."""
    import exudyn as exu
    from exudyn.itemInterface import (
        CoordinateConstraint,
        CoordinateSpringDamper,
        MarkerNodeCoordinate,
        NodePoint,
        NodePointGround,
        ObjectMassPoint,
        SensorNode,
    )

    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    ground = mbs.AddNode(NodePointGround())
    node = mbs.AddNode(
        NodePoint(referenceCoordinates=[0.0, 0.0, 0.0], initialCoordinates=[1.0, 0.0, 0.0])
    )
    mbs.AddObject(ObjectMassPoint(mass=1.0, nodeNumber=node))
    m_ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))
    markers = [mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=c)) for c in range(3)]
    mbs.AddObject(CoordinateSpringDamper(markerNumbers=[m_ground, markers[0]], stiffness=omega**2))
    for m in markers[1:]:
        mbs.AddObject(CoordinateConstraint(markerNumbers=[m_ground, m]))
    sensor = mbs.AddSensor(
        SensorNode(
            nodeNumber=node,
            storeInternal=True,
            outputVariableType=exu.OutputVariableType.Displacement,
        )
    )
    mbs.Assemble()
    ss = engine.settings()
    n = int(round(60.0 * 2 * math.pi / omega / step))
    ss.timeIntegration.numberOfSteps = n
    ss.timeIntegration.endTime = n * step
    ss.timeIntegration.generalizedAlpha.spectralRadius = spectral_radius
    ss.timeIntegration.adaptiveStep = False
    ss.solution.sensors.writePeriod = step
    with engine.quiet():
        mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
    data = mbs.GetSensorStoredData(sensor)
    return float(signals.fit_frequencies(data[:, 0], data[:, 1], [omega])[0])


@pytest.mark.exudyn
@pytest.mark.parametrize("spectral_radius", [1.0, 0.9])
def test_generalized_alpha_period_error_matches_exudyn(spectral_radius):
    """The amplification-matrix frequency is Exudyn's (to the fit's ~1e-8), and the
    correction inverts it; omega h = 0.3 makes the period error 7.5e-3."""
    omega, h = 1.0, 0.3
    numerical = _exudyn_oscillator(omega, h, spectral_radius)
    predicted = signals.generalized_alpha_frequency(omega, h, spectral_radius)
    assert abs(numerical / omega - 1) > 5e-3  # the error being corrected is real
    assert_allclose(numerical, predicted, rtol=5e-8)
    assert_allclose(
        signals.generalized_alpha_correction(numerical, h, spectral_radius), omega, rtol=5e-8
    )


def test_trapezoidal_limit_of_the_generalized_alpha_frequency():
    w, h = np.array([0.5, 2.0, 7.0]), 0.1
    assert_allclose(
        signals.generalized_alpha_frequency(w, h, 1.0), 2.0 * np.arctan(0.5 * w * h) / h, rtol=1e-13
    )


@pytest.mark.parametrize("shift", [3e-3, 1e-2, 3e-2])
def test_duffing_series_against_a_numerical_integration(shift):
    """q'' + q + beta q^3 = 0 from rest at q = 1 with 3 beta/8 = shift: the two-term
    series is within shift^3 of the integrated frequency, the one-term within 0.6 s^2."""
    beta = 8.0 * shift / 3.0

    def rhs(_, y):
        return [y[1], -y[0] - beta * y[0] ** 3]

    def crossing(_, y):  # q' = 0 from above: a half period
        return y[1]

    crossing.direction = 1.0
    sol = solve_ivp(
        rhs, (0.0, 40.0), [1.0, 0.0], events=crossing, rtol=1e-12, atol=1e-14, method="DOP853"
    )
    period = np.mean(np.diff(sol.t_events[0]))
    measured = 2.0 * math.pi / period - 1.0
    assert abs(measured - exudyn_models.duffing_shift(shift)) <= shift**3
    assert abs(measured - shift) <= 0.6 * shift**2
    assert abs(measured - shift) > 0.5 * shift**2  # the second-order term is real


def test_fit_bias_bound_holds_on_synthetic_signals():
    """A component left out of the fit (amplitude ratio 1) shifts the fitted frequencies
    by less than FIT_BIAS_CONSTANT / (Delta T^2), for any phase."""
    rng = np.random.default_rng(7)
    worst = 0.0
    for record in (150.0, 600.0):
        for gap in (0.4, 2.0):
            t = np.linspace(0.0, record, int(record / 0.25) + 1)
            w = np.array([0.6, 1.35])
            for _ in range(4):
                phase = rng.uniform(0.0, 2 * math.pi, 3)
                x = (
                    np.cos(w[0] * t + phase[0])
                    + np.cos(w[1] * t + phase[1])
                    + np.cos((w[1] + gap) * t + phase[2])
                )
                fitted = signals.fit_frequencies(t, x, w * (1 + 1e-4))
                bound = err.fit_bias(w, gap, record)
                worst = max(worst, float(np.max(np.abs(fitted / w - 1) / bound)))
    assert 0.05 < worst < 1.0  # the bound holds, and is not vacuous


@pytest.mark.exudyn
@pytest.mark.parametrize("kind", ["taut", "fluid-near-divergence", "beam", "stiff"])
def test_eigen_error_model_bounds_the_measured_error(kind):
    """The a-priori model (no safety factor) bounds Exudyn's error against the exact
    frequencies mode by mode, within a factor 30 for the highest mode (not vacuous)."""
    n = np.arange(1, 7)
    ea, bending, fluid = EA, 0.0, None
    if kind == "stiff":
        ea = 1e8 * T
    if kind == "beam":
        bending = 1e3
    if kind == "fluid-near-divergence":
        fluid = Fluid(0.5, 13.0)  # c/c_div = 0.92
    case = Case(
        name="e",
        tether=Tether(L, RHO, ea, bending_stiffness=bending),
        tension=UniformTension(T),
        fluid=fluid,
    )
    elements = 36 if fluid is None else 48
    if kind == "beam":
        elements = 96
    if fluid is not None:
        ref = exact.fluid_string_omega(n, L, T, RHO, 0.5, 13.0, axial_stiffness=ea)
    elif bending:
        ref = exact.pinned_beam_string_omega(n, L, T, RHO, bending, ea)
    else:
        ref = exact.taut_string_omega(n, L, T, RHO, ea)
    modes = exudyn_models.linearized_modes(case, elements=elements, n_modes=6)
    measured = np.abs(modes.omega / ref - 1)
    model = err.eigen_error(
        n,
        elements,
        length=L,
        tension=T,
        axial_stiffness=ea,
        bending_stiffness=bending,
        flow=err.flow_factor(T, 0.5, 13.0) if fluid else 1.0,
        conditioning=(modes.spectrum_top / ref) ** 2,
    )
    assert np.all(measured <= model), (measured, model)
    assert model[-1] < 30 * measured[-1]


def test_release_shares_rebuild_the_initial_shape():
    """sum_j c_j phi_j(s) = sin(pi s/L) (the symmetric modes, rigid translation included,
    span the symmetric release), and heavy end masses leave only the first mode."""
    case = Case(name="m", tether=Tether(L, RHO, EA), tension=UniformTension(T, "free", 50.0))
    spectrum = exact.end_mass_string_omega(61, L, T, RHO, 50.0, EA)
    ratios = plugin._release_ratios(case, spectrum[2::2])
    assert ratios[0] == 1.0 and np.all(ratios[1:] < 0.05)
    p = T / (1 + T / EA)
    s = np.linspace(0.0, L, 4001)
    phi = np.cos(np.outer(spectrum[0::2] * math.sqrt(RHO / p), s - L / 2))
    w0 = np.sin(np.pi * s / L)
    num = RHO * np.trapezoid(w0 * phi, s, axis=1)
    den = RHO * np.trapezoid(phi * phi, s, axis=1) + 50.0 * (phi[:, 0] ** 2 + phi[:, -1] ** 2)
    c = num / den
    assert_allclose(np.abs(c[1:] / c[1]), ratios, rtol=1e-9)
    assert_allclose(c @ phi, w0, atol=1e-3)
    shares = []
    for mass in (500.0, 5000.0):  # 10 and 100 M_T: the ends approach held ones
        heavy = Case(name="h", tether=Tether(L, RHO, EA), tension=UniformTension(T, "free", mass))
        shares.append(
            plugin._release_ratios(
                heavy, exact.end_mass_string_omega(9, L, T, RHO, mass, EA)[2::2]
            )[1]
        )
    assert shares[1] < 1e-3
    assert_allclose(shares[0] / shares[1], 10.0, rtol=0.1)  # ~ M_T / M
