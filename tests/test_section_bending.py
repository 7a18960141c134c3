"""Bending stiffness per section (``[[tether.sections]] bending_stiffness``): the FEM's
Hermite beam takes EI(s), rho(s), EA(s) and interior point masses; Exudyn's cables take
each element's EI. References: the exact pinned tensioned beam (equal sections, the
uniform limit) and, for a beam-string with an EI jump, Exudyn (an independent
discretisation and code)."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

import fem_tether as ft
from fem_tether import exact
from fem_tether.errors import CaseError
from fem_tether.fem import solve_modal


def _case(sections, point_masses=(), analyses=("modal",), tension=100.0, ea=1e6, modes=6):
    data = {
        "case": {"name": "beam-sections", "analyses": list(analyses)},
        "tether": {"axial_stiffness": ea, "sections": [dict(s) for s in sections]},
        "tension": {"model": "uniform", "value": tension},
        "solver": {"modes": modes},
    }
    if point_masses:
        data["tether"]["point_masses"] = [dict(p) for p in point_masses]
    return ft.load_case(data)


def test_equal_sections_with_bending_are_the_exact_pinned_beam():
    """Two sections of the same rho and EI: the non-uniform FEM path (EI(s) at the Gauss
    points, aligned elements) is the uniform tensioned pinned beam, whose sine modes are
    exact: omega_n^2 = (p k^2 + EI k^4)/rho."""
    ei, rho, length, t, ea = 2000.0, 0.5, 100.0, 100.0, 1e6
    case = _case(
        [
            {"length": 40.0, "mass_per_length": rho, "bending_stiffness": ei},
            {"length": 60.0, "mass_per_length": rho, "bending_stiffness": ei},
        ]
    )
    fem = solve_modal(case, n_modes=4)
    n = np.arange(1, 5)
    reference = exact.pinned_beam_string_omega(n, length, t, rho, ei, ea)
    # the FEM's default mesh is built for 1e-8
    assert_allclose(fem.in_plane.omega, reference, rtol=1e-7)
    assert_allclose(fem.out_of_plane.omega, reference, rtol=1e-7)
    # bending stiffens mode n by ~ EI (n pi/L)^2 / (2 T) = 1 % ... 16 %: EI is in the model
    string = exact.taut_string_omega(n, length, t, rho, ea)
    assert np.all(fem.in_plane.omega / string - 1.0 > 5e-3)


def test_a_section_without_bending_keeps_the_tether_value():
    """A section's EI defaults to [tether].bending_stiffness: one EI given at the tether
    level equals the same EI given on every section."""
    base = {"length": 50.0, "mass_per_length": 0.5}
    per_section = _case([{**base, "bending_stiffness": 500.0}] * 2)
    data = {
        "case": {"name": "beam-sections", "analyses": ["modal"]},
        "tether": {
            "axial_stiffness": 1e6,
            "bending_stiffness": 500.0,
            "sections": [dict(base), dict(base)],
        },
        "tension": {"model": "uniform", "value": 100.0},
    }
    inherited = ft.load_case(data)
    a = solve_modal(per_section, n_modes=3).in_plane.omega
    b = solve_modal(inherited, n_modes=3).in_plane.omega
    assert_allclose(a, b, rtol=1e-14)


def test_bending_with_sections_is_refused_for_the_perturbation_theory():
    data = {
        "case": {"name": "x", "analyses": ["modal", "perturbation"]},
        "tether": {
            "axial_stiffness": 2e7,
            "sections": [{"length": 1e4, "mass_per_length": 1.0, "bending_stiffness": 10.0}],
        },
        "tension": {"model": "rotating", "spin_rate": 0.02, "end_mass": 2000.0},
    }
    with pytest.raises(CaseError, match="bending_stiffness > 0"):
        ft.load_case(data)


@pytest.mark.exudyn
@pytest.mark.slow
def test_two_section_beam_string_fem_matches_exudyn_within_its_error_model():
    """A light flexible section spliced to a heavy stiff one (EI 200 -> 3000 N m^2, rho
    0.5 -> 1.5 kg/m) with a 2 kg mass at the joint: no closed form, so the check is
    Exudyn's per-element cables (an independent code and discretisation) against the
    FEM's Hermite beam, within the Exudyn error model (order-4 ANCF bending estimate, 2 x
    the change to twice the elements)."""
    from fem_tether.analyses import exudyn as exudyn_analysis

    case = _case(
        [
            {"length": 60.0, "mass_per_length": 0.5, "bending_stiffness": 200.0},
            {"length": 40.0, "mass_per_length": 1.5, "bending_stiffness": 3000.0},
        ],
        point_masses=[{"position": 60.0, "mass": 2.0}],
        analyses=("modal", "exudyn"),
        modes=3,
    )
    out = exudyn_analysis.run(case, {})
    eigen = [c for c in out.checks if ".exudyn.omega_" in c.name]
    assert eigen and all(c.name.endswith(".vs_fem") for c in eigen)
    assert all(c.kind == "verification" for c in eigen)
    assert all(c.passed for c in eigen), [(c.name, c.rel_error, c.tolerance) for c in eigen]
    assert max(c.tolerance for c in eigen) < 1e-4
    # the same tether as a string (EI = 0 on both sections) is far off: the EI field is in
    fem = solve_modal(case, n_modes=4)
    string = solve_modal(
        _case(
            [
                {"length": 60.0, "mass_per_length": 0.5},
                {"length": 40.0, "mass_per_length": 1.5},
            ],
            point_masses=[{"position": 60.0, "mass": 2.0}],
        ),
        n_modes=4,
    )
    assert np.all(fem.in_plane.omega / string.in_plane.omega - 1.0 > 1e-3)
    # the release: no exact roots with bending, so the FEM is its reference
    release = [c for c in out.checks if ".exudyn_transient." in c.name]
    assert release and all(c.name.endswith(".vs_fem") and c.passed for c in release)


def test_a_point_mass_on_a_string_piece_of_a_beam_is_refused_naming_it():
    """The string kinks at the mass (slope jump M omega^2 w / p): the FEM's C1 beam
    elements, used wherever the tether has bending, cannot (measured: 2.6e-5 on mode 1
    of a rotating tether with EI = 1e-6 N m^2 on the other section)."""
    with pytest.raises(CaseError) as info:
        _case(
            [
                {"length": 60.0, "mass_per_length": 0.5},
                {"length": 40.0, "mass_per_length": 1.5, "bending_stiffness": 10.0},
            ],
            point_masses=[{"position": 25.0, "mass": 1.0}],
        )
    text = "\n".join(info.value.problems)
    assert "tether.point_masses[0].position = 25.0" in text and "C1" in text
    # at the joint the beam side keeps the slope continuous: accepted
    _case(
        [
            {"length": 60.0, "mass_per_length": 0.5},
            {"length": 40.0, "mass_per_length": 1.5, "bending_stiffness": 10.0},
        ],
        point_masses=[{"position": 60.0, "mass": 1.0}],
    )


def test_small_section_bending_shifts_the_string_modes_as_first_order_theory_says():
    """Two sections (rho 0.5 | 2 kg/m), EI 10 | 40 N m^2, T = 100 N, pinned ends: the
    exact string modes are piecewise sines (phi = sin k1 s, C sin k2 (L - s), k_i =
    omega_0 sqrt(rho_i/p)), and first-order perturbation in EI gives
    omega^2 = omega_0^2 + sum_i EI_i k_i^4 int_i phi^2 / int rho phi^2. The remainder is
    the boundary layer of width sqrt(EI/p) ~ 0.3-0.6 m at the joint (EI phi'' must be
    continuous there; phi'' jumps with rho): its share of the shift ~ sqrt(EI/p)/L_i ~ 1.6 %
    (measured -1.4, -0.8, -1.3 %); 3 % allowed. Ignoring section 2's EI would leave 2-8 % of it."""
    from scipy.integrate import quad

    t, ea, a, b = 100.0, 1e6, 60.0, 40.0
    rho, ei = (0.5, 2.0), (10.0, 40.0)
    p = t / (1.0 + t / ea)
    case = _case(
        [
            {"length": a, "mass_per_length": rho[0], "bending_stiffness": ei[0]},
            {"length": b, "mass_per_length": rho[1], "bending_stiffness": ei[1]},
        ],
        modes=3,
    )
    omega0 = exact.sectioned_string_omega(3, [p, p], [(a, rho[0], rho[0]), (b, rho[1], rho[1])])
    fem = solve_modal(case, n_modes=3).in_plane.omega
    for w0, w in zip(omega0, fem, strict=True):
        k1, k2 = w0 * np.sqrt(rho[0] / p), w0 * np.sqrt(rho[1] / p)
        c = np.sin(k1 * a) / np.sin(k2 * b)
        int1 = quad(lambda s, k1=k1: np.sin(k1 * s) ** 2, 0.0, a)[0]
        int2 = c**2 * quad(lambda s, k2=k2: np.sin(k2 * s) ** 2, 0.0, b)[0]
        delta = (ei[0] * k1**4 * int1 + ei[1] * k2**4 * int2) / (rho[0] * int1 + rho[1] * int2)
        predicted = np.sqrt(w0**2 + delta) - w0
        assert predicted / w0 > 1e-5  # a shift well above the FEM's 1e-8
        assert_allclose(w - w0, predicted, rtol=3e-2)
