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
``CoordinateConstraint`` s (the order 6 of the cable is kept). On a beam (EI > 0 on a
side of the mass) the slope is continuous and the node is shared (:func:`kinks`).
:func:`simulate_sectioned` releases the model from string shapes and records a station.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fem_tether.errors import SolveError
from fem_tether.exudyn_models.engine import hermite_density_correction, quiet
from fem_tether.model import Case
from fem_tether.profile import axial_stiffness_at, bending_stiffness_at, mass_per_length_at

__all__ = [
    "SectionedMesh",
    "build_sectioned",
    "kinks",
    "sectioned_mesh",
    "simulate_sectioned",
    "tie_twin",
]


def kinks(tether, position: float) -> bool:
    """Whether the line may kink at a point mass at ``position`` [m]: a string (EI = 0 on
    both sides) does, its slope jumping by M omega^2 w / p, so the node is doubled; a beam
    (EI > 0 on either side) keeps its slope continuous (the bending moment is carried
    through the mass), so its node is shared."""
    tiny = 1e-9 * tether.length
    sides = np.clip([position - tiny, position + tiny], 0.0, tether.length)
    return bool(np.all(bending_stiffness_at(tether, sides) == 0.0))


def tie_twin(mbs, node: int, twin: int, dim: int) -> None:
    """Tie a twin node's position to its node's, so that the line may kink there.

    A doubled node where the slope may jump (a point mass on a string, a point force):
    one ``CoordinateConstraint`` per position coordinate makes the two share their
    position [m], while each keeps its own slope [-] (the element on the right starts on
    the twin).

    Parameters
    ----------
    mbs : exudyn MainSystem
    node, twin : int
        Exudyn node numbers (slope nodes of the same reference position).
    dim : {2, 3}
        Position coordinates per node (2: planar cable nodes).
    """
    from exudyn.itemInterface import CoordinateConstraint, MarkerNodeCoordinate

    for coordinate in range(dim):
        markers = [
            mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=n, coordinate=coordinate))
            for n in (node, twin)
        ]
        mbs.AddObject(CoordinateConstraint(markerNumbers=markers))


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
    for pm in tether.point_masses:  # (node, mass)
        node = int(np.argmin(np.abs(s - pm.position)))
        if abs(s[node] - pm.position) > 1e-12 * tether.length:
            raise SolveError(f"point mass at s = {pm.position} m is not on a mesh node")
        masses.append((node, float(pm.mass)))
    return SectionedMesh(
        s, x, rho / (1.0 + e), ea * (1.0 + e), -e / (1.0 + e), ei * (1.0 + e) ** 3, tuple(masses)
    )


def build_sectioned(
    case: Case, elements: int, dim: int, *, amplitude: float = 0.0, n_shape: int = 3
):
    """Assembled Exudyn model of a non-uniform tether held at both ends.

    Parameters
    ----------
    case : Case
    elements : int
        Target number of elements (see :func:`sectioned_mesh`).
    dim : {2, 3}
    amplitude : float [m]
        Initial in-plane deflection a/n sum_k sin(k pi x/X), k = 1..``n_shape``, along
        the stretched reference line x in [0, X] (released at rest; 0: the equilibrium).
    n_shape : int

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

    span = float(mesh.x[-1])
    waves = np.arange(1, n_shape + 1) * np.pi / span

    def add_node(xi):
        # a smooth shape in x: a twin (the same x) starts with its primary's slope
        y = amplitude * float(np.sum(np.sin(waves * xi))) / n_shape
        dy = amplitude * float(np.sum(waves * np.cos(waves * xi))) / n_shape
        if dim == 2:
            return mbs.AddNode(
                NodePoint2DSlope1(
                    referenceCoordinates=[xi, 0.0, 1.0, 0.0], initialCoordinates=[0.0, y, 0.0, dy]
                )
            )
        return mbs.AddNode(
            NodePointSlope1(
                referenceCoordinates=[xi, 0.0, 0.0, 1.0, 0.0, 0.0],
                initialCoordinates=[0.0, y, 0.0, 0.0, dy, 0.0],
            )
        )

    nodes = [add_node(xi) for xi in mesh.x]
    twins = {}
    for index, _ in mesh.point_masses:
        if not kinks(case.tether, float(mesh.s[index])):
            continue  # a beam: slope continuous at the mass, one shared C1 node
        twin = add_node(mesh.x[index])
        twins[nodes[index]] = twin
        tie_twin(mbs, nodes[index], twin, dim)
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
    # consistent mass of one small ObjectGenericODE2 per element (on its two nodes: the
    # system stays sparse)
    per = 2 * dim
    dofs = np.array([0, dim, 2 * dim, 3 * dim])  # (w0, w0', w1, w1') -> Exudyn order
    zero = np.zeros((2 * per, 2 * per))
    for i in range(len(nodes) - 1):
        a, le = float(mesh.s[i]), float(mesh.s[i + 1] - mesh.s[i])
        stretch = float((mesh.x[i + 1] - mesh.x[i]) / le)
        c = hermite_density_correction(
            float(mesh.x[i + 1] - mesh.x[i]),
            lambda xi, a=a, le=le, st=stretch, mean=float(mesh.mass_per_length[i]): (
                mass_per_length_at(case.tether, a + xi * le) / st - mean
            ),
        )
        if not np.any(c):
            continue
        block = np.zeros((2 * per, 2 * per))
        for k in range(dim):
            block[np.ix_(dofs + k, dofs + k)] = c
        mbs.AddObject(
            ObjectGenericODE2(
                nodeNumbers=[twins.get(nodes[i], nodes[i]), nodes[i + 1]],
                massMatrix=block,
                stiffnessMatrix=zero,
                dampingMatrix=zero,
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


def simulate_sectioned(
    case: Case,
    *,
    elements: int,
    step_size: float,
    duration: float,
    amplitude: float,
    station: float = 0.37,
    n_shape: int = 3,
    spectral_radius: float = 1.0,
):
    """Release a non-uniform tether held at both ends and record one station.

    The model of :func:`build_sectioned` (per-element cables, point masses on doubled
    nodes, the tapers' correction mass), started from ``amplitude`` times the first
    ``n_shape`` string shapes of the stretched line at rest (every low mode excited),
    integrated by generalized-alpha (``spectral_radius = 1``: the trapezoidal rule,
    whose period error of a linear oscillation is known exactly). Newton converges on
    its increments (:func:`~fem_tether.exudyn_models.engine.set_newton_increment_test`).

    Parameters
    ----------
    case : Case
        ``uniform`` tension, ``fixed``, with sections or point masses.
    elements : int
        Target number of elements (:func:`sectioned_mesh`).
    step_size : float [s]
        Rounded so that the record holds a whole number of steps.
    duration : float [s]
    amplitude : float [m]
    station : float [-]
        The recorded node is the one nearest this fraction of L (away from the nodes of
        the low modes).
    n_shape : int
    spectral_radius : float [-]

    Returns
    -------
    ExudynTransient
        ``midspan`` holds the in-plane displacement at the station (``s_station`` its
        unstretched position [m] is ``model.s[i]``); ``midspan_out`` zeros.
    """
    import exudyn as exu
    from exudyn.itemInterface import SensorNode

    from fem_tether.exudyn_models.engine import solve_dynamic
    from fem_tether.exudyn_models.transients import ExudynTransient

    model = build_sectioned(case, elements, 2, amplitude=amplitude, n_shape=n_shape)
    i_station = int(np.argmin(np.abs(model.s - station * case.tether.length)))
    sensor = model.mbs.AddSensor(
        SensorNode(
            nodeNumber=model.nodes[i_station],
            storeInternal=True,
            writeToFile=False,
            outputVariableType=exu.OutputVariableType.Displacement,
        )
    )
    n_steps = max(1, int(round(duration / step_size)))
    run = solve_dynamic(
        model.mbs,
        steps=n_steps,
        duration=duration,
        spectral_radius=spectral_radius,
        amplitude=amplitude,
        length=case.tether.length,
        what="Exudyn time integration of the sectioned tether",
        elements=len(model.s) - 1,
    )
    data = model.mbs.GetSensorStoredData(sensor)
    return ExudynTransient(
        data[:, 0],
        data[:, 2],
        np.zeros(data.shape[0]),
        run.step_size,
        len(model.s) - 1,
        run.wall,
        run.newton_tolerance,
    )
