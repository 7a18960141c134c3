"""Orbiting tethers between two free end bodies (tension.boundary = "free").

References independent of the FEM: the piecewise Chebyshev collocation with the end-body
conditions M w'' = -+p w' - M q w (``fem_tether.piecewise``), the rigid dumbbell
(``exact.rigid_dumbbell_omega``, a 2 x 2 eigenproblem) and its l/r -> 0 limits derived by
hand here: for M_1 >> M_2 a mass on a massless rod of length l above the orbiting
pivot has the potential U = -GM/R - Omega^2 |r_perp|^2 / 2 in the orbit frame; its
second derivative in the rotation angle gives omega_pitch^2 = Omega^2 (r/l)(1 - (1 +
l/r)^-3) = 3 Omega^2 (1 - 2 l/r + ...) and omega_roll^2 = Omega^2 (4 - 6 l/r + ...), so
omega_pitch = sqrt(3) Omega (1 - l/r) and omega_roll = 2 Omega (1 - 3 l/(4 r)) to O(l/r)^2.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

import fem_tether as ft
from fem_tether import exact
from fem_tether.fem.solve import solve_modal
from fem_tether.tension import equilibrium

GM = 3.986004418e14
R1 = 6.671e6


def _case(length=20000.0, rho=0.0082, ea=6.1e5, **tension):
    return ft.load_case(
        {
            "case": {"name": "free-bodies"},
            "tether": {"length": length, "mass_per_length": rho, "axial_stiffness": ea},
            "tension": {
                "model": "gravity_gradient",
                "boundary": "free",
                "lower_mass": 1e5,
                "upper_mass": 518.0,
                "lower_radius": R1,
                **tension,
            },
        }
    )


@pytest.mark.parametrize("ratio", [1e-3, 3e-3])
def test_dumbbell_limits_against_the_hand_expansion(ratio):
    """M_1 >> M_2: the l/r terms of pitch and roll, to a remainder O((l/r)^2)."""
    rate = exact.rigid_dumbbell_rate(GM, R1, ratio * R1, 1e15, 1.0)
    pitch = exact.rigid_dumbbell_omega(GM, R1, ratio * R1, 1e15, 1.0, "in_plane")
    roll = exact.rigid_dumbbell_omega(GM, R1, ratio * R1, 1e15, 1.0, "out_of_plane")
    assert_allclose(pitch / rate, [0.0, np.sqrt(3.0) * (1.0 - ratio)], atol=5 * ratio**2)
    assert_allclose(roll / rate, [1.0, 2.0 * (1.0 - 0.75 * ratio)], atol=5 * ratio**2)


def test_fem_against_piecewise_collocation_with_end_bodies_both_planes():
    case = _case()
    eq = equilibrium(case.tether, case.tension)
    assert abs(eq.holding_force) <= 1e-9 * 1e5 * GM / R1**2  # M_1 free: no holding force
    from fem_tether.piecewise import piecewise_modes

    sol = solve_modal(case, n_modes=6, coriolis=False)
    for plane in ("in_plane", "out_of_plane"):
        ref = piecewise_modes(case.tether, case.tension, eq, plane, 6)
        assert_allclose(getattr(sol, plane).omega, ref.omega, rtol=1e-8, atol=0.0)
    assert sol.in_plane.omega[0] == 0.0  # along-track translation: rigid
    assert_allclose(sol.out_of_plane.omega[0], eq.rate, rtol=1e-8)  # orbit-plane change


def test_fem_approaches_the_rigid_dumbbell_in_proportion_to_the_tether_mass():
    """EA large, tether mass -> 0: the FEM's pitch and roll tend to the dumbbell's, the
    difference falling like M_T (x10 lighter: x10 closer)."""
    diffs = []
    for rho in (1e-3, 1e-4):
        case = _case(rho=rho, ea=1e9)
        eq = equilibrium(case.tether, case.tension)
        ell = float(eq.position[-1] - eq.position[0])
        sol = solve_modal(case, n_modes=3, coriolis=False)
        pitch = exact.rigid_dumbbell_omega(GM, R1, ell, 1e5, 518.0, "in_plane")[1]
        roll = exact.rigid_dumbbell_omega(GM, R1, ell, 1e5, 518.0, "out_of_plane")[1]
        diffs.append([sol.in_plane.omega[1] / pitch - 1.0, sol.out_of_plane.omega[1] / roll - 1.0])
    ratio = np.array(diffs[0]) / np.array(diffs[1])
    assert np.all(np.abs(ratio - 10.0) < 0.5), ratio


def test_bundled_case_passes_with_libration_comparisons():
    result = ft.solve_case(ft.load_case("tss1r-free-bodies"))
    assert result.solved and result.passed, result.message
    names = {c.name: c for c in result.checks}
    for name in (
        "modal.in_plane.fem.omega_2.pitch_libration_vs_rigid_dumbbell",
        "modal.out_of_plane.fem.omega_2.roll_libration_vs_rigid_dumbbell",
    ):
        assert names[name].kind == "comparison" and names[name].passed
    verified = [c for c in result.checks if c.name.endswith("vs_piecewise")]
    assert len(verified) == 12 and all(c.passed for c in verified)
    coriolis = result.results["modal"]["in_plane"]["fem_coriolis"]
    assert coriolis["omega"][0] == 0.0 and coriolis["bounce"]["axial_fraction"] > 0.99
    for name in (
        "modal.in_plane.fem_coriolis.omega_2.orbit_vs_hill",
        "modal.in_plane.fem_coriolis.bounce.vs_rod_with_end_masses",
    ):
        assert names[name].kind == "verification" and names[name].passed


def test_orbit_rate_with_free_bodies_is_refused_naming_the_key():
    with pytest.raises(ft.CaseError) as info:
        _case(orbit_rate=1.16e-3)
    text = "\n".join(info.value.problems)
    assert "tension.orbit_rate = 0.00116" in text and "boundary = 'free'" in text


def test_exudyn_on_free_bodies_is_refused_with_the_reason():
    # its orbit-frame model holds the root: it would compare a different system (18
    # consistency checks failed when it ran); refused at load time instead, exit 2
    with pytest.raises(ft.CaseError) as info:
        ft.load_case(
            {
                "case": {"name": "free-bodies", "analyses": ["modal", "exudyn"]},
                "tether": {"length": 2e4, "mass_per_length": 0.0082, "axial_stiffness": 6.1e5},
                "tension": {
                    "model": "gravity_gradient",
                    "boundary": "free",
                    "lower_mass": 1e5,
                    "upper_mass": 518.0,
                    "lower_radius": R1,
                },
            }
        )
    text = "\n".join(info.value.problems)
    assert "case.analyses" in text and "'exudyn' does not apply" in text
    assert "holds the tether's root" in text


def test_sections_and_a_sensor_between_free_bodies_against_collocation():
    from fem_tether.piecewise import piecewise_modes

    case = ft.load_case(
        {
            "case": {"name": "free-sections"},
            "tether": {
                "axial_stiffness": 1e7,
                "sections": [
                    {"length": 12000.0, "mass_per_length": 0.02, "mass_per_length_end": 0.01},
                    {"length": 8000.0, "mass_per_length": 0.005},
                ],
                "point_masses": [{"position": 5000.0, "mass": 20.0}],
            },
            "tension": {
                "model": "gravity_gradient",
                "boundary": "free",
                "lower_mass": 1e5,
                "upper_mass": 518.0,
                "lower_radius": R1,
            },
        }
    )
    eq = equilibrium(case.tether, case.tension)
    sol = solve_modal(case, n_modes=5, coriolis=False)
    for plane in ("in_plane", "out_of_plane"):
        ref = piecewise_modes(case.tether, case.tension, eq, plane, 5)
        assert_allclose(getattr(sol, plane).omega, ref.omega, rtol=1e-8, atol=0.0)


def test_support_motion_with_free_bodies_is_refused_with_the_reason():
    """The forced response applies to free bodies (the Coriolis-coupled direct solve with
    every axial DOF free, ``tests/test_free_bodies_coriolis.py``), but there is no support
    to move: exit 2 naming the key."""
    data = {
        "case": {"name": "free-forced", "analyses": ["modal", "forced"]},
        "tether": {"length": 20000.0, "mass_per_length": 0.0082, "axial_stiffness": 6.1e5},
        "tension": {
            "model": "gravity_gradient",
            "boundary": "free",
            "lower_mass": 1e5,
            "upper_mass": 518.0,
            "lower_radius": R1,
        },
        "forced": {
            "excitation": "support_motion",
            "response_positions": [10000.0],
            "frequency_min": 1e-3,
            "frequency_max": 1e-2,
            "points": 10,
        },
    }
    with pytest.raises(ft.CaseError) as info:
        ft.load_case(data)
    assert any(
        "forced.excitation = 'support_motion'" in m and "boundary = 'free'" in m
        for m in info.value.problems
    ), info.value.problems
    # a point force at the free upper body is accepted (held gravity-gradient ends refuse it)
    data["forced"] = {
        "force_position": 20000.0,
        "response_positions": [10000.0],
        "frequency_min": 1e-3,
        "frequency_max": 1e-2,
        "points": 10,
    }
    assert ft.load_case(data).forced.force_position == 20000.0


def test_report_section_compares_free_bodies_with_held_ends_both_ways():
    """The section's twin solve reproduces the other case's own numbers: the held twin of
    the free-body case equals that case run with boundary = "fixed"."""
    from dataclasses import replace

    from fem_tether.pipeline import run_case
    from fem_tether.report.sections import nonuniform

    free = run_case(ft.load_case("tss1r-free-bodies"), figures=False)
    held_case = ft.load_case("tss1r-free-bodies")
    held_case = replace(
        held_case, name="tss1r-held", tension=replace(held_case.tension, boundary="fixed")
    )
    held = run_case(held_case, figures=False)
    section = nonuniform.build([free, held], None)
    table = section.blocks[-1]
    rows = {(r[0], r[1], r[2]): r for r in table.rows}
    for plane in ("in_plane", "out_of_plane"):
        own = held.results["modal"][plane]["fem"]["omega"]
        label = plane.replace("_", "-")
        assert_allclose(float(rows[("tss1r-free-bodies", label, "1")][4]), own[0], rtol=1e-5)
        assert_allclose(
            float(rows[("tss1r-held", label, "1")][3]),
            free.results["modal"][plane]["fem"]["omega"][2],
            rtol=1e-5,
        )
