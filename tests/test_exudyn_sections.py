"""Exudyn eigenvalues of non-uniform tethers (sections, tapers, point masses) held at both
ends under a uniform tension, against the exact sectioned string
(``exact.sectioned_string_omega``: sines, Airy functions on tapers, point-mass jumps)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

import fem_tether as ft
from fem_tether import exact
from fem_tether.analyses import exudyn as exudyn_analysis
from fem_tether.profile import sections_of

pytestmark = pytest.mark.exudyn


def _case(name, tmp_path):
    """A bundled case with the exudyn analysis asked for (opt-in)."""
    path = Path(__file__).resolve().parents[1] / "cases" / f"{name}.toml"
    text = path.read_text()
    if "\nanalyses = " not in text:  # (a case asking for exudyn already: as it is)
        text = text.replace("[case]\n", '[case]\nanalyses = ["modal", "exudyn"]\n', 1)
    copy = tmp_path / path.name
    copy.write_text(text)
    return ft.load_case(copy)


def _exact(case, n):
    """The sectioned string's roots, from the case's data (p = T/(1 + T/EA))."""
    t, ea = case.tension.value, case.tether.axial_stiffness
    p = [t / (1.0 + t / ea) for _ in sections_of(case.tether)]
    sections = [(s.length, s.mass_per_length, s.end_density) for s in sections_of(case.tether)]
    masses = [(pm.position, pm.mass) for pm in case.tether.point_masses]
    return exact.sectioned_string_omega(n, p, sections, masses)


@pytest.mark.parametrize("name", ["climber-on-taut-string", "two-section-taut-string"])
def test_exudyn_matches_the_exact_sectioned_string_within_its_error_model(name, tmp_path):
    case = _case(name, tmp_path)
    out = exudyn_analysis.run(case, {})
    checks = [c for c in out.checks if ".exudyn.omega_" in c.name and c.name.endswith(".vs_exact")]
    assert len(checks) == 2 * case.solver.modes
    assert all(c.passed for c in checks), [
        (c.name, c.rel_error, c.tolerance) for c in checks if not c.passed
    ]
    reference = _exact(case, case.solver.modes)
    for plane in ("in_plane", "out_of_plane"):
        omega = out.data.modes[plane].omega
        # point masses on tied twin nodes and the tapers' correction mass keep the
        # cable's order 6: at 36 elements mode 6 is within (6/36)^6 ~ 2e-5 x 0.016
        assert_allclose(omega, reference, rtol=1e-6)


def test_a_doubled_point_mass_fails_the_check(tmp_path):
    case = _case("two-section-taut-string", tmp_path)
    reference = _exact(case, case.solver.modes)
    tether = dataclasses.replace(
        case.tether,
        point_masses=tuple(
            dataclasses.replace(pm, mass=2.0 * pm.mass) for pm in case.tether.point_masses
        ),
    )
    wrong = dataclasses.replace(case, tether=tether)
    elements = exudyn_analysis.modal_elements(wrong)
    modes = exudyn_analysis.linearized_modes(wrong, "in_plane", elements=elements)
    fine = exudyn_analysis.linearized_modes(wrong, "in_plane", elements=2 * elements)
    checks, _ = exudyn_analysis._modal_checks(wrong, "in_plane", modes, reference, {}, fine)
    assert not all(c.passed for c in checks)
    assert np.max(np.abs(modes.omega / reference - 1.0)) > 1e-2


@pytest.mark.parametrize("name", ["climber-on-rotating-tether", "tapered-momentum-exchange"])
def test_rotating_non_uniform_frame_modes_match_the_piecewise_collocation(name, tmp_path):
    """Rotating-frame Exudyn modes of a non-uniform rotating tether against the piecewise
    Chebyshev collocation (fem_tether.piecewise, independent of both FEM and Exudyn)."""
    from fem_tether.exudyn_models import rotating_frame_modes
    from fem_tether.piecewise import piecewise_modes
    from fem_tether.tension import equilibrium

    case = _case(name, tmp_path)
    frame = rotating_frame_modes(case)
    eq = equilibrium(case.tether, case.tension)
    for plane, omega in (("in_plane", frame.in_plane), ("out_of_plane", frame.out_of_plane)):
        reference = piecewise_modes(case.tether, case.tension, eq, plane, 4).omega
        # order 6 at 48 elements: mode 4 within 0.016 (4/48)^6 x a few ~ 1e-7
        assert_allclose(omega[:4], reference, rtol=1e-6)


def test_released_two_section_string_frequencies_match_the_exact_roots(tmp_path):
    """The Exudyn release of the two-section string (a taper, a splice and a sensor mass):
    the fitted frequencies of modes 1-3 (period error removed) against the exact roots of
    the sectioned string, within the check's error model (fit bias from the modes left
    out, the same model's eigenvalue error, the stretching bound, Newton)."""
    case = _case("two-section-taut-string", tmp_path)
    omega, run, checks = exudyn_analysis.sectioned_release_check(case, {})
    assert [c.name for c in checks] == [
        f"modal.in_plane.exudyn_transient.omega_{k}.vs_exact" for k in (1, 2, 3)
    ]
    assert all(c.passed for c in checks), [(c.name, c.rel_error, c.tolerance) for c in checks]
    # the a-priori bound: the fit bias 24 r/(Delta T^2 omega) over 20 periods of mode 1
    # with r ~ 0.1 of the history left out is below 2e-4 on every mode (measured 2e-6)
    assert_allclose(omega, _exact(case, 3), rtol=2e-4)
    assert max(c.tolerance for c in checks) < 5e-4


def test_released_climber_matches_the_point_mass_string_equation(tmp_path):
    """A 50 kg climber at a third of a 1 km ribbon: Exudyn's released history (point mass
    on a doubled node) against the exact point-mass string, p k cot(k a) + p k cot(k b)
    = M omega^2, k = omega sqrt(rho/p), solved here on its own (not the sectioned solver)."""
    from scipy.optimize import brentq

    case = _case("climber-on-taut-string", tmp_path)
    t, ea = case.tension.value, case.tether.axial_stiffness
    p = t / (1.0 + t / ea)
    rho, length = case.tether.mass_per_length, case.tether.length
    (pm,) = case.tether.point_masses
    a, b = pm.position, length - pm.position

    def g(w):
        k = w * np.sqrt(rho / p)
        # times sin(k a) sin(k b): no poles
        return p * k * (np.cos(k * a) * np.sin(k * b) + np.cos(k * b) * np.sin(k * a)) - (
            pm.mass * w**2 * np.sin(k * a) * np.sin(k * b)
        )

    grid = np.linspace(1e-3, 4.0, 40001)
    values = g(grid)
    roots = [
        brentq(g, lo, hi, xtol=1e-14)
        for lo, hi, f0, f1 in zip(grid[:-1], grid[1:], values[:-1], values[1:], strict=True)
        if f0 * f1 < 0.0
    ][:3]
    omega, run, checks = exudyn_analysis.sectioned_release_check(case, {})
    assert all(c.passed for c in checks), [(c.name, c.rel_error, c.tolerance) for c in checks]
    # the fit bias bound over 20 periods (measured 2e-8 ... 1e-6)
    assert_allclose(omega, roots, rtol=5e-5)
    assert run.elements >= 36


@pytest.mark.slow
def test_rotating_climber_inertial_transient_matches_the_fem(tmp_path):
    """A 500 kg climber on a spinning 10 km tether, integrated in the inertial frame
    (per-element cables, the climber a mass point on a doubled node, the start the
    equilibrium integrated piece by piece): the fitted frequencies, out of plane against
    the FEM, in plane against the Coriolis-coupled FEM, within each check's a-priori model
    (fit bias, integrator period error, spatial error, nonlinearity, Newton). The FEM of
    this case is verified against the independent piecewise collocation (test_sections)."""
    from fem_tether.exudyn_models import rotating_frame_modes
    from fem_tether.fem import solve_modal

    case = _case("climber-on-rotating-tether", tmp_path)
    frame = rotating_frame_modes(case)
    omegas, run, checks = exudyn_analysis.rotating_cross_check(case, frame.coriolis_axial)
    assert run is not None
    names = [c.name for c in checks]
    assert len(names) == 6 and all(".exudyn_transient." in n for n in names)
    assert all(c.passed for c in checks), [(c.name, c.rel_error, c.tolerance) for c in checks]
    # the climber moves the frequencies: a tether without it is far off (> 1e-3) on mode 1
    fem = solve_modal(case, n_modes=3)
    assert_allclose(omegas["out_of_plane"][:3], fem.out_of_plane.omega[:3], rtol=1e-4)
    bare = dataclasses.replace(case, tether=dataclasses.replace(case.tether, point_masses=()))
    bare_fem = solve_modal(bare, n_modes=1)
    assert abs(omegas["out_of_plane"][0] / bare_fem.out_of_plane.omega[0] - 1.0) > 1e-3


@pytest.mark.parametrize("name", ["climber-on-taut-string", "two-section-taut-string"])
def test_bundled_case_runs_its_exudyn_checks_and_passes(name):
    """The bundled uniform-tension non-uniform cases ask for 'exudyn': the whole pipeline
    gives the eigenvalue and release checks, all passing."""
    result = ft.solve_case(ft.load_case(name))
    assert result.solved and result.passed, result.message
    names = {c.name for c in result.checks}
    for k in (1, 2, 3):
        assert f"modal.in_plane.exudyn_transient.omega_{k}.vs_exact" in names
    assert "modal.out_of_plane.exudyn.omega_6.vs_exact" in names


def test_orbiting_non_uniform_frame_modes_match_the_piecewise_collocation(tmp_path):
    """The orbit-frame Exudyn model of a tapered two-section orbiting tether with a 20 kg
    sensor (per-element cables, the sensor a mass point on a doubled node with its own
    gravity-gradient force and stiffness, exact rho(s) in the body-force expansion)
    against the piecewise Chebyshev collocation (independent of FEM and Exudyn)."""
    from fem_tether.exudyn_models import orbit_frame_modes
    from fem_tether.piecewise import piecewise_modes
    from fem_tether.tension import equilibrium

    case = _case("tapered-orbiting-tether", tmp_path)
    frame = orbit_frame_modes(case)
    eq = equilibrium(case.tether, case.tension)
    for plane, omega in (("in_plane", frame.in_plane), ("out_of_plane", frame.out_of_plane)):
        reference = piecewise_modes(case.tether, case.tension, eq, plane, 4).omega
        # order 6 at 48 elements: mode 4 within 0.08 (4/48)^6 x a few ~ 1e-7
        assert_allclose(omega[:4], reference, rtol=1e-6)
    # the sensor matters: without it mode 2 moves by more than the tolerance
    bare = dataclasses.replace(case, tether=dataclasses.replace(case.tether, point_masses=()))
    assert abs(orbit_frame_modes(bare).in_plane[1] / frame.in_plane[1] - 1.0) > 1e-4
