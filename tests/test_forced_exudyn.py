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
