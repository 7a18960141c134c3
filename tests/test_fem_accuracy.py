"""solver.tolerance: the a-priori mesh, its a-posteriori check, and the Newton start."""

from __future__ import annotations

import dataclasses
import subprocess
import sys

import numpy as np
import pytest
from numpy.testing import assert_allclose

from fem_tether.cases import load_case
from fem_tether.errors import CaseError
from fem_tether.exact import taut_string_omega
from fem_tether.fem import solve_modal, solve_to_tolerance
from fem_tether.fem.setup import fem_problem, initial_displacement
from fem_tether.fem.statics import solve_statics
from fem_tether.limits import DEFAULT_TOLERANCE
from fem_tether.resources import cases_dir

STRING = """
[case]
name = "string"
[tether]
length = 100.0
mass_per_length = 0.5
axial_stiffness = 1.0e6
[tension]
model = "uniform"
value = 100.0
"""


def _with_tolerance(case, tolerance):
    return dataclasses.replace(case, solver=dataclasses.replace(case.solver, tolerance=tolerance))


def _string_error(solution, case) -> float:
    n = np.arange(1, solution.in_plane.omega.size + 1)
    exact = taut_string_omega(
        n,
        case.tether.length,
        case.tension.value,
        case.tether.mass_per_length,
        case.tether.axial_stiffness,
    )
    return float(np.max(np.abs(solution.in_plane.omega / exact - 1.0)))


@pytest.mark.parametrize("tolerance", [1e-5, 1e-7, 1e-9])
def test_tolerance_is_met_and_estimated(tmp_path, tolerance):
    """Against the exact stretched string: the error is below the tolerance, and the
    a-posteriori estimate is within a factor 3 of the true error (E^-2p law; the
    errors here are far above round-off ~1e-13)."""
    path = tmp_path / "s.toml"
    path.write_text(STRING + f"\n[solver]\ntolerance = {tolerance!r}\n")
    case = load_case(path)
    solution = solve_to_tolerance(case)
    error = _string_error(solution, case)
    assert error <= tolerance
    estimate = solution.error_estimate["in_plane"]
    assert error / 3.0 <= estimate <= 3.0 * error


def test_looser_tolerance_takes_a_smaller_mesh(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(STRING)
    case = load_case(path)
    assert case.solver.tolerance == DEFAULT_TOLERANCE
    meshes = [solve_to_tolerance(_with_tolerance(case, t)).elements for t in (1e-6, 1e-8, 1e-10)]
    assert meshes[0] < meshes[1] < meshes[2]


def test_given_elements_override_the_tolerance(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(STRING + "\n[solver]\nelements = 3\norder = 6\ntolerance = 1e-4\n")
    solution = solve_to_tolerance(load_case(path))
    assert (solution.elements, solution.order) == (3, 6)
    assert solution.error_estimate is None


@pytest.mark.parametrize("value", ["0.0", "-1e-8", "0.01", "0.5", "true", '"tight"'])
def test_bad_tolerance_is_refused(tmp_path, value):
    path = tmp_path / "s.toml"
    path.write_text(STRING + f"\n[solver]\ntolerance = {value}\n")
    with pytest.raises(CaseError) as info:
        load_case(path)
    assert any("solver.tolerance" in m for m in info.value.messages)


def test_bad_tolerance_exits_2(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(STRING + "\n[solver]\ntolerance = 0.1\n")
    command = "import sys; from fem_tether.cli import main; sys.exit(main())"
    result = subprocess.run(
        [sys.executable, "-c", command, "check", str(path)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 2, result.stdout + result.stderr


def test_newton_starts_at_the_stretched_equilibrium():
    """The bar case: one Newton step from the spectrally resolved stretched solution, and
    the same equilibrium as from the inextensible start (to Newton's tolerance)."""
    case = load_case(cases_dir() / "rotating-mass-ratio-1p0.toml")
    problem = fem_problem(case)
    statics = solve_statics(problem.setup.model, problem.start)
    assert statics.iterations == 1
    plain = initial_displacement(case, problem.mesh, problem.setup.rate)
    other = solve_statics(problem.setup.model, plain)
    assert other.iterations >= 1
    scale = np.max(np.abs(other.local_displacement[:, 0]))
    assert_allclose(
        statics.local_displacement, other.local_displacement, rtol=0, atol=1e-11 * scale
    )


def test_default_tolerance_keeps_the_default_mesh():
    """At the default 1e-10 the mesh is the one the previous default used (0.75 per
    mode + 1 elements of order 8), so bundled results are unchanged."""
    case = load_case(cases_dir() / "rotating-mass-ratio-1p0.toml")
    solution = solve_modal(case)
    assert solution.elements >= int(np.ceil(0.75 * case.solver.modes + 1.0))
    checked = solve_to_tolerance(case)
    assert checked.elements == solution.elements
    assert_allclose(checked.in_plane.omega, solution.in_plane.omega, rtol=0, atol=0)
