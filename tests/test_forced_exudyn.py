"""The forced response's time-domain check with the independent engine: Exudyn's ANCF
cable driven by a harmonic point force (``fem_tether.exudyn_models.harmonic``), its
steady amplitude and phase against the FEM's direct harmonic solve with the same
(mass-proportional) damping, and both against the closed-form damped receptance.

Error model of Exudyn's steady response: 2 x (|H_h - H_(h/2)| + |H_n - H_(2n)|), the
a-posteriori estimates of its time step and its mesh (two extra runs), + the transient
left at the fit's start exp(-kappa t / 2) x the static response.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

import fem_tether as ft
from fem_tether.analyses import forced
from fem_tether.fem import harmonic

pytest.importorskip("exudyn")

LENGTH, RHO, EA, TENSION = 100.0, 0.5, 1.0e6, 100.0
P = TENSION / (1.0 + TENSION / EA)
FORCE_AT, RESPONSE_AT = 30.0, 50.0
OMEGA, KAPPA = 2.1, 0.1  # rad/s between modes 4 and 5; 1/s: transients die as e^(-t/20)


def case():
    return ft.load_case(
        {
            "case": {"name": "forced-exudyn-test"},
            "tether": {"length": LENGTH, "mass_per_length": RHO, "axial_stiffness": EA},
            "tension": {"model": "uniform", "value": TENSION},
            "solver": {"modes": 8},
            "forced": {
                "excitation": "point_force",
                "force_position": FORCE_AT,
                "response_positions": [RESPONSE_AT],
                "frequency_min": 0.5,
                "frequency_max": 3.0,
                "points": 40,
            },
        }
    )


def fem_direct(c):
    """The FEM's direct solve (the forced analysis's FRF) with C = kappa M."""
    model = harmonic.build_model(c, n_modes=8, breakpoints=(FORCE_AT,))
    system = model.planes["in_plane"]
    excitation = forced._excitation(c, model, "in_plane")
    f = system.free
    k, m = system.stiffness[f][:, f], system.mass[f][:, f]
    direct = harmonic.DirectSystem(
        k, m, np.zeros_like(k), KAPPA * m, excitation.load, None, excitation.rows, excitation.offset
    )
    return harmonic.direct_response(direct, np.array([OMEGA]))[0, 0]


def closed_form():
    """(R1) with rho (omega^2 - i omega kappa) = p k^2 (mass-proportional damping)."""
    k = np.sqrt(RHO * (OMEGA**2 - 1j * OMEGA * KAPPA) / P)
    return np.sin(k * FORCE_AT) * np.sin(k * (LENGTH - RESPONSE_AT)) / (P * k * np.sin(k * LENGTH))


@pytest.mark.slow
@pytest.mark.exudyn
def test_exudyn_driven_cable_matches_the_direct_frf_in_amplitude_and_phase():
    from fem_tether.exudyn_models.harmonic import point_force_steady_state

    c = case()
    reference = fem_direct(c)
    assert_allclose(reference, closed_form(), rtol=1e-7)  # the FRF itself (R1, damped)

    def run(elements, steps):
        return point_force_steady_state(
            c,
            OMEGA,
            FORCE_AT,
            RESPONSE_AT,
            damping=KAPPA,
            elements=elements,
            steps_per_period=steps,
        )

    fine = run(20, 400)
    coarse_time = run(20, 200)
    coarse_mesh = run(40, 200)
    estimate = 2.0 * (
        abs(fine.response - coarse_time.response) + abs(coarse_time.response - coarse_mesh.response)
    )
    static = FORCE_AT * (LENGTH - RESPONSE_AT) / (P * LENGTH)
    budget = estimate + fine.transient * static
    error = abs(fine.response - reference)
    assert error <= budget
    assert budget <= 1e-2 * abs(reference)  # a check that could fail
    # amplitude and phase separately, within the same budget
    assert abs(abs(fine.response) - abs(reference)) <= budget
    assert abs(np.angle(fine.response / reference)) <= budget / abs(reference)


# --------------------------------------------------------------------------- support motion
SUPPORT_OMEGA = 1.1  # rad/s, between modes 2 (0.889) and 3 (1.333): away from resonance
SUPPORT_KAPPA = 0.2  # 1/s: the start from rest dies as e^(-t/10)
SUPPORT_AT = (20.0, 50.0, 80.0)  # nodes of 10 and 20 elements


def exact_transmissibility(omega, kappa, positions):
    """(R2) with rho (omega^2 - i omega kappa) = p k^2: w(b)/Y = sin(k (L - b)) / sin(k L),
    the taut string whose mass-proportional damping acts on the absolute velocity."""
    k = np.sqrt(RHO * (omega**2 - 1j * omega * kappa) / P)
    b = np.asarray(positions)
    return np.sin(k * (LENGTH - b)) / np.sin(k * LENGTH)


@pytest.mark.exudyn
def test_exudyn_support_motion_matches_the_exact_transmissibility():
    """The Exudyn cable whose s = 0 support moves as Y (1 - cos omega t), run from rest to
    steady state, against the exact damped transmissibility at the trapezoidal rule's
    warped frequency (2/h) tan(omega h / 2); tolerance from the error model: the mesh
    (20 vs 10 elements, order >= 3), the transient (two fit windows), three standard
    errors of the fit, the stretching of the deflected cable."""
    from fem_tether.exudyn_models.harmonic import support_motion_steady_state, warped_frequency
    from fem_tether.exudyn_models.transients import stretching_shift

    c = case()

    def run(elements):
        return support_motion_steady_state(
            c,
            SUPPORT_OMEGA,
            SUPPORT_AT,
            damping=SUPPORT_KAPPA,
            elements=elements,
            steps_per_period=50,
            duration=200.0,
            fit_periods=10,
            amplitude=1e-3,
        )

    fine, coarse = run(20), run(10)
    w_h = warped_frequency(SUPPORT_OMEGA, fine.step_size)
    reference = exact_transmissibility(w_h, SUPPORT_KAPPA, SUPPORT_AT)
    mesh = 2.0 * np.abs(fine.response - coarse.response) / 7.0  # order 3 (measured 3.1)
    fit = 3.0 * fine.residual * np.sqrt(2.0 / (10 * 50))
    stretch = 10.0 * stretching_shift(EA, TENSION, LENGTH, 1e-3 * np.max(np.abs(reference)))
    budget = mesh + 3.0 * fine.transient_estimate + fit + stretch * np.abs(reference)
    error = np.abs(fine.response - reference)
    assert np.all(error <= budget), (error, budget)
    assert np.max(budget) <= 2e-4 * np.max(np.abs(reference))  # a check that could fail
    # amplitude and phase separately, within the same budget
    assert np.all(np.abs(np.abs(fine.response) - np.abs(reference)) <= budget)
    assert np.all(np.abs(np.angle(fine.response / reference)) <= budget / np.abs(reference))
    # the warped frequency is what makes the budget tight: at omega itself the step's
    # O((omega h)^2) error stands out of it
    plain = exact_transmissibility(SUPPORT_OMEGA, SUPPORT_KAPPA, SUPPORT_AT)
    assert np.max(np.abs(fine.response - plain) - budget) > 0.0


@pytest.mark.exudyn
def test_the_analysis_verifies_the_bundled_support_motion_case():
    from fem_tether.analyses import exudyn_forced

    checks, fragment = exudyn_forced.check(ft.load_case("forced-support-taut-string"))
    (result,) = checks
    assert result.name == "forced.in_plane.direct.vs_exudyn"
    assert result.kind == "verification" and result.passed
    assert result.tolerance <= 1e-4  # relative to max |H|: a tight error model
    assert result.rel_error <= result.tolerance
    assert fragment["unit"] == "m/m" and len(fragment["response_real"]) == 3


def test_the_exudyn_forced_check_says_why_it_does_not_apply():
    from fem_tether.analyses import exudyn_forced
    from fem_tether.checks import NotVerified

    for name in ("forced-support-gravity-gradient", "forced-thruster-tip"):
        (result,), fragment = exudyn_forced.check(ft.load_case(name))
        assert isinstance(result, NotVerified) and fragment == {}
        assert result.name == "forced.in_plane.direct.vs_exudyn"
        assert "held ends" in result.reason
