"""The sparse large-mesh path (``fem_tether.fem.large``): same answers as the dense path
on the same mesh, and the exact string at 2e4 DOFs."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from fem_tether import exact
from fem_tether.cases import load_case
from fem_tether.errors import CaseError
from fem_tether.fem import solve_modal
from fem_tether.limits import MAX_DENSE_NODES
from fem_tether.resources import cases_dir

PLANES = ("in_plane", "out_of_plane")


@pytest.mark.parametrize(
    "name", ["rotating-free-tip", "gravity-gradient-l10-m0p8", "end-mass-tether"]
)
def test_sparse_path_matches_the_dense_path_on_the_same_mesh(name):
    """Both solve the same discrete problem: equal to the solvers' round-off estimates
    (eps lambda_max / (2 omega^2) symmetric, eps omega_max / omega gyroscopic; x 8 for
    both sides and the backward-stability constant); rigid modes exactly 0 in both."""
    case = load_case(cases_dir() / f"{name}.toml")
    dense = solve_modal(case, elements=24, order=4, n_modes=5)
    sparse = solve_modal(case, elements=24, order=4, n_modes=5, sparse=True)
    for plane in PLANES:
        a, b = getattr(dense, plane), getattr(sparse, plane)
        rigid = a.omega == 0.0
        assert_allclose(b.omega[rigid], 0.0, rtol=0, atol=0)
        tol = 8.0 * np.maximum(a.round_off, b.round_off)[~rigid]
        assert np.all(np.abs(b.omega[~rigid] / a.omega[~rigid] - 1.0) <= tol), plane
        assert_allclose(b.shapes[~rigid], a.shapes[~rigid], rtol=0, atol=1e3 * float(np.max(tol)))
    if dense.in_plane_coriolis is not None:
        a, b = np.asarray(dense.in_plane_coriolis), np.asarray(sparse.in_plane_coriolis)
        rigid = a == 0.0
        assert_allclose(b[rigid], 0.0, rtol=0, atol=0)
        tol = 8.0 * np.maximum(dense.coriolis_round_off, sparse.coriolis_round_off)[~rigid]
        assert np.all(np.abs(b[~rigid] / a[~rigid] - 1.0) <= tol)
    # Newton's tolerance: 1e-12 of the axial displacement (fem_tether.fem.statics)
    scale = float(np.max(dense.equilibrium.tension))
    assert_allclose(
        sparse.equilibrium.tension, dense.equilibrium.tension, rtol=0, atol=1e-10 * scale
    )


def test_a_20k_dof_taut_string_matches_its_exact_frequencies():
    """Linear elements, consistent mass, fixed ends: the discrete modes are sines with
    omega_h^2 = (6 c^2/h^2)(1 - cos t)/(2 + cos t), t = n pi/N (exact for the discrete
    problem), c^2 = T/(rho (1 + T/EA)); against the continuum, the dispersion error
    (n pi h/L)^2/24 to leading order."""
    case = load_case(cases_dir() / "taut-string.toml")
    elements = 20_000
    solution = solve_modal(case, elements=elements, order=1, n_modes=5)
    assert solution.dofs == elements - 1 > MAX_DENSE_NODES
    t, rho, ea, length = (
        case.tension.value,
        case.tether.mass_per_length,
        case.tether.axial_stiffness,
        case.tether.length,
    )
    n = np.arange(1, 6)
    c2 = t / (rho * (1.0 + t / ea))
    h = length / elements
    theta = n * np.pi / elements
    discrete = np.sqrt(6.0 * c2 / h**2 * (1 - np.cos(theta)) / (2 + np.cos(theta)))
    continuum = exact.taut_string_omega(n, length, t, rho, ea)
    for plane in PLANES:
        modes = getattr(solution, plane)
        round_off = 8.0 * modes.round_off
        assert np.all(np.abs(modes.omega / discrete - 1.0) <= round_off), plane
        dispersion = (n * np.pi * h / length) ** 2 / 24.0
        error = modes.omega / continuum - 1.0
        assert np.all(np.abs(error - dispersion) <= 0.01 * dispersion + round_off), plane


def test_beams_and_fluid_lines_above_the_dense_limit_are_refused(tmp_path):
    text = (cases_dir() / "taut-string.toml").read_text(encoding="utf-8")
    text = text.replace("[tether]\n", "[tether]\nbending_stiffness = 1.0\n")
    path = tmp_path / "beam.toml"
    path.write_text(
        text + f"\n[solver]\nelements = {MAX_DENSE_NODES}\norder = 1\n", encoding="utf-8"
    )
    with pytest.raises(CaseError, match="for a beam .* at most 2049"):
        load_case(path)


def test_the_solve_reports_its_phases():
    case = load_case(cases_dir() / "rotating-mass-ratio-1p0.toml")
    for sparse in (False, True):
        timing = solve_modal(case, elements=8, order=4, n_modes=3, sparse=sparse).timing
        assert set(timing) == {"statics", "fem", "fem_coriolis", "total"}
        assert all(v > 0.0 for v in timing.values())
        assert timing["statics"] + timing["fem"] + timing["fem_coriolis"] <= timing["total"]
