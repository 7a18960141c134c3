"""The Exudyn analysis's checks: what they compare, how their tolerances are made, and
that the cases which used to crash or to cry wolf now work (issues 9 and 15).

Every test runs real Exudyn; references are exact solutions, the FEM or the Galerkin
model (independent codes), never numbers copied from our own output.
"""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from fem_tether import exact, exudyn_models, signals
from fem_tether.analyses import exudyn as plugin
from fem_tether.checks import CEILING, Check
from fem_tether.fem import solve_modal
from fem_tether.model import (
    Case,
    Fluid,
    GravityGradientTension,
    RotatingTension,
    Solver,
    Tether,
    Transient,
    UniformTension,
)

L, RHO, EA, T = 100.0, 0.5, 1.0e6, 100.0


def _by_name(items):
    return {c.name: c for c in items}


# ---------------------------------------------------------------------------
# Stiff tethers (issue 9 item 6)
# ---------------------------------------------------------------------------


@pytest.mark.exudyn
@pytest.mark.parametrize("axial_stiffness", [2.6e9, 1.43e10])  # EA/T = 1.8e7 and 1e8
def test_stiff_hose_release_integrates_and_matches_the_galerkin_model(axial_stiffness):
    """A 64 m hose, T = 143 N, steady flow 2.3 m/s: the force-residual Newton test stalled
    on the axial round-off eps EA ("time integration failed" at every step); the
    increment test integrates it, and the nonlinear (stretching) frequency matches the
    Galerkin model's within the error model."""
    amplitude = 0.005 if axial_stiffness < 1e10 else 0.0005
    case = Case(
        name="h",
        tether=Tether(16.0, 2.0, axial_stiffness),
        tension=UniformTension(143.0),
        fluid=Fluid(3.0, 2.3),
        transient=Transient(duration=30.0, initial_midspan=amplitude, modes=8, samples=1001),
        analyses=("modal", "exudyn"),
    )
    exu, gal, _, checks, _ = plugin.transient_cross_check(case)
    shift = exudyn_models.stretching_shift(axial_stiffness, 143.0, 16.0, amplitude)
    assert shift > 0.02  # strongly nonlinear: a linear reference would be far off
    freq = _by_name(checks)["transient.exudyn.omega.vs_galerkin"]
    assert isinstance(freq, Check) and freq.passed, freq
    assert freq.tolerance <= CEILING["verification"]


@pytest.mark.exudyn
def test_stiff_tether_eigenvalues_within_their_error_model():
    """EA/T = 1e8: the round-off of EA in the transverse block is in the tolerance."""
    case = Case(
        name="s", tether=Tether(L, RHO, 1e8 * T), tension=UniformTension(T), analyses=("exudyn",)
    )
    out = plugin.run(case, {})
    assert out.checks and all(c.passed for c in out.checks), [c for c in out.checks if not c.passed]
    assert all(c.tolerance < 1e-5 for c in out.checks)


@pytest.mark.exudyn
def test_stiff_spinning_tether_integrates():
    """EA = 1e10 N (EA/T ~ 4e7): the trapezoidal rule with index-2 constraints failed
    after some seconds (energy into the undamped axial modes of the turning cable);
    generalized-alpha (rho = 0.9, index 3) integrates it, and the out-of-plane motion
    stays bounded by its release."""
    case = Case(
        name="r",
        tether=Tether(L, RHO, 1e10),
        tension=RotatingTension(math.sqrt(0.1), 10.0, "fixed"),
        solver=Solver(modes=3),
    )
    run = exudyn_models.simulate_rotating(case, elements=8, step_size=0.04, duration=40.0)
    assert run.t[-1] == pytest.approx(40.0)
    assert np.max(np.abs(run.out_of_plane)) < 1.5 * run.amplitude


@pytest.mark.exudyn
@pytest.mark.slow
def test_stiff_spinning_tether_frequencies_vs_fem():
    """EA/T up to 1e8 with a linear release (a/L ~ 1e-7): the force-residual Newton test
    passed unconverged transverse motion (mode 3 off by 1.5e-3); the increment test
    verifies every fitted frequency against the FEM."""
    case = Case(
        name="r",
        tether=Tether(L, RHO, 2.25e10),
        tension=RotatingTension(math.sqrt(0.1), 10.0, "fixed"),
        solver=Solver(modes=3),
    )
    _, _, checks = plugin.rotating_cross_check(case)
    assert len(checks) == 6 and all(isinstance(c, Check) and c.passed for c in checks), checks


# ---------------------------------------------------------------------------
# Rotating lists matched mode by mode; schedule from the frequencies (issue 9 item 5)
# ---------------------------------------------------------------------------


ESAIL = Case(
    name="esail",
    tether=Tether(20000.0, 1.1e-5, 300.0),
    tension=RotatingTension(0.0016, 1.0, "fixed"),
    solver=Solver(modes=3),
)
HABITAT = Case(
    name="habitat",
    tether=Tether(100.0, 5.0, 5e8),
    tension=RotatingTension(0.313, 5e4, "fixed"),
    solver=Solver(modes=3),
)


@pytest.mark.parametrize("case", [ESAIL, HABITAT], ids=["e-sail", "habitat"])
def test_rotating_schedule_follows_the_case_frequencies(case):
    """A fixed 400 s / 0.02 s record is less than a period of an E-sail tether (omega_1
    = 0.011 rad/s) and 4 steps per period of a habitat tether's mode 3 (29.5 rad/s).
    The schedule covers ROTATING_MIN_PERIODS periods of the lowest mode and keeps the
    in-plane period error of the reported modes below its target."""
    fem = solve_modal(case, n_modes=7)
    frame = exudyn_models.rotating_frame_modes(case)
    plan = plugin.rotating_schedule(case, fem, frame.coriolis_axial)
    lowest = min(fem.out_of_plane.omega[0], fem.in_plane_coriolis[0])
    assert plan.duration >= plugin.ROTATING_MIN_PERIODS * 2 * math.pi / lowest
    assert plan.duration / plan.step_size <= plugin.ROTATING_MAX_STEPS
    step = plugin._inplane_step_error(
        plan.reported["in_plane"],
        case.tension.spin_rate,
        plan.step_size,
        plugin.ROTATING_SPECTRAL_RADIUS,
    )
    assert np.all(step <= plugin.ROTATING_STEP_TARGET)
    # the habitat's axial bounce (sqrt(EA/(L M_E) - Omega^2) = 9.98 rad/s) is fitted
    # with the in-plane modes, never reported as one
    if case is HABITAT:
        assert np.any(np.abs(plan.guesses["in_plane"] - 9.98) < 0.01)
        assert np.all(np.abs(plan.reported["in_plane"] - 9.98) > 0.1)


@pytest.mark.exudyn
@pytest.mark.slow
@pytest.mark.parametrize("case", [ESAIL, HABITAT], ids=["e-sail", "habitat"])
def test_rotating_transient_verifies_e_sail_and_habitat(case):
    """The fitted frequencies are positive, distinct and within their a-priori
    tolerances (which stay below the ceiling) for both tethers."""
    omegas, _, checks = plugin.rotating_cross_check(
        case, exudyn_models.rotating_frame_modes(case).coriolis_axial
    )
    assert len(checks) == 6
    for check in checks:
        assert isinstance(check, Check) and check.passed, check
        assert check.tolerance <= CEILING["verification"]
    for omega in omegas.values():
        assert np.all(omega > 0) and np.all(np.diff(omega) > 0)


@pytest.mark.parametrize(
    "omega, reason",
    [
        ([0.6, -0.2, 2.0], "not all positive"),
        ([0.6, 1.35, 1.35], "not distinct"),
        ([1.35, 0.6, 2.0], "not distinct and ascending"),
    ],
)
def test_fitted_frequencies_are_validated(omega, reason):
    assert reason in plugin._fit_problem(np.array(omega), np.array([0.6, 1.35, 2.0]), 1e-3, 400.0)
    assert (
        plugin._fit_problem(np.array([0.6, 1.35, 2.0]), np.array([0.6, 1.35, 2.0]), 1e-3, 400.0)
        == ""
    )
    assert "unexplained" in plugin._fit_problem(
        np.array([0.6, 1.35, 2.0]), np.array([0.6, 1.35, 2.0]), 0.2, 400.0
    )


def test_rotating_axial_reference_limits():
    """kL tan(kL) = rho L/M_E: a heavy tip gives the spring-mass bounce
    sqrt(EA/(L M_E) - Omega^2); no tip mass gives the free-free-rod quarter waves."""
    heavy = Case(
        name="r",
        tether=Tether(L, RHO, 6.4e6),
        tension=RotatingTension(math.sqrt(0.1), 1e5, "fixed"),
    )
    assert_allclose(
        plugin.rotating_axial_omega(heavy, 1)[0], math.sqrt(6.4e6 / (L * 1e5) - 0.1), rtol=2e-4
    )  # M_T/M_E = 5e-4
    bare = Case(
        name="r", tether=Tether(L, RHO, 6.4e6), tension=RotatingTension(math.sqrt(0.1), 0.0, "free")
    )
    k = (np.arange(1, 4) - 0.5) * math.pi / L
    assert_allclose(
        plugin.rotating_axial_omega(bare, 3), np.sqrt(6.4e6 / RHO * k**2 - 0.1), rtol=1e-14
    )


# ---------------------------------------------------------------------------
# The pluck: amplitude-corrected reference (issue 9 item 3 for Exudyn)
# ---------------------------------------------------------------------------


def _dyneema(amplitude: float) -> Case:
    return Case(
        name="d",
        tether=Tether(20.0, 0.07, 3.0e6),
        tension=UniformTension(1000.0),
        transient=Transient(duration=6.0, initial_midspan=amplitude, modes=1, samples=1001),
        analyses=("modal", "exudyn"),
    )


@pytest.mark.exudyn
def test_dyneema_pluck_against_the_amplitude_corrected_reference():
    """A 5 cm pluck of a 20 m Dyneema rope (EA/T = 3000): the stretching shift
    3 EA pi^2 a^2/(32 T L^2) = 1.7 % fails any linear reference; the check uses the
    Duffing-corrected one. A 0.5 mm pluck of the same rope matches the linear exact
    frequency (the small-amplitude run that shows the correction is the physics)."""
    linear = float(exact.taut_string_omega(1, 20.0, 1000.0, 0.07, 3.0e6))
    _, big = plugin.end_mass_transient_check(_dyneema(0.05))
    check = big[0]
    assert isinstance(check, Check) and check.passed, check
    shift = exudyn_models.stretching_shift(3.0e6, 1000.0, 20.0, 0.05)
    assert_allclose(check.value / linear - 1, shift, rtol=0.02)  # the effect is real
    small_run = exudyn_models.simulate_uniform(_dyneema(5e-4), convention="contract")
    fit = signals.fit_frequencies(small_run.t, small_run.midspan, [linear])[0]
    corrected = signals.generalized_alpha_correction(fit, small_run.step_size, 1.0)
    assert_allclose(corrected, linear, rtol=1e-5)


# ---------------------------------------------------------------------------
# Pulsating flow: the RMS tolerance follows the record and the reference's truncation
# ---------------------------------------------------------------------------


@pytest.mark.exudyn
def test_rms_check_window_and_tolerance_come_from_the_resolution_studies():
    """Pulsating flow outside the instability: the error model of the RMS comparison
    (Galerkin 32 vs 16 modes, Exudyn 16/8/4 elements, h vs 2h) grows with time, so the
    check covers only the window where it stays below RMS_TARGET. The old fixed 2 %
    could not fail; the windowed tolerance is below the ceiling and is not made of the
    difference it judges (the same on a history shifted in phase)."""
    case = Case(
        name="p",
        tether=Tether(L, RHO, EA),
        tension=UniformTension(T),
        fluid=Fluid(0.5, 8.0, 0.4, 0.3),
        transient=Transient(duration=160.0, initial_midspan=0.001, modes=8, samples=801),
        analyses=("modal", "exudyn"),
    )
    exu, gal, n_gal, checks, window = plugin.transient_cross_check(case)
    rms = _by_name(checks)["transient.exudyn.midspan.rms_vs_galerkin"]
    assert n_gal == plugin.GALERKIN_MODES_PULSATING
    assert isinstance(rms, Check) and rms.passed, rms
    assert window is not None and window <= 160.0
    assert rms.tolerance <= plugin.RMS_TARGET
    assert "Galerkin 32/16 modes" in rms.error_model


@pytest.mark.exudyn
def test_galerkin_truncation_enters_the_frequency_tolerance():
    """Steady flow: with 4 Galerkin modes the reference's truncation (4 vs 2 modes) is
    larger than with 8, and so is the tolerance of the same Exudyn history."""
    tolerances = []
    for modes in (8, 16):
        case = Case(
            name="f",
            tether=Tether(L, RHO, EA),
            tension=UniformTension(T),
            fluid=Fluid(0.25, 5.0),
            transient=Transient(duration=100.0, initial_midspan=0.01, modes=modes, samples=1001),
            analyses=("modal", "exudyn"),
        )
        _, _, _, checks, _ = plugin.transient_cross_check(case)
        freq = _by_name(checks)["transient.exudyn.omega.vs_galerkin"]
        assert freq.passed, freq
        tolerances.append(freq.tolerance)
    assert tolerances[1] < tolerances[0]


# ---------------------------------------------------------------------------
# Checks named honestly (issue 15 item 2)
# ---------------------------------------------------------------------------


@pytest.mark.exudyn
def test_gravity_gradient_frame_model_is_a_consistency_check():
    case = Case(
        name="g",
        tether=Tether(20000.0, 0.02, 2e6),
        tension=GravityGradientTension(1000.0, 1000.0, 6.778e6),
        solver=Solver(modes=3),
        analyses=("modal", "exudyn"),
    )
    out = plugin.run(case, {})
    assert out.checks and {c.kind for c in out.checks} == {"consistency"}
    assert all(c.passed for c in out.checks)
    assert any("axial_omega" in n.name for n in out.not_verified)


@pytest.mark.exudyn
def test_end_mass_release_has_no_check_built_from_its_own_difference():
    """The comparison with pinned ends had tolerance 1.1 x |exact/pinned - 1| + 1e-4:
    error/tolerance was 0.91 whatever Exudyn did. It is gone; the release is verified
    against the exact end-mass mode with an a-priori tolerance."""
    case = Case(
        name="m",
        tether=Tether(L, RHO, EA),
        tension=UniformTension(T, "free", 50.0),
        transient=Transient(duration=200.0, initial_midspan=0.001, modes=1),
        analyses=("modal", "exudyn"),
    )
    out = plugin.run(case, {})
    names = {c.name for c in out.checks}
    assert "transient.exudyn.omega.vs_pinned_ends" not in names
    check = _by_name(out.checks)["transient.exudyn.omega.vs_exact"]
    assert check.passed and check.tolerance < 1e-4
    assert all(c.error_model for c in out.checks)


@pytest.mark.exudyn
def test_report_section_convergence_checks_are_consistency():
    from fem_tether.studies import exudyn as study

    built = study.run()
    kinds = {c.kind for c in built.checks}
    assert kinds == {"consistency"}
    assert all(c.passed and c.error_model for c in built.checks)


# ---------------------------------------------------------------------------
# No tracebacks (issue 15 item 4)
# ---------------------------------------------------------------------------


@pytest.mark.exudyn
def test_free_ends_with_bending_and_a_release_are_verified_against_the_fem():
    case = Case(
        name="b",
        tether=Tether(L, RHO, EA, bending_stiffness=100.0),
        tension=UniformTension(T, "free", 50.0),
        transient=Transient(duration=200.0, initial_midspan=0.001, modes=1),
        solver=Solver(modes=4),
        analyses=("modal", "exudyn"),
    )
    out = plugin.run(case, {})
    by = _by_name(out.checks)
    assert by["modal.in_plane.exudyn.omega_4.vs_fem"].kind == "verification"
    assert by["transient.exudyn.omega.vs_exact"].passed
    assert all(c.passed for c in out.checks), [c for c in out.checks if not c.passed]


@pytest.mark.exudyn
def test_fluid_line_released_from_zero_is_not_verified_with_a_reason():
    case = Case(
        name="z",
        tether=Tether(L, RHO, EA),
        tension=UniformTension(T),
        fluid=Fluid(0.25, 5.0),
        transient=Transient(duration=50.0, initial_midspan=0.0, modes=4),
        analyses=("modal", "exudyn"),
    )
    out = plugin.run(case, {})
    assert "transient" not in out.results
    assert any("initial_midspan = 0" in n.reason for n in out.not_verified)
    assert out.notes


def _console(*args: str) -> subprocess.CompletedProcess:
    script = Path(sys.executable).with_name("fem-tether")
    return subprocess.run([str(script), *args], capture_output=True, text=True, timeout=300)


def test_odd_exudyn_elements_are_bad_input_at_check_time(tmp_path):
    path = tmp_path / "odd.toml"
    path.write_text(
        '[case]\nname = "odd"\nanalyses = ["modal", "exudyn"]\n'
        "[tether]\nlength = 100.0\nmass_per_length = 0.5\naxial_stiffness = 1.0e6\n"
        '[tension]\nmodel = "uniform"\nvalue = 100.0\n'
        "[transient]\nduration = 20.0\ninitial_midspan = 0.001\nmodes = 1\n"
        "[exudyn]\nelements = 15\n",
        encoding="utf-8",
    )
    result = _console("check", str(path))
    assert result.returncode == 2, result
    assert "exudyn.elements = 15" in result.stderr and "even" in result.stderr
    assert str(path) in result.stderr
