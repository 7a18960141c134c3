"""A ``uniform`` case on Exudyn ANCF cables: the element data and the assembled model.

Two mappings of a ``uniform`` case onto the cable elements (:func:`cable_map`), both
with the tension exactly in place at the reference configuration, so no static
solve is needed:

``"contract"``
    The contract's stretched convention: s runs along the unstretched tether,
    the cable law is T = EA (|dr/ds| - 1), the supports are L (1 + T/EA) apart.
    The element reference configuration is the stretched line: reference length
    L (1 + e), mass per reference length rho / (1 + e), axial stiffness
    EA (1 + e), reference strain -e / (1 + e) with e = T/EA. In terms of s this
    is exactly the contract's line (see :func:`cable_map`).
``"galerkin"``
    The Galerkin model's (the paper's) line: length L, rho and tension T_EFF at
    that length, no stretch (reference strain -T/EA). EA enters only through
    the axial and nonlinear terms, as in eqs. (23)-(25).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from fem_tether import loads
from fem_tether.errors import SolveError
from fem_tether.exudyn_models.engine import Convention, Plane, hermite_element_mass, quiet
from fem_tether.exudyn_models.sectioned import tie_twin
from fem_tether.model import Case, Fluid


@dataclass(frozen=True)
class CableMap:
    """Element data that represent a case's tether in Exudyn.

    Parameters
    ----------
    convention : {"contract", "galerkin"}
    reference_length : float [m]
        Length of the straight reference configuration (the equilibrium).
    mass_per_length : float [kg/m]
        Tether mass per reference length.
    fluid_mass_per_length : float [kg/m]
        Fluid mass per reference length (0 without fluid).
    axial_stiffness : float [N]
        ``axialStiffness`` of the element (force = EA_ref (|r'| - 1 - eps0)).
    bending_stiffness : float [N m^2]
    reference_axial_strain : float [-]
        ``referenceAxialStrain`` eps0, chosen so that the axial force at the
        reference configuration is the tension.
    tension : float [N]
        Axial force at the reference configuration.
    speed_factor : float [-]
        Rate of the ALE coordinate per unit fluid speed c (1 + T/EA for the
        contract convention, whose reference coordinate is stretched).
    length_factor : float [-]
        Reference coordinate per unit material coordinate s.
    """

    convention: str
    reference_length: float
    mass_per_length: float
    fluid_mass_per_length: float
    axial_stiffness: float
    bending_stiffness: float
    reference_axial_strain: float
    tension: float
    speed_factor: float
    length_factor: float


def cable_map(case: Case, convention: Convention = "contract") -> CableMap:
    """Map a ``uniform`` case onto Exudyn ANCF cable data.

    With e = T/EA and the element's reference coordinate x = (1 + e) s
    (``contract``), the element law EA_ref (|dr/dx| - 1 - eps0) with
    EA_ref = EA (1 + e) and eps0 = -e/(1 + e) equals EA (|dr/ds| - 1), and
    the mass rho ds = (rho/(1 + e)) dx: the element is the contract's line
    exactly, in another parametrisation. A fluid moving at material rate
    ds/dt = c has dx/dt = (1 + e) c. ``galerkin``: x = s, the tension T is in
    place at length L (eps0 = -T/EA).

    Parameters
    ----------
    case : Case
        ``tension.model == "uniform"``.
    convention : {"contract", "galerkin"}

    Returns
    -------
    CableMap
    """
    if loads.ends(case.tension).dead_tension is None:
        raise SolveError(f"cable_map: needs uniform tension, got {case.tension.model!r}")
    tether = case.tether
    tension = case.tension.value
    ea = tether.axial_stiffness
    rho_f = case.fluid.mass_per_length if case.fluid is not None else 0.0
    if convention == "contract":
        e = tension / ea
        return CableMap(
            convention,
            tether.length * (1.0 + e),
            tether.mass_per_length / (1.0 + e),
            # EI: the element's curvature is taken along the stretched reference
            # xi = (1 + e) s, so w_xixi = w_ss/(1 + e)^2 and d xi = (1 + e) ds; the same
            # bending energy 1/2 EI int w_ss^2 ds needs EI (1 + e)^3 (checked against the
            # pinned tensioned beam, tests/test_exudyn.py).
            rho_f / (1.0 + e),
            ea * (1.0 + e),
            tether.bending_stiffness * (1.0 + e) ** 3,
            -e / (1.0 + e),
            tension,
            1.0 + e,
            1.0 + e,
        )
    if convention == "galerkin":
        return CableMap(
            convention,
            tether.length,
            tether.mass_per_length,
            rho_f,
            ea,
            tether.bending_stiffness,
            -tension / ea,
            tension,
            1.0,
            1.0,
        )
    raise ValueError(f"unknown convention {convention!r}; use 'contract' or 'galerkin'")


@dataclass
class CableModel:
    """Handle of an assembled Exudyn system (mutable; used inside this package only,
    never returned to a caller of the package's public functions)."""

    sc: object
    mbs: object
    nodes: list
    dim: int
    ale_node: int | None
    constrained: list  # (node, coordinate) pairs held fixed
    s: np.ndarray
    # node -> its twin at the same point (a point mass: the slope may kink there), the
    # twin's position tied to the node's by a CoordinateConstraint per coordinate
    twins: dict = field(default_factory=dict)


def build_uniform(
    case: Case,
    cmap: CableMap,
    elements: int,
    dim: int,
    *,
    flow=None,
    initial_midspan: float = 0.0,
    initial_midspan_out: float = 0.0,
    damping: float = 0.0,
    support_offset=None,
    kinks: tuple[int, ...] = (),
) -> CableModel:
    """Straight prestressed cable of a ``uniform`` case, ends per the boundary.

    Parameters
    ----------
    flow : callable or None
        c(t) [m/s] (material rate); a fluid line needs ``case.fluid``.
    initial_midspan, initial_midspan_out : float [m]
        Initial deflection a sin(pi s / L) in y (and z), released at rest.
    damping : float [1/s]
        kappa_0 of eqs. (23)-(25): a distributed force -kappa_0 rho_T r_t,
        added with the tether's consistent mass matrix (ObjectGenericODE2).
    support_offset : callable or None
        y0(t) [m]: the in-plane transverse displacement of the s = 0 support prescribed
        in time (support motion; held ends only), by the support's
        ``CoordinateConstraint`` with an ``offsetUserFunction`` (Exudyn's equation
        q_node - q_ground = offset: y(0, t) = y0(t) exactly at every step). It must
        return 0 at t = 0 (the reference configuration is at rest).
    kinks : tuple of int
        Node indices where the slope may jump (a point force: the element on the right
        starts on a twin node with its own slope, its position tied to the node's by a
        ``CoordinateConstraint`` per coordinate; one slope per node would make the
        response at the force converge at order 1 only).
    """
    import exudyn as exu
    from exudyn.itemInterface import (
        CoordinateConstraint,
        LoadForceVector,
        MarkerNodeCoordinate,
        MarkerNodePosition,
        NodeGenericODE2,
        NodePoint2DSlope1,
        NodePointGround,
        NodePointSlope1,
        ObjectALEANCFCable2D,
        ObjectANCFCable,
        ObjectANCFCable2D,
        ObjectGenericODE2,
        ObjectMassPoint,
        ObjectMassPoint2D,
    )

    if elements < 2 or elements % 2:
        raise ValueError(f"exudyn elements must be even and >= 2 (midspan node), got {elements}")
    fluid: Fluid | None = case.fluid
    if fluid is not None and dim != 2:
        raise SolveError("the Exudyn fluid line (ObjectALEANCFCable2D) is in plane only")
    tension = case.tension
    length = cmap.reference_length
    le = length / elements
    x = np.linspace(0.0, length, elements + 1)
    s = x / cmap.length_factor
    phase = np.pi * x / length
    y0 = initial_midspan * np.sin(phase)
    z0 = initial_midspan_out * np.sin(phase)
    dy0 = initial_midspan * np.pi / length * np.cos(phase)
    dz0 = initial_midspan_out * np.pi / length * np.cos(phase)
    # the axial displacement that makes the strain |r'| - 1 uniform along the deflected
    # line (u' = m - w'^2/2; held ends: u(0) = u(L) = 0, m the mean stretch; dead-load
    # ends: m = 0, the line shortens symmetrically): the quasi-static axial state that
    # the Galerkin model's (Kirchhoff's) stretching term and the Duffing reference assume.
    # Released with u = 0 instead, the non-uniform stretch launches axial waves that
    # the undamped integrator keeps (measured: 2e-5 off the Galerkin frequency at
    # EA (a/L)^2/T = 1)
    k2 = (initial_midspan**2 + initial_midspan_out**2) * (np.pi / length) ** 2
    if tension.boundary == "fixed":
        u0 = -k2 * length / (8.0 * np.pi) * np.sin(2.0 * phase)
        du0 = -0.25 * k2 * np.cos(2.0 * phase)
    else:
        u0 = -0.25 * k2 * (x - 0.5 * length) - k2 * length / (8.0 * np.pi) * np.sin(2.0 * phase)
        du0 = -0.25 * k2 * (1.0 + np.cos(2.0 * phase))

    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    ground = mbs.AddNode(NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    m_ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))

    def add_node(i):
        if dim == 2:
            node = NodePoint2DSlope1(
                referenceCoordinates=[x[i], 0.0, 1.0, 0.0],
                initialCoordinates=[u0[i], y0[i], du0[i], dy0[i]],
            )
        else:
            node = NodePointSlope1(
                referenceCoordinates=[x[i], 0.0, 0.0, 1.0, 0.0, 0.0],
                initialCoordinates=[u0[i], y0[i], z0[i], du0[i], dy0[i], dz0[i]],
            )
        return mbs.AddNode(node)

    nodes = [add_node(i) for i in range(elements + 1)]
    twins = {}
    for index in kinks:
        twin = add_node(index)
        twins[nodes[index]] = twin
        tie_twin(mbs, nodes[index], twin, dim)
    left = [twins.get(nodes[i], nodes[i]) for i in range(elements)]

    ale_node = None
    if fluid is not None:
        c0 = flow(0.0) * cmap.speed_factor if flow is not None else 0.0
        ale_node = mbs.AddNode(
            NodeGenericODE2(
                numberOfODE2Coordinates=1,
                referenceCoordinates=[0.0],
                initialCoordinates=[0.0],
                initialCoordinates_t=[c0],
            )
        )
    for i in range(elements):
        common = dict(
            length=le,
            bendingStiffness=cmap.bending_stiffness,
            axialStiffness=cmap.axial_stiffness,
            referenceAxialStrain=cmap.reference_axial_strain,
        )
        if fluid is not None:
            total = cmap.mass_per_length + cmap.fluid_mass_per_length
            obj = ObjectALEANCFCable2D(
                massPerLength=total,
                movingMassFactor=cmap.fluid_mass_per_length / total,
                useCouplingTerms=True,
                addALEvariation=True,
                nodeNumbers=[left[i], nodes[i + 1], ale_node],
                **common,
            )
        elif dim == 2:
            obj = ObjectANCFCable2D(
                massPerLength=cmap.mass_per_length, nodeNumbers=[left[i], nodes[i + 1]], **common
            )
        else:
            obj = ObjectANCFCable(
                massPerLength=cmap.mass_per_length, nodeNumbers=[left[i], nodes[i + 1]], **common
            )
        mbs.AddObject(obj)

    constrained = []

    def hold(node, coordinate, offset=None):
        marker = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=coordinate))
        if offset is None:
            mbs.AddObject(CoordinateConstraint(markerNumbers=[m_ground, marker]))
        else:

            def moved(mbs_, t, item, value):  # noqa: ARG001 (Exudyn signature)
                return offset(t)

            mbs.AddObject(
                CoordinateConstraint(markerNumbers=[m_ground, marker], offsetUserFunction=moved)
            )
        constrained.append((node, coordinate))

    if support_offset is not None and tension.boundary != "fixed":
        raise SolveError("support motion needs held ends (tension.boundary = 'fixed')")
    if tension.boundary == "fixed":
        for node in (nodes[0], nodes[-1]):
            for coordinate in range(dim):
                moving = node == nodes[0] and coordinate == 1
                hold(node, coordinate, support_offset if moving else None)
    else:
        mass = float(tension.end_mass)
        for node, sign in ((nodes[0], -1.0), (nodes[-1], 1.0)):
            if dim == 2:
                mbs.AddObject(ObjectMassPoint2D(mass=mass, nodeNumber=node))
            else:
                mbs.AddObject(ObjectMassPoint(mass=mass, nodeNumber=node))
            marker = mbs.AddMarker(MarkerNodePosition(nodeNumber=node))
            mbs.AddLoad(
                LoadForceVector(markerNumber=marker, loadVector=[sign * cmap.tension, 0.0, 0.0])
            )

    if ale_node is not None:
        m_ale = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=ale_node, coordinate=0))
        factor = cmap.speed_factor

        speed = _speed_function(mbs, flow, factor)
        mbs.AddObject(
            CoordinateConstraint(
                markerNumbers=[m_ground, m_ale], velocityLevel=True, offsetUserFunction_t=speed
            )
        )
        # the symbolic function holds its expression tree: it must live as long as mbs
        mbs.variables["fem_tether_speed"] = speed

    if damping > 0.0:
        n_node = 2 * dim
        per_element = cable_mass_matrix(le, cmap.mass_per_length, dim)
        all_nodes = nodes + list(twins.values())
        order = {n: j for j, n in enumerate(all_nodes)}
        size = n_node * len(all_nodes)
        d = np.zeros((size, size))
        for i in range(elements):
            dofs = np.r_[
                n_node * order[left[i]] + np.arange(n_node),
                n_node * order[nodes[i + 1]] + np.arange(n_node),
            ]
            d[np.ix_(dofs, dofs)] += per_element
        d *= damping
        zero = np.zeros((size, size))
        mbs.AddObject(
            ObjectGenericODE2(
                nodeNumbers=all_nodes, massMatrix=zero, stiffnessMatrix=zero, dampingMatrix=d
            )
        )
    with quiet():
        mbs.Assemble()
    return CableModel(sc, mbs, nodes, dim, ale_node, constrained, s, twins)


def _speed_function(mbs, flow, factor: float):
    """The ALE coordinate's rate factor c(t) [m/s] as ``offsetUserFunction_t``.

    Eq. (28)'s :class:`FlowSpeed` becomes an Exudyn symbolic user function, evaluated in
    C++ (a Python callback costs a call per Newton iteration); any other c(t) stays a
    Python callback.
    """
    if isinstance(flow, FlowSpeed):
        import exudyn as exu
        from exudyn.advancedUtilities import CreateSymbolicUserFunction

        cos = exu.symbolic.cos

        def symbolic_speed(mbs_, t, item, offset):  # noqa: ARG001 (Exudyn signature)
            return factor * flow(t, cos=cos)

        return CreateSymbolicUserFunction(
            mbs,
            symbolic_speed,
            "offsetUserFunction_t",
            itemTypeName="ObjectConnectorCoordinate",
        )

    def speed(mbs_, t, item, offset):  # noqa: ARG001 (Exudyn signature)
        return factor * flow(t)

    return speed


def cable_mass_matrix(length: float, mass_per_length: float, dim: int) -> np.ndarray:
    """Consistent mass matrix of one cubic Hermite (ANCF cable) element.

    Coordinate order per node as in Exudyn: position (dim), slope (dim).
    """
    le = length
    h = hermite_element_mass(le, mass_per_length)
    # scalar Hermite dofs (w0, w0', w1, w1') -> Exudyn order per node [pos(dim), slope(dim)]
    m = np.zeros((4 * dim, 4 * dim))
    for a in range(4):
        for b in range(4):
            for k in range(dim):
                ia = (a // 2) * 2 * dim + (a % 2) * dim + k
                ib = (b // 2) * 2 * dim + (b % 2) * dim + k
                m[ia, ib] = h[a, b]
    return m


def transverse_indices(model: CableModel, plane: Plane) -> tuple[list[int], list[int]]:
    """ODE2 indices of the transverse coordinates of one plane.

    Returns (all transverse position+slope indices, indices of the nodal
    positions in node order).
    """
    if plane == "in_plane":
        comp = 1
    else:
        if model.dim != 3:
            raise ValueError("out-of-plane modes need a 3-D model")
        comp = 2
    held = set()
    for node, coordinate in model.constrained:
        held.add(model.mbs.GetNodeODE2Index(node) + coordinate)
    keep, positions = [], []
    for node in model.nodes:
        start = model.mbs.GetNodeODE2Index(node)
        positions.append(start + comp)
        for idx in (start + comp, start + model.dim + comp):
            if idx not in held:
                keep.append(idx)
    return keep, positions


@dataclass(frozen=True)
class FlowSpeed:
    """c(t) = c_0 (1 + mu cos(lambda t)) [m/s], eq. (28): callable at t [s].

    ``cos`` is the cosine the formula is built with: ``math.cos`` for a value, Exudyn's
    ``symbolic.cos`` for an expression tree that Exudyn evaluates in C++ (the same
    operations in the same order: the same doubles, without a Python call per Newton
    iteration).
    """

    velocity: float
    pulsation_amplitude: float = 0.0
    pulsation_frequency: float = 0.0

    def __call__(self, t, cos=math.cos):
        mu, lam = self.pulsation_amplitude, self.pulsation_frequency
        return self.velocity * (1.0 + mu * cos(lam * t))


def flow_speed(fluid: Fluid) -> FlowSpeed:
    """c(t) = c_0 (1 + mu cos(lambda t)) [m/s], eq. (28)."""
    return FlowSpeed(fluid.velocity, fluid.pulsation_amplitude, fluid.pulsation_frequency)


def damping_coefficient(case: Case) -> float:
    """kappa_0 [1/s] from the contract: kappa_0 rho_T / (rho_F + rho_T) = 2 zeta omega_1.

    omega_1 = (pi/L) sqrt(T / (rho_F + rho_T)), the line at rest.
    """
    zeta = case.tether.damping_ratio
    if zeta == 0.0:
        return 0.0
    rho_t = case.tether.mass_per_length
    rho_f = case.fluid.mass_per_length if case.fluid is not None else 0.0
    omega1 = math.pi / case.tether.length * math.sqrt(case.tension.value / (rho_f + rho_t))
    return 2.0 * zeta * omega1 * (rho_f + rho_t) / rho_t
