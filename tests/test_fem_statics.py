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
    model = CableModel(
        mesh=mesh,
        frame=frame,
        origin=np.zeros(dim),
        axial_stiffness=EA,
        mass_per_length=1.0,
        field=NoBodyForce(),
        held=held,
        prescribed=prescribed,
        dead_loads=((node, LOAD * frame[:, 1]),),
    )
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


def _tangent_model(field, origin_radius=0.0):
    mesh = uniform_mesh(50.0, 2, 3)
    frame = _frame(3, 0.4)
    n = mesh.n_nodes
    return CableModel(
        mesh=mesh,
        frame=frame,
        origin=origin_radius * frame[:, 0],
        axial_stiffness=1e5,
        mass_per_length=0.7,
        field=field,
        held=np.zeros((n, 3), dtype=bool),
        prescribed=np.zeros((n, 3)),
        point_masses=((n - 1, 3.0),),
    )


def _numeric_tangent(model, u, h, part=None):
    """Central differences of the residual (or of residual(model) - residual(part)) in
    the local directions, as (3n, 3n)."""
    n = model.mesh.n_nodes
    frame = model.frame

    def f(v):
        r, _, _ = residual_and_tangent(model, v)
        if part is not None:
            r = r - residual_and_tangent(part, v)[0]
        return r @ frame

    numeric = np.empty((3 * n, 3 * n))
    for j in range(3 * n):
        du = np.zeros(3 * n)
        du[j] = h
        step = du.reshape(n, 3) @ frame.T  # local direction j in global components
        numeric[:, j] = (f(u + step) - f(u - step)).ravel() / (2 * h)
    return numeric


def _blocks(matrix, n):
    """Local-direction blocks (axial, normal, binormal) x (axial, normal, binormal)."""
    m = matrix.reshape(n, 3, n, 3)
    return {(a, b): m[:, a, :, b] for a in range(3) for b in range(3)}


@pytest.mark.parametrize(
    "field,radius",
    [(CentrifugalField(0.3), 0.0), (OrbitalField(3.986e14, 1.1e-3), 6.8e6)],
    ids=["centrifugal", "orbital"],
)
def test_tangent_is_the_derivative_of_the_residual(field, radius):
    """Material + geometric + load stiffness = d(residual)/du (central differences), each
    part and each local block relative to its own size: the load stiffness of an orbit
    (~rho GM/r^3 ~ 1e-6 N/m per metre) is 1e11 x smaller than EA/L and would vanish in a
    test relative to the whole tangent."""
    model = _tangent_model(field, radius)
    elastic = _tangent_model(NoBodyForce(), radius)
    n = model.mesh.n_nodes
    rng = np.random.default_rng(1)
    u = rng.normal(scale=0.5, size=(n, 3))
    _, tangent, _ = residual_and_tangent(model, u)
    _, elastic_tangent, _ = residual_and_tangent(elastic, u)
    load = (tangent - elastic_tangent).reshape(3 * n, 3 * n)
    # elastic part: the strain is O(1e-2), so steps of 1e-5 m resolve it to ~1e-7
    numeric_elastic = _numeric_tangent(elastic, u, 1e-5)
    # load part alone (internal forces cancel exactly): smooth on the scale of r, step 1 m
    numeric_load = _numeric_tangent(model, u, 1.0 if radius else 1e-3, part=elastic)
    for (a, b), block in _blocks(elastic_tangent.reshape(3 * n, 3 * n), n).items():
        ref = _blocks(numeric_elastic, n)[(a, b)]
        assert_allclose(
            block,
            ref,
            rtol=0,
            atol=1e-6 * max(np.max(np.abs(ref)), 1e-300) + 1e-9 * np.max(np.abs(numeric_elastic)),
        )
    load_blocks, numeric_blocks = _blocks(load, n), _blocks(numeric_load, n)
    size = np.max(np.abs(numeric_load))
    assert size > 0.0
    for key, block in load_blocks.items():
        ref = numeric_blocks[key]
        assert_allclose(block, ref, rtol=0, atol=1e-7 * size + 1e-7 * np.max(np.abs(ref)))
    # the diagonal blocks carry what the contract's q is made of: each is non-trivial
    for key in ((0, 0), (1, 1)) + (((2, 2),) if radius else ()):
        assert np.max(np.abs(numeric_blocks[key])) > 1e-3 * size
    # conservative loads: symmetric tangent, also the load part on its own scale
    assert_allclose(load, load.T, atol=1e-12 * size)
    local = tangent.reshape(3 * n, 3 * n)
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


@pytest.mark.parametrize(
    "name",
    ["rotating-mass-ratio-1p0", "taut-string", "two-section-taut-string", "rotating-free-tip"],
)
def test_reused_final_evaluation_equals_a_fresh_one(name):
    """Issue 14: when Newton's last step is round-off of u (<= FINAL_STEP_ULPS eps of its
    scale), solve_statics returns the last evaluation's tangent and state, the reactions
    advanced by r + K du, instead of assembling again. A priori, such a step moves u' by
    at most delta = FINAL_STEP_ULPS eps max|u_axial| Lambda (Lambda = max_q sum_a |dN_a/ds|),
    so the tension by <= EA delta, the transverse tangent by <= EA delta max_e sum_q w N'N'
    and a nodal force by <= EA delta max_a int |N'_a| ds (plus the assembly's own round-off,
    far below): a fresh evaluation must agree within these."""
    from fem_tether.cases import load_case
    from fem_tether.fem.setup import fem_problem
    from fem_tether.fem.statics import FINAL_STEP_ULPS
    from fem_tether.resources import cases_dir

    problem = fem_problem(load_case(cases_dir() / f"{name}.toml"))
    model = problem.setup.model
    reused = solve_statics(model, problem.start)
    fresh = solve_statics(model, problem.start, reuse_final=False)
    mesh = model.mesh
    ea = float(np.max(model.axial_stiffness))
    u_axial = float(np.max(np.abs(fresh.local_displacement[:, 0])))
    spread = float(np.max(np.abs(mesh.shape_gradient).sum(axis=-1)))  # Lambda [1/m]
    delta = FINAL_STEP_ULPS * np.finfo(float).eps * u_axial * spread  # bound of |du'|
    assert_allclose(reused.displacement, fresh.displacement, rtol=0.0, atol=0.0)
    assert reused.iterations == fresh.iterations
    assert_allclose(reused.state.tension, fresh.state.tension, rtol=0.0, atol=ea * delta)
    table = float(np.max(np.abs(mesh.stiffness_table).sum(axis=-1)))  # [1/m]
    transverse = (slice(None), slice(1, None), slice(None), slice(1, None))
    assert_allclose(
        reused.tangent[transverse], fresh.tangent[transverse], rtol=0.0, atol=ea * delta * table
    )
    nodal = float(np.max(np.abs(mesh.shape_gradient * mesh.quadrature_weights[..., None]).sum(1)))
    assert_allclose(reused.reactions, fresh.reactions, rtol=0.0, atol=ea * delta * nodal)
    # advanced by its own tangent, the residual at the free DOFs is the linear solve's
    # round-off (a fresh one is ~1e2 eps T; not advanced it would be K du, ~1e3 eps T)
    free = ~model.held
    tension = float(np.max(fresh.state.tension))
    assert np.max(np.abs(reused.reactions[free])) <= 64.0 * np.finfo(float).eps * tension


def test_a_last_step_above_round_off_is_assembled_again():
    """A start 3e-13 off (relative) converges in one step (below Newton's rtol 1e-12) that
    is far above FINAL_STEP_ULPS eps: the final state must be a fresh evaluation."""
    from fem_tether.cases import load_case
    from fem_tether.fem.setup import fem_problem
    from fem_tether.resources import cases_dir

    problem = fem_problem(load_case(cases_dir() / "rotating-mass-ratio-1p0.toml"))
    start = problem.start.copy()
    start[:, 0] *= 1.0 + 3e-13
    model = problem.setup.model
    reused = solve_statics(model, start)
    fresh = solve_statics(model, start, reuse_final=False)
    assert reused.iterations == fresh.iterations == 1
    assert np.array_equal(reused.tangent, fresh.tangent)
    assert np.array_equal(reused.reactions, fresh.reactions)
    assert np.array_equal(reused.state.tension, fresh.state.tension)
