"""A spinning tether integrated in the inertial frame (:func:`simulate_rotating`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fem_tether.errors import SolveError
from fem_tether.exudyn_models.engine import solve_dynamic
from fem_tether.exudyn_models.frames import add_cables
from fem_tether.exudyn_models.sectioned import tie_twin
from fem_tether.exudyn_models.transients import linear_amplitude
from fem_tether.model import Case


@dataclass(frozen=True)
class RotatingTransient:
    """Small vibrations of a spinning tether seen in the rotating frame.

    Parameters
    ----------
    t : ndarray [s]
    in_plane : ndarray [m]
        v = -sin(Omega t) X + cos(Omega t) Y at the station (rotating-frame
        transverse displacement in the plane of rotation).
    out_of_plane : ndarray [m]
        Z at the station.
    station : float [m]
        Material coordinate s of the sampled node.
    step_size : float [s]
    elements : int
    wall_time : float [s]
    spectral_radius : float [-]
        Of the generalized-alpha integrator.
    amplitude : float [m]
        Of the initial perturbation.
    newton_tolerance : float [m]
        Newton's increment tolerance (:func:`set_newton_increment_test`).
    """

    t: np.ndarray
    in_plane: np.ndarray
    out_of_plane: np.ndarray
    station: float
    step_size: float
    elements: int
    wall_time: float
    spectral_radius: float = 1.0
    amplitude: float = 0.0
    newton_tolerance: float = 0.0


@dataclass(frozen=True)
class _Line:
    """The cable line of :func:`simulate_rotating`: nodes (the element ends, then one twin
    per point mass: index -> twin index in ``twins``), their unstretched s [m], the
    stretched equilibrium (radius [m], axial slope 1 + T/EA [-]) on each node's side of
    a point mass, the elements' (left, right) node indices and (length [m], rho [kg/m],
    EI [N m^2], EA [N]), the point masses (node index -> kg, the end mass included), the
    tip's node index, the tapers' correction mass per element ((left, right, 12 x 12)), and
    the largest EA and mean tension [N] (the default amplitude)."""

    node_s: np.ndarray
    position: np.ndarray
    slope: np.ndarray
    connect: tuple
    cables: tuple
    twins: dict
    point_masses: dict
    tip: int
    correction: list
    max_axial_stiffness: float
    mean_tension: float


def _line(case: Case, elements: int) -> _Line:
    """Element data and equilibrium of a rotating tether: uniform (``elements`` equal
    elements, the exact equilibrium) or with sections, tapers and point masses (the
    rotating-frame model's aligned mesh, per-element means, twins, correction mass:
    :mod:`fem_tether.exudyn_models.frames`; the equilibrium integrated piece by piece,
    :func:`fem_tether.tension.equilibrium`)."""
    from fem_tether import exact

    tether, model = case.tether, case.tension
    if tether.uniform:
        s = np.linspace(0.0, tether.length, elements + 1)
        eq = exact.rotating_stretched_equilibrium(
            s,
            tether.length,
            tether.mass_per_length,
            tether.axial_stiffness,
            model.spin_rate,
            model.end_mass,
        )
        le = tether.length / elements
        cable = (le, tether.mass_per_length, tether.bending_stiffness, tether.axial_stiffness)
        return _Line(
            s,
            eq.position,
            1.0 + eq.tension / tether.axial_stiffness,
            tuple((i, i + 1) for i in range(elements)),
            (cable,) * elements,
            {},
            {elements: float(model.end_mass)} if model.end_mass > 0.0 else {},
            elements,
            [],
            float(tether.axial_stiffness),
            float(np.mean(eq.tension)),
        )
    from fem_tether.exudyn_models.engine import hermite_density_correction
    from fem_tether.exudyn_models.frames import _node_strain, _sectioned_line
    from fem_tether.profile import mass_per_length_at
    from fem_tether.tension import equilibrium

    sectioned = _sectioned_line(tether, elements, model.end_mass)
    layout, rho = sectioned.layout, sectioned.rho
    s = layout.s
    # per element (left, right, 12 x 12 mass over their coordinates): one small
    # ObjectGenericODE2 each keeps the system sparse (one dense matrix over every node
    # made a step 10x dearer: 24 ms at 20 elements)
    correction = []
    for e, (left, right) in enumerate(layout.connect):
        a, le = float(s[e]), float(s[e + 1] - s[e])
        c = hermite_density_correction(
            le, lambda xi, a=a, le=le, r=float(rho[e]): mass_per_length_at(tether, a + xi * le) - r
        )
        if not np.any(c):
            continue
        block = np.zeros((12, 12))
        dofs = np.array([0, 3, 6, 9])  # (w0, w0', w1, w1') -> x of pos0, slope0, pos1, slope1
        for k in range(3):
            block[np.ix_(dofs + k, dofs + k)] = c
        correction.append((left, right, block))
    eq = equilibrium(tether, model)
    node_s = layout.node_s()
    return _Line(
        node_s,
        eq.position_at(node_s),
        1.0 + _node_strain(tether, layout, eq),
        layout.connect,
        sectioned.cables,
        dict(layout.twins),
        sectioned.masses,
        s.size - 1,
        correction,
        float(np.max(sectioned.ea)),
        float(np.mean(eq.tension_at(s))),
    )


def simulate_rotating(
    case: Case,
    *,
    elements: int | None = None,
    step_size: float = 0.02,
    duration: float = 400.0,
    amplitude: float | None = None,
    station: float = 0.37,
    n_shape: int = 3,
    output_dir=None,
    spectral_radius: float = 0.9,
    newmark: bool = False,
) -> RotatingTransient:
    """Spin a ``rotating`` case in the inertial frame and record a station.

    Exudyn has no rotating frame for cables, so the hub turns: the inner end is
    pinned at the origin, the tip (end mass M_E on the tip node) is held on the
    radial line through the rotating frame (``fixed``: -sin(Omega t) X + cos(Omega t) Y
    = 0 by ``ObjectConnectorCoordinateVector`` with user functions, and Z = 0)
    or free. The initial state is the exact stretched equilibrium
    (``exact.rotating_stretched_equilibrium``) rigidly rotating (velocities
    Omega x r for positions and slopes), perturbed by a sum of ``n_shape``
    string shapes of amplitude ``amplitude`` in both transverse directions, at rest
    in the rotating frame. The default amplitude is linear: 1e-4 L, smaller for a stiff
    tether (:func:`linear_amplitude`, stretching shift <= 1e-8 at the mean tension).

    Integrator: generalized-alpha with spectral radius 0.9 and index-3 constraints
    (default). The trapezoidal rule (rho = 1, Newmark, index-2 constraints: the
    index-3 form drifts off with it) is not stable for a stiff tether: energy flows
    into the undamped axial modes of the rotating, geometrically nonlinear cable and
    Newton fails after some seconds (measured: EA = 1e9 ... 1e10 N, EA/T = 3e6 ... 3e7,
    at every step tried); rho = 0.9 damps them (the spurious root 0.73 per step) and
    leaves the low modes nearly untouched (damping ratio 7e-8 at omega h = 0.1; the
    period error is :func:`generalized_alpha_frequency`, exact for a linear
    oscillation). Index-2 constraints (``newmark=True``, rho = 1) let the rigid rotation
    drift behind the frame at a constant rate (a linear ramp in the in-plane history:
    fit it with ``fit_frequencies(..., trend=True)``).

    Parameters
    ----------
    case : Case
        ``tension.model == "rotating"``.
    elements : int, optional
        Default ``case.exudyn.elements``.
    step_size : float [s]
    duration : float [s]
    amplitude : float [m], optional
    station : float [-]
        Sampled node at about this fraction of L (away from mode nodes).
    n_shape : int
        Initial shape sum_k sin(k pi s/L) (fixed) or sin((k - 1/2) pi s/L) (free).
    output_dir : path, optional
    spectral_radius : float [-]
        Of the generalized-alpha method.
    newmark : bool
        Newmark's method with index-2 constraints (needs ``spectral_radius = 1``).

    Returns
    -------
    RotatingTransient
    """
    import exudyn as exu
    from exudyn.itemInterface import (
        CoordinateConstraint,
        MarkerNodeCoordinate,
        MarkerNodeCoordinates,
        NodePointGround,
        NodePointSlope1,
        ObjectConnectorCoordinateVector,
        ObjectGenericODE2,
        ObjectMassPoint,
        SensorNode,
    )

    model = case.tension
    if model.model != "rotating":
        raise SolveError(f"simulate_rotating: needs a rotating case, got {model.model!r}")
    tether = case.tether
    elements = elements or case.exudyn.elements
    length = tether.length
    om = model.spin_rate
    line = _line(case, elements)
    if amplitude is None:
        amplitude = linear_amplitude(line.max_axial_stiffness, line.mean_tension, length)
    s = line.node_s
    x = line.position
    slope_x = line.slope
    k = np.arange(1, n_shape + 1)
    if model.boundary == "fixed":
        waves = k[:, None] * np.pi / length
    else:
        waves = (k[:, None] - 0.5) * np.pi / length
    shape = np.sum(np.sin(waves * s), axis=0) / n_shape
    dshape = np.sum(waves * np.cos(waves * s), axis=0) / n_shape
    y, dy = amplitude * shape, amplitude * dshape

    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    ground = mbs.AddNode(NodePointGround(referenceCoordinates=[0.0, 0.0, 0.0]))
    m_ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))
    nodes = []
    for i in range(s.size):
        # positions (X, Y, Z) = (x, y, y); slopes (x', y', y'); at rest in the rotating
        # frame: velocity Omega e_z x r, slope velocity Omega e_z x r'
        nodes.append(
            mbs.AddNode(
                NodePointSlope1(
                    referenceCoordinates=[s[i], 0.0, 0.0, 1.0, 0.0, 0.0],
                    initialCoordinates=[x[i] - s[i], y[i], y[i], slope_x[i] - 1.0, dy[i], dy[i]],
                    initialVelocities=[
                        -om * y[i],
                        om * x[i],
                        0.0,
                        -om * dy[i],
                        om * slope_x[i],
                        0.0,
                    ],
                )
            )
        )
    for primary, twin in line.twins.items():  # a point mass: the slope may kink there
        tie_twin(mbs, nodes[primary], nodes[twin], 3)
    add_cables(mbs, nodes, line.connect, line.cables)
    zero = np.zeros((12, 12))
    for left, right, block in line.correction:  # the tapers' within-element density
        mbs.AddObject(
            ObjectGenericODE2(
                nodeNumbers=[nodes[left], nodes[right]],
                massMatrix=block,
                stiffnessMatrix=zero,
                dampingMatrix=zero,
            )
        )
    for j, mass in line.point_masses.items():
        mbs.AddObject(ObjectMassPoint(mass=mass, nodeNumber=nodes[j]))
    elements = len(line.connect)
    for coordinate in range(3):
        marker = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=nodes[0], coordinate=coordinate))
        mbs.AddObject(CoordinateConstraint(markerNumbers=[m_ground, marker]))
    tip = nodes[line.tip]
    if model.boundary == "fixed":
        marker = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=tip, coordinate=2))
        mbs.AddObject(CoordinateConstraint(markerNumbers=[m_ground, marker]))

        def radial(mbs_, t, item, q, q_t, velocity_level):  # noqa: ARG001
            c, sn = math.cos(om * t), math.sin(om * t)
            if velocity_level:
                return [-sn * q_t[0] + c * q_t[1] - om * (c * q[0] + sn * q[1])]
            return [-sn * q[0] + c * q[1]]

        # d/dq of the constraint, one row: filled in place at each call (Exudyn copies it;
        # a new array per Newton iteration was a third of the callbacks' cost)
        jac = np.zeros((1, 6))

        def radial_jacobian(mbs_, t, item, q, q_t, velocity_level):  # noqa: ARG001
            jac[0, 0], jac[0, 1] = -math.sin(om * t), math.cos(om * t)
            return jac

        m_ground_all = mbs.AddMarker(MarkerNodeCoordinates(nodeNumber=ground))
        m_tip_all = mbs.AddMarker(MarkerNodeCoordinates(nodeNumber=tip))
        mbs.AddObject(
            ObjectConnectorCoordinateVector(
                markerNumbers=[m_ground_all, m_tip_all],
                scalingMarker0=np.zeros((1, 6)),
                constraintUserFunction=radial,
                jacobianUserFunction=radial_jacobian,
            )
        )
    i_station = int(np.argmin(np.abs(line.node_s[: line.tip + 1] - station * length)))
    sensor = mbs.AddSensor(
        SensorNode(
            nodeNumber=nodes[i_station],
            storeInternal=True,
            writeToFile=False,
            outputVariableType=exu.OutputVariableType.Position,
        )
    )
    n_steps = int(round(duration / step_size))
    step_size = duration / n_steps
    run = solve_dynamic(
        mbs,
        steps=n_steps,
        duration=duration,
        spectral_radius=spectral_radius,
        amplitude=amplitude,
        length=length,
        what="Exudyn rotating-tether integration",
        elements=elements,
        output_dir=output_dir,
        modified_newton=False,
        newmark=newmark,
    )
    data = mbs.GetSensorStoredData(sensor)
    t = data[:, 0]
    v = -np.sin(om * t) * data[:, 1] + np.cos(om * t) * data[:, 2]
    return RotatingTransient(
        t,
        v,
        data[:, 3],
        float(line.node_s[i_station]),
        step_size,
        elements,
        run.wall,
        float(spectral_radius),
        float(amplitude),
        run.newton_tolerance,
    )
