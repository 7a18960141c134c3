"""The validation studies (fem_tether.studies) called from Python, against independent
references: closed-form frequencies, the theoretical convergence orders, the paper's
printed precision. Each study's ``run()`` returns frozen data with its checks."""

from __future__ import annotations

import dataclasses
import pickle

import numpy as np
import pytest
from numpy.testing import assert_allclose

from fem_tether.studies import flow, perturbation, verification


# --------------------------------------------------------------------------- verification
def _small_taut_problem() -> verification.Problem:
    """The taut string on coarse meshes (fast), p = 1 and 2."""
    return dataclasses.replace(
        verification.taut_string_problem(), meshes={1: (16, 32, 64), 2: (8, 16, 32)}
    )


def test_verification_orders_are_2p_on_the_taut_string():
    problem = _small_taut_problem()
    study = verification.run([problem])
    (result,) = study.problems
    # Lagrange elements of order p: eigenvalue error ~ DOFs^-2p (theory), within the
    # study's stated 10 % (pre-asymptotic curvature of the coarse meshes)
    for series in result.series:
        assert_allclose(series.observed_order, 2 * series.order, rtol=verification.ORDER_TOLERANCE)
    # the exact stretched string, written out here: omega_n = (n pi / L') sqrt(T / rho'),
    # L' = L (1 + T/EA) and rho' = rho / (1 + T/EA) per stretched length
    length, tension, rho, ea = 100.0, 100.0, 0.5, 1.0e6
    stretch = 1.0 + tension / ea
    n = np.arange(1, 4)
    omega = n * np.pi / (length * stretch) * np.sqrt(tension / (rho / stretch))
    assert_allclose(problem.exact_omega, omega, rtol=1e-14)
    finest = max(result.series, key=lambda s: s.order)
    assert_allclose(finest.omega_finest, omega, rtol=1e-5)  # 32 quadratic elements
    names = [c.name for c in study.checks]
    assert names == [
        "verification.taut_string.p1.observed_order",
        "verification.taut_string.p2.observed_order",
        "verification.taut_string.p2.finest.omega_1",
        "verification.taut_string.p2.finest.omega_2",
        "verification.taut_string.p2.finest.omega_3",
    ]
    assert all(c.kind == "verification" and c.error_model for c in study.checks)
    assert all(c.passed for c in study.checks if c.name.endswith("observed_order"))
    # a coarse mesh misses the 5e-8 target of the finest-mesh checks: they can fail
    assert not all(c.passed for c in study.checks if ".finest." in c.name)


def test_the_study_result_is_plain_data():
    study = verification.run([_small_taut_problem()])
    with pytest.raises(dataclasses.FrozenInstanceError):
        study.problems = ()
    again = pickle.loads(pickle.dumps(study))
    assert [c.to_dict() for c in again.checks] == [c.to_dict() for c in study.checks]


@pytest.mark.slow
def test_verification_study_default_problems_pass():
    study = verification.run()
    assert len(study.checks) == 12
    assert all(c.passed for c in study.checks), [c for c in study.checks if not c.passed]
    free_tip = study.problems[1]
    # Legendre modes of the free tip, out of plane: omega^2 = Omega^2 k (k + 1)/2, k odd
    k = np.array([3, 5, 7])
    finest = max(free_tip.series, key=lambda s: s.order)
    assert_allclose(finest.omega_finest, 0.2 * np.sqrt(k * (k + 1) / 2.0), rtol=5e-8)


# --------------------------------------------------------------------------- perturbation
def test_accuracy_map_error_slopes_are_the_orders_of_the_theory():
    """First order leaves an O(mu^2) error in omega, second order O(mu^3) (the theory's
    next terms), at small mass ratio against the independent continuum solver."""
    mus = np.geomspace(0.01, 0.1, 8)
    for plane in ("in_plane", "out_of_plane"):
        amap = perturbation.accuracy_map(plane, mass_ratios=mus, modes=np.arange(1, 4))
        assert amap.first.shape == (3, 8)
        assert_allclose(amap.first_slope, 2.0, rtol=0.05)
        assert_allclose(amap.second_slope, 3.0, rtol=0.05)
        assert np.all(amap.second[0] < amap.first[0])
        assert [c.name for c in amap.checks] == [
            f"perturbation.accuracy_map.{plane}.first_order_slope",
            f"perturbation.accuracy_map.{plane}.second_order_slope",
        ]
        assert all(c.passed for c in amap.checks)


def test_table1_is_reproduced_by_one_reading_within_the_printed_precision():
    study = perturbation.table1(length_ratios=())
    half_digit = 0.5 * study.data["precision"]
    assert study.residual <= half_digit + 1e-9
    assert_allclose(study.best, study.printed, rtol=0, atol=half_digit + 1e-9)
    unswapped = study.readings["eq. (21) printed, series, labels as printed"]
    assert np.max(np.abs(unswapped - study.printed)) > 10 * half_digit  # rows must swap
    assert study.m2_best > 1.0  # eq. (20) with the equilibrium rate cannot do it
    (check,) = study.checks
    assert check.name == "perturbation.table1.reading_max_residual" and check.passed


def test_mode_shapes_nodes_move_towards_the_tip():
    """The paper: nodes and peaks move towards lower tension (the tip)."""
    shapes = perturbation.mode_shapes()
    assert [s.n for s in shapes] == [1, 2, 3]
    for s in shapes:
        assert_allclose(s.nodes_sine, 100.0 * np.arange(1, s.n) / s.n, rtol=1e-15)
        assert np.all(s.nodes_exact > s.nodes_sine) and np.all(s.nodes_first > s.nodes_sine)
        assert s.peak_exact > s.peak_sine and s.peak_first > s.peak_sine
        assert_allclose(np.max(np.abs(s.exact)), 1.0, rtol=1e-12)


def test_fig1_check_against_the_continuum_at_small_mass_ratio():
    sweep = perturbation.rotating_sweep([0.1], 3, "in_plane")
    check = perturbation.fig1_check(sweep, 0)
    assert check.kind == "comparison" and check.passed
    # mu = 0.1: the first-order error is O(mu^2) ~ 1e-3 of omega at most
    assert check.rel_error < 1e-3


@pytest.mark.slow
def test_perturbation_study_run():
    study = perturbation.run()
    names = [c.name for c in study.checks]
    assert names[:2] == [
        "perturbation.fig1.first_order_mu_0p1_mode_1.vs_exact",
        "perturbation.table1.reading_max_residual",
    ]
    assert len(names) == 6
    assert all(c.passed for c in study.checks)
    # second order vs the FEM of the orbit (EA = 1e7 N): within 0.05 percentage points
    assert study.table1.worst_second_vs_fem < 0.05
    assert study.table1.worst_first_vs_fem > study.table1.worst_second_vs_fem
    # one theory-and-FEM point per (l/r_1, mass ratio) of the table: 3 x 3 (each holds
    # the table's two modes)
    mass_ratios = perturbation.table1_data()["mass_ratios"]
    assert set(study.table1.points) == {
        (big_l, mu) for big_l in (0.005, 0.010, 0.015) for mu in mass_ratios
    }


# --------------------------------------------------------------------------- flow
def test_steady_flow_converges_at_order_three_to_the_exact_string():
    steady = flow.steady_flow()
    p = steady.params
    # the exact gyroscopic string written out here
    n = np.arange(1, 5)
    rf, rt, t, c, ell = (
        p.fluid_mass_per_length,
        p.tether_mass_per_length,
        p.tension,
        p.velocity,
        p.length,
    )
    omega = n * np.pi * (t - rf * c**2) / (ell * np.sqrt((rf + rt) * t - rf * rt * c**2))
    assert_allclose(steady.exact, omega, rtol=1e-14)
    assert_allclose(steady.observed_orders, flow.EXPECTED_ORDER, rtol=flow.ORDER_TOLERANCE)
    assert np.all(np.diff(steady.errors[:, 0]) < 0)  # monotone in N
    assert_allclose(steady.galerkin_16, omega, rtol=1e-3)
    # at rest eq. (30) is exact: omega_1 = pi/L sqrt(T/(rho_F + rho_T))
    assert steady.speeds[0] == 0.0
    assert_allclose(steady.eq30_vs_speed[0], np.pi / ell * np.sqrt(t / (rf + rt)), rtol=1e-14)
    assert_allclose(steady.exact_vs_speed[0], steady.eq30_vs_speed[0], rtol=1e-14)
    result = flow.run()
    (check,) = result.checks
    assert check.name == "flow.galerkin.steady_omega_1.order_in_modes" and check.passed
    assert result.floquet is None


# --------------------------------------------------------------------------- exudyn
@pytest.mark.exudyn
def test_exudyn_study_order_six_and_end_masses():
    from fem_tether.studies import exudyn

    study = exudyn.run()
    # cubic Hermite ANCF: eigenvalue error ~ N^-6
    assert_allclose(study.convergence.observed_order, 6.0, rtol=exudyn.ORDER_TOLERANCE)
    assert [c.kind for c in study.checks] == ["consistency", "consistency"]
    assert all(c.passed for c in study.checks)
    heavy = study.end_mass[0]
    assert heavy.mass_ratio == 100.0
    assert abs(heavy.pinned_error) < 0.003  # pinned ends ~ right for heavy masses
    for point in study.end_mass:  # 32 elements, the 3rd mode
        assert_allclose(point.exudyn_omega, point.exact_omega, rtol=1e-5)
