"""A spinning tether integrated in the inertial frame (:func:`simulate_rotating`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fem_tether.errors import SolveError
from fem_tether.exudyn_models.engine import solve_dynamic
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
        ObjectANCFCable,
        ObjectConnectorCoordinateVector,
        ObjectMassPoint,
        SensorNode,
    )

    from fem_tether import exact

    model = case.tension
    if model.model != "rotating":
        raise SolveError(f"simulate_rotating: needs a rotating case, got {model.model!r}")
    tether = case.tether
    elements = elements or case.exudyn.elements
    length = tether.length
    om = model.spin_rate
    s = np.linspace(0.0, length, elements + 1)
    eq = exact.rotating_stretched_equilibrium(
        s, length, tether.mass_per_length, tether.axial_stiffness, om, model.end_mass
    )
    if amplitude is None:
        amplitude = linear_amplitude(tether.axial_stiffness, float(np.mean(eq.tension)), length)
    x = eq.position
    slope_x = 1.0 + eq.tension / tether.axial_stiffness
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
    for i in range(elements + 1):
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
    le = length / elements
    for i in range(elements):
        mbs.AddObject(
            ObjectANCFCable(
                length=le,
                massPerLength=tether.mass_per_length,
                bendingStiffness=tether.bending_stiffness,
                axialStiffness=tether.axial_stiffness,
                nodeNumbers=[nodes[i], nodes[i + 1]],
            )
        )
    for coordinate in range(3):
        marker = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=nodes[0], coordinate=coordinate))
        mbs.AddObject(CoordinateConstraint(markerNumbers=[m_ground, marker]))
    tip = nodes[-1]
    if model.end_mass > 0.0:
        mbs.AddObject(ObjectMassPoint(mass=model.end_mass, nodeNumber=tip))
    if model.boundary == "fixed":
        marker = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=tip, coordinate=2))
        mbs.AddObject(CoordinateConstraint(markerNumbers=[m_ground, marker]))

        def radial(mbs_, t, item, q, q_t, velocity_level):  # noqa: ARG001
            c, sn = math.cos(om * t), math.sin(om * t)
            if velocity_level:
                return [-sn * q_t[0] + c * q_t[1] - om * (c * q[0] + sn * q[1])]
            return [-sn * q[0] + c * q[1]]

        def radial_jacobian(mbs_, t, item, q, q_t, velocity_level):  # noqa: ARG001
            jac = np.zeros((1, len(q)))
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
    i_station = int(round(station * elements))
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
        float(s[i_station]),
        step_size,
        elements,
        run.wall,
        float(spectral_radius),
        float(amplitude),
        run.newton_tolerance,
    )
