"""Geometric nonlinearity of the cable statics: large deflection under a point load.

A taut cable between supports D apart carries a transverse dead load P at s = a. The
exact answer is two straight, uniformly stretched segments; their geometry is solved
here independently (scipy fsolve on the two-segment equilibrium), and the Newton FEM
must reproduce it (a straight segment is exact in the FEM, so to round-off).
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.optimize import fsolve

from fem_tether.fem.bodyforce import CentrifugalField, NoBodyForce, OrbitalField
from fem_tether.fem.mesh import uniform_mesh
from fem_tether.fem.statics import CableModel, residual_and_tangent, solve_statics

LENGTH, EA, PRETENSION, LOAD = 100.0, 1.0e4, 50.0, 400.0
SPAN = LENGTH * (1.0 + PRETENSION / EA)


def _two_segments(a: float) -> tuple[np.ndarray, float, float]:
    """Exact loaded-point position and segment tensions."""

    def residual(z):
        x, y = z
        l1, l2 = np.hypot(x, y), np.hypot(SPAN - x, y)
        t1, t2 = EA * (l1 / a - 1.0), EA * (l2 / (LENGTH - a) - 1.0)
        force = -t1 * np.array([x, y]) / l1 + t2 * np.array([SPAN - x, -y]) / l2
        return force + np.array([0.0, LOAD])

    x, y = fsolve(residual, [a, 0.1 * LENGTH], xtol=1e-14)
    assert np.max(np.abs(residual([x, y]))) < 1e-9 * LOAD
    l1, l2 = np.hypot(x, y), np.hypot(SPAN - x, y)
    return np.array([x, y]), EA * (l1 / a - 1.0), EA * (l2 / (LENGTH - a) - 1.0)


def _frame(dim: int, angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    frame = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return frame[:dim, :dim]


@pytest.mark.parametrize("dim,angle", [(2, 0.0), (3, 0.0), (3, 0.8)])
def test_point_load_two_straight_segments(dim, angle):
    elements, order, load_element = 10, 3, 3
    mesh = uniform_mesh(LENGTH, elements, order)
    node = load_element * order
    a = mesh.nodes[node]
    frame = _frame(dim, angle)
    held = np.zeros((mesh.n_nodes, dim), dtype=bool)
    held[[0, -1], :] = True
    prescribed = np.zeros((mesh.n_nodes, dim))
    prescribed[-1, 0] = SPAN - LENGTH
    model = CableModel(mesh=mesh, frame=frame, origin=np.zeros(dim), axial_stiffness=EA,
                       mass_per_length=1.0, field=NoBodyForce(), held=held,
                       prescribed=prescribed, dead_loads=((node, LOAD * frame[:, 1]),))
    start = np.zeros((mesh.n_nodes, dim))
    start[:, 0] = mesh.nodes * PRETENSION / EA  # pretensioned straight start
    solution = solve_statics(model, start)
    point, t1, t2 = _two_segments(a)
    loaded = np.array([a, 0.0]) + solution.local_displacement[node, :2]
    assert_allclose(loaded, point, rtol=1e-10, atol=1e-10 * LENGTH)
    assert point[1] > 0.05 * LENGTH  # really a large deflection
    tension = solution.state.tension
    assert_allclose(tension[:load_element], t1, rtol=1e-9)
    assert_allclose(tension[load_element:], t2, rtol=1e-9)
    # a linear (small deflection) theory would give y = P a (L - a) / (T0 L): far off
    assert abs(LOAD * a * (LENGTH - a) / (PRETENSION * LENGTH) / point[1] - 1.0) > 0.5
    if dim == 3:
        assert_allclose(solution.local_displacement[:, 2], 0.0, atol=1e-12)
    # reactions balance the load
    assert_allclose(solution.reactions[[0, -1], 1].sum(), -LOAD, rtol=1e-10)


@pytest.mark.parametrize("field", [CentrifugalField(0.3), OrbitalField(3.986e14, 1.1e-3)],
                         ids=["centrifugal", "orbital"])
def test_tangent_is_the_derivative_of_the_residual(field):
    """Material + geometric + load stiffness = d(residual)/du (central differences)."""
    mesh = uniform_mesh(50.0, 2, 3)
    frame = _frame(3, 0.4)
    origin = np.zeros(3) if isinstance(field, CentrifugalField) else 6.8e6 * frame[:, 0]
    n = mesh.n_nodes
    model = CableModel(mesh=mesh, frame=frame, origin=origin, axial_stiffness=1e5,
                       mass_per_length=0.7, field=field, held=np.zeros((n, 3), dtype=bool),
                       prescribed=np.zeros((n, 3)), point_masses=((n - 1, 3.0),))
    rng = np.random.default_rng(1)
    u = rng.normal(scale=0.5, size=(n, 3))
    _, tangent, _ = residual_and_tangent(model, u)
    local = tangent.reshape(3 * n, 3 * n)
    h = 1e-5
    numeric = np.empty_like(local)
    for j in range(3 * n):
        du = np.zeros(3 * n)
        du[j] = h
        step = (du.reshape(n, 3) @ frame.T)  # local direction j in global components
        plus, _, _ = residual_and_tangent(model, u + step)
        minus, _, _ = residual_and_tangent(model, u - step)
        numeric[:, j] = ((plus - minus) @ frame).ravel() / (2 * h)
    assert_allclose(local, numeric, rtol=1e-6, atol=1e-6 * np.max(np.abs(local)))
    # conservative loads: symmetric tangent
    assert_allclose(local, local.T, atol=1e-9 * np.max(np.abs(local)))


def test_load_stiffness_gives_contract_transverse_stiffness():
    """Gradient of the orbital field on the radial line: q_in = GM/r^3 - Omega^2,
    q_out = GM/r^3, and axial -(2 GM/r^3 + Omega^2) (tidal stretching)."""
    gm, rate, r = 3.986004418e14, 1.1e-3, 6.9e6
    gradient = OrbitalField(gm, rate).gradient(np.array([[r, 0.0, 0.0]]))[0]
    assert_allclose(-gradient[1, 1], gm / r**3 - rate**2, rtol=1e-13)
    assert_allclose(-gradient[2, 2], gm / r**3, rtol=1e-13)
    assert_allclose(gradient[0, 0], 2 * gm / r**3 + rate**2, rtol=1e-13)
    centrifugal = CentrifugalField(0.2).gradient(np.array([[3.0, 4.0, 0.0]]))[0]
    assert_allclose(centrifugal, np.diag([0.04, 0.04, 0.0]), atol=1e-17)
