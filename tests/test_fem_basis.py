"""Lagrange/GLL basis, quadrature and mesh interpolation of the cable FEM."""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from fem_tether.fem.basis import gll_nodes, lagrange_basis, reference_element
from fem_tether.fem.mesh import uniform_mesh


@pytest.mark.parametrize("order", [1, 2, 5, 8, 12])
def test_gll_nodes_are_roots_of_legendre_derivative(order):
    nodes = gll_nodes(order)
    assert nodes.size == order + 1
    assert_allclose(nodes[[0, -1]], [-1.0, 1.0], rtol=0, atol=0)
    if order > 1:
        coefficients = np.zeros(order + 1)
        coefficients[-1] = 1.0
        derivative = np.polynomial.legendre.legder(coefficients)
        assert_allclose(
            np.polynomial.legendre.legval(nodes[1:-1], derivative), 0.0, atol=1e-12 * order**2
        )
    # symmetric about 0
    assert_allclose(nodes, -nodes[::-1], atol=1e-15)


@pytest.mark.parametrize("order", [1, 3, 6, 9])
def test_lagrange_basis_reproduces_polynomials_and_derivatives(order):
    nodes = gll_nodes(order)
    xi = np.linspace(-1.0, 1.0, 17)
    values, derivatives = lagrange_basis(nodes, xi)
    assert_allclose(values.sum(axis=1), 1.0, rtol=0, atol=1e-13)
    poly = np.polynomial.Polynomial(np.arange(1.0, order + 2.0))  # degree p
    assert_allclose(values @ poly(nodes), poly(xi), rtol=1e-12, atol=1e-12)
    assert_allclose(derivatives @ poly(nodes), poly.deriv()(xi), rtol=1e-11, atol=1e-11)
    # Kronecker property at the nodes
    at_nodes, _ = lagrange_basis(nodes, nodes)
    assert_allclose(at_nodes, np.eye(order + 1), atol=1e-13)


def test_gauss_rule_integrates_mass_integrand_exactly():
    ref = reference_element(6)
    # int_{-1}^{1} xi^{2p} dxi = 2 / (2p + 1) is degree 2p: exact with p + 2 points
    assert_allclose(ref.weights @ ref.xi**12, 2.0 / 13.0, rtol=1e-14)


def test_mesh_interpolation_of_smooth_function_converges_spectrally():
    length = 3.0
    stations = np.linspace(0.0, length, 41)
    errors = []
    for elements in (2, 4):
        mesh = uniform_mesh(length, elements, 6)
        f = np.sin(mesh.nodes)
        errors.append(np.max(np.abs(mesh.interpolation(stations) @ f - np.sin(stations))))
        slope = mesh.interpolation(stations, derivative=True) @ f
        assert_allclose(slope, np.cos(stations), atol=1e-4)
    # interpolation error ~ h^(p+1) = h^7: halving h gains ~2^7
    assert errors[0] / errors[1] > 2.0**6


def test_graded_boundaries_refine_towards_the_end():
    from fem_tether.fem.mesh import graded_boundaries, mesh_from_boundaries

    b = graded_boundaries(100.0, 5, (None, 1.0))
    assert b[0] == 0.0 and b[-1] == 100.0
    assert np.all(np.diff(b) > 0)
    assert_allclose(100.0 - b[-2], 1.0, rtol=1e-14)  # first layer element
    steps = np.diff(b)[::-1]
    assert_allclose(steps[:4], [1.0, 1.0, 2.0, 4.0], rtol=1e-12)
    # interpolation stays exact for polynomials of degree p on the graded mesh
    mesh = mesh_from_boundaries(b, 4)
    s = np.linspace(0.0, 100.0, 57)
    f = (mesh.nodes / 100.0) ** 4
    assert_allclose(mesh.interpolation(s) @ f, (s / 100.0) ** 4, atol=1e-13)
    assert_allclose(
        mesh.interpolation(s, derivative=True) @ f, 4 * s**3 / 100.0**4, rtol=1e-10, atol=1e-15
    )


def test_a_mesh_is_built_once_and_its_tables_are_read_only():
    """Same boundaries and order: the same Mesh object (its Gauss tables computed once);
    the shared arrays cannot be written by a caller."""
    from fem_tether.fem.mesh import mesh_from_boundaries

    first = mesh_from_boundaries(np.array([0.0, 1.0, 3.0]), 4)
    again = mesh_from_boundaries([0.0, 1.0, 3.0], 4)
    assert again is first
    assert mesh_from_boundaries([0.0, 1.0, 3.0], 5) is not first
    for table in (first.stiffness_table, first.mass_table, first.nodes, first.boundaries):
        with pytest.raises(ValueError):
            table[0] = 1.0
    # the mass table sums to the element lengths: int N_a N_b over the element = h_e
    assert_allclose(first.mass_table.sum(axis=(1, 2)), [1.0, 2.0], rtol=1e-14)
