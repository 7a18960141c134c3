"""A non-uniform tether (sections, tapers, point masses) under a uniform tension on Exudyn
ANCF cables: per-element properties and mass points (:func:`build_sectioned`).

The contract's stretched convention of :func:`~fem_tether.exudyn_models.cable.cable_map`,
applied element by element: element i spans [s_i, s_i+1] of the unstretched tether, with
e_i = T / EA_i its stretch under the tension T; its reference length is (1 + e_i) l_i,
its mass per reference length rho_i / (1 + e_i), its axial stiffness EA_i (1 + e_i),
its reference strain -e_i / (1 + e_i) and its bending stiffness EI_i (1 + e_i)^3. The
straight reference line then carries exactly the tension T in every element (an EA jump
between sections included), so no static solve is needed. rho_i is the element's mean
density (the midpoint value of a linear taper); the remainder rho(s) - rho_i within the
element enters as the consistent mass of one ``ObjectGenericODE2``
(:func:`~fem_tether.exudyn_models.engine.hermite_density_correction`: the means alone
converge at order 2, measured 9e-5 on mode 1 of the two-section string at 36 elements).
Element boundaries sit at every section end and point mass (the FEM's aligned mesh,
:func:`fem_tether.fem.setup._aligned_boundaries`); each point mass is an
``ObjectMassPoint2D`` (3-D: ``ObjectMassPoint``) on its node's position coordinates.

A point mass kinks the string (its slope jumps by M omega^2 w / p), which the C1 cable
(one slope per node) cannot represent: with one shared node the frequencies converge at
order 1 only (measured: a 50 kg climber on a 1 km string, 4.7e-4 and 2.3e-4 at 36 and 72
elements). So the node at a point mass is doubled: the element on its right starts on a
twin node with its own slope, whose position coordinates are tied to the node's by
``CoordinateConstraint`` s (the order 6 of the cable is kept).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fem_tether.errors import SolveError
from fem_tether.exudyn_models.engine import hermite_density_correction, quiet
from fem_tether.model import Case
from fem_tether.profile import axial_stiffness_at, bending_stiffness_at, mass_per_length_at

__all__ = ["SectionedMesh", "sectioned_mesh", "build_sectioned"]


@dataclass(frozen=True)
class SectionedMesh:
    """Per-element Exudyn data of a non-uniform tether under a uniform tension.

    Parameters
    ----------
    s : ndarray [m]
        Node positions along the unstretched tether (element boundaries).
    x : ndarray [m]
        Node positions along the straight stretched reference line.
    mass_per_length : ndarray [kg/m]
        ``massPerLength`` of each element (per reference length).
    axial_stiffness : ndarray [N]
        ``axialStiffness`` of each element.
    reference_axial_strain : ndarray [-]
        ``referenceAxialStrain`` of each element.
    bending_stiffness : ndarray [N m^2]
    point_masses : tuple of (int, float)
        (node index, mass [kg]) of each point mass.
    """

    s: np.ndarray
    x: np.ndarray
    mass_per_length: np.ndarray
    axial_stiffness: np.ndarray
    reference_axial_strain: np.ndarray
    bending_stiffness: np.ndarray
    point_masses: tuple


def sectioned_mesh(case: Case, elements: int) -> SectionedMesh:
    """Element data of a non-uniform tether held at both ends under ``tension.value``.

    Parameters
    ----------
    case : Case
        ``tension.model == "uniform"``, ``boundary == "fixed"``.
    elements : int
        Target number of elements (shared out by wave travel time, at least one per
        piece between breakpoints).
    Returns
    -------
    SectionedMesh
    """
    from fem_tether.fem.setup import _aligned_boundaries

    tether, model = case.tether, case.tension
    if model.model != "uniform" or model.boundary != "fixed":
        raise SolveError(
            "the sectioned Exudyn cable needs a uniform tension with both ends "
            f"held, got tension.model = {model.model!r}, boundary = "
            f"{model.boundary!r}"
        )
    tension = float(model.value)
    s = _aligned_boundaries(tether, elements)
    mid = 0.5 * (s[:-1] + s[1:])
    lengths = np.diff(s)
    # linear rho and EA within a section: the midpoint value is the element mean
    rho = mass_per_length_at(tether, mid)
    ea = axial_stiffness_at(tether, mid)
    ei = bending_stiffness_at(tether, mid)
    e = tension / ea
    x = np.concatenate([[0.0], np.cumsum((1.0 + e) * lengths)])
    masses = []
    for pm in tether.point_masses:
        node = int(np.argmin(np.abs(s - pm.position)))
        if abs(s[node] - pm.position) > 1e-12 * tether.length:
            raise SolveError(f"point mass at s = {pm.position} m is not on a mesh node")
        masses.append((node, float(pm.mass)))
    return SectionedMesh(
        s, x, rho / (1.0 + e), ea * (1.0 + e), -e / (1.0 + e), ei * (1.0 + e) ** 3, tuple(masses)
    )


def build_sectioned(case: Case, elements: int, dim: int):
    """Assembled Exudyn model of a non-uniform tether held at both ends.

    Parameters
    ----------
    case : Case
    elements : int
        Target number of elements (see :func:`sectioned_mesh`).
    dim : {2, 3}
    Returns
    -------
    CableModel
    """
    import exudyn as exu
    from exudyn.itemInterface import (
        CoordinateConstraint,
        MarkerNodeCoordinate,
        NodePoint2DSlope1,
        NodePointGround,
        NodePointSlope1,
        ObjectANCFCable,
        ObjectANCFCable2D,
        ObjectGenericODE2,
        ObjectMassPoint,
        ObjectMassPoint2D,
    )

    from fem_tether.exudyn_models.cable import CableModel

    mesh = sectioned_mesh(case, elements)
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    ground = mbs.AddNode(NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    m_ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))

    def add_node(xi):
        if dim == 2:
            return mbs.AddNode(NodePoint2DSlope1(referenceCoordinates=[xi, 0.0, 1.0, 0.0]))
        return mbs.AddNode(NodePointSlope1(referenceCoordinates=[xi, 0.0, 0.0, 1.0, 0.0, 0.0]))

    nodes = [add_node(xi) for xi in mesh.x]
    twins = {}
    for index, _ in mesh.point_masses:
        twin = add_node(mesh.x[index])
        twins[nodes[index]] = twin
        for coordinate in range(dim):
            markers = [
                mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n, coordinate=coordinate))
                for n in (nodes[index], twin)
            ]
            mbs.AddObject(CoordinateConstraint(markerNumbers=markers))
    cable = ObjectANCFCable2D if dim == 2 else ObjectANCFCable
    for i in range(len(nodes) - 1):
        mbs.AddObject(
            cable(
                length=float(mesh.x[i + 1] - mesh.x[i]),
                massPerLength=float(mesh.mass_per_length[i]),
                bendingStiffness=float(mesh.bending_stiffness[i]),
                axialStiffness=float(mesh.axial_stiffness[i]),
                referenceAxialStrain=float(mesh.reference_axial_strain[i]),
                nodeNumbers=[twins.get(nodes[i], nodes[i]), nodes[i + 1]],
            )
        )
    # the tapers' within-element density (the cables hold the element means), as the
    # consistent mass of one ObjectGenericODE2 on the cable coordinates
    all_nodes = nodes + list(twins.values())
    order = {n: j for j, n in enumerate(all_nodes)}
    per = 2 * dim
    extra = np.zeros((per * len(all_nodes), per * len(all_nodes)))
    for i in range(len(nodes) - 1):
        a, le = float(mesh.s[i]), float(mesh.s[i + 1] - mesh.s[i])
        stretch = float((mesh.x[i + 1] - mesh.x[i]) / le)
        c = hermite_density_correction(
            float(mesh.x[i + 1] - mesh.x[i]),
            lambda xi, a=a, le=le, st=stretch, mean=float(mesh.mass_per_length[i]): (
                mass_per_length_at(case.tether, a + xi * le) / st - mean
            ),
        )
        left, right = order[twins.get(nodes[i], nodes[i])], order[nodes[i + 1]]
        dofs = [left * per, left * per + dim, right * per, right * per + dim]
        for k in range(dim):
            extra[np.ix_([d + k for d in dofs], [d + k for d in dofs])] += c
    if np.any(extra):
        zero = np.zeros_like(extra)
        mbs.AddObject(
            ObjectGenericODE2(
                nodeNumbers=all_nodes, massMatrix=extra, stiffnessMatrix=zero, dampingMatrix=zero
            )
        )
    point = ObjectMassPoint2D if dim == 2 else ObjectMassPoint
    for node, mass in mesh.point_masses:
        mbs.AddObject(point(mass=mass, nodeNumber=nodes[node]))
    constrained = []
    for node in (nodes[0], nodes[-1]):
        for coordinate in range(dim):
            marker = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=coordinate))
            mbs.AddObject(CoordinateConstraint(markerNumbers=[m_ground, marker]))
            constrained.append((node, coordinate))
    with quiet():
        mbs.Assemble()
    return CableModel(sc, mbs, nodes, dim, None, constrained, mesh.s, twins)
