"""Measured convergence order of the FEM eigenvalues: ~2p for Lagrange order p.

Rotating tether with end mass (non-uniform tension, centrifugal load stiffness), in-plane
mode 3, against the independent spectral continuum solution. Errors are kept above the
round-off floor (~1e-12) so the fitted slope is the discretisation's.
"""

from __future__ import annotations

import numpy as np
import pytest

from fem_tether.continuum import continuum_modes
from fem_tether.fem import solve_modal
from fem_tether.model import Case, RotatingTension, Solver, Tether

CASE = Case(
    name="convergence",
    tether=Tether(100.0, 0.5, 1.0e6),
    tension=RotatingTension(spin_rate=0.2, end_mass=50.0),
    solver=Solver(modes=3),
)
MESHES = {1: (16, 32, 64), 2: (12, 16, 24, 32), 3: (8, 12, 16, 24), 4: (6, 8, 12, 16)}


@pytest.fixture(scope="module")
def reference():
    return {
        plane: continuum_modes(CASE.tether, CASE.tension, plane, 3).omega
        for plane in ("in_plane", "out_of_plane")
    }


@pytest.mark.parametrize("order", sorted(MESHES))
@pytest.mark.parametrize("plane", ["in_plane", "out_of_plane"])
def test_eigenvalue_convergence_order_is_2p(order, plane, reference):
    elements = np.array(MESHES[order])
    errors = []
    for n in elements:
        omega = getattr(solve_modal(CASE, elements=int(n), order=order), plane).omega
        errors.append(abs(omega[2] / reference[plane][2] - 1.0))
    errors = np.array(errors)
    assert np.all(errors > 1e-11), f"below the fit range (round-off floor): {errors}"
    h = CASE.tether.length / elements
    rate = np.polyfit(np.log(h), np.log(errors), 1)[0]
    assert abs(rate - 2 * order) < 0.3, f"observed order {rate:.3f}, expected {2 * order}"
    assert errors[-1] < errors[0]
