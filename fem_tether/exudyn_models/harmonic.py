"""A held ``uniform`` cable driven by a harmonic point force in Exudyn (steady state).

The independent engine's side of the forced response's time-domain check: the ANCF
cable of :func:`fem_tether.exudyn_models.cable.build_uniform` (contract convention, in
plane), a transverse load F cos(omega t) on the node at the force position, the
distributed damping kappa rho r_t of the cable model (mass-proportional: every mode
decays at kappa / 2, so the transient from rest dies as exp(-kappa t / 2) whatever the
mode), integrated from rest by the trapezoidal rule (generalized-alpha, rho_inf = 1);
the steady response at a node is the least-squares fit of cos and sin on the last
``fit_periods`` whole forcing periods.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fem_tether.errors import SolveError
from fem_tether.exudyn_models.cable import build_uniform, cable_map
from fem_tether.exudyn_models.engine import solve_dynamic


@dataclass(frozen=True)
class HarmonicSteadyState:
    """Steady response of the Exudyn cable to F cos(omega t).

    Parameters
    ----------
    omega : float [rad/s]
    response : complex [m/N]
        w(b)/F (w = Re(W e^(i omega t))) at the response node.
    transient : float [-]
        exp(-kappa t_fit / 2): what is left of the start from rest at the fit's start.
    elements, steps : int
    wall : float [s]
    """

    omega: float
    response: complex
    transient: float
    elements: int
    steps: int
    wall: float


def point_force_steady_state(
    case,
    omega: float,
    force_position: float,
    response_position: float,
    *,
    damping: float,
    elements: int = 20,
    steps_per_period: int = 200,
    duration: float = 300.0,
    fit_periods: int = 20,
    force: float = 1e-3,
) -> HarmonicSteadyState:
    """Integrate the driven cable and fit its steady harmonic at one node.

    Parameters
    ----------
    case : Case
        ``uniform``, ``fixed`` ends.
    omega : float [rad/s]
    force_position, response_position : float [m]
        Unstretched s; each must fall on a node of the ``elements`` equal elements.
    damping : float [1/s]
        kappa (mass-proportional, > 0 so that the transient decays).
    force : float [N]
        Amplitude (small: EA/T ~ 1e4 makes the cable nonlinear at a/L ~ 1e-3).

    Raises
    ------
    ValueError
        A position not on a node.
    ConvergenceError
        Exudyn's integration failed.
    """
    import exudyn as exu
    from exudyn.itemInterface import LoadForceVector, MarkerNodePosition, SensorNode

    length = case.tether.length
    nodes = []
    for s in (force_position, response_position):
        index = s / length * elements
        if abs(index - round(index)) > 1e-9:
            raise ValueError(f"s = {s} m is not a node of {elements} elements")
        nodes.append(int(round(index)))
    cmap = cable_map(case, "contract")
    model = build_uniform(case, cmap, elements, 2, damping=damping)
    mbs = model.mbs
    marker = mbs.AddMarker(MarkerNodePosition(nodeNumber=model.nodes[nodes[0]]))

    def load(mbs_, t, vector):  # noqa: ARG001 (Exudyn signature)
        return [0.0, force * math.cos(omega * t), 0.0]

    mbs.AddLoad(
        LoadForceVector(
            markerNumber=marker, loadVector=[0.0, 0.0, 0.0], loadVectorUserFunction=load
        )
    )
    sensor = mbs.AddSensor(
        SensorNode(
            nodeNumber=model.nodes[nodes[1]],
            storeInternal=True,
            writeToFile=False,
            outputVariableType=exu.OutputVariableType.Displacement,
        )
    )
    period = 2.0 * math.pi / omega
    steps = int(math.ceil(duration / period * steps_per_period))
    run = solve_dynamic(
        mbs,
        steps=steps,
        duration=duration,
        spectral_radius=1.0,
        amplitude=force,
        length=length,
        what="Exudyn harmonic run",
        elements=elements,
    )
    data = mbs.GetSensorStoredData(sensor)
    t, w = data[:, 0], data[:, 2]
    fit_start = duration - fit_periods * period
    if fit_start <= 0.0:
        raise SolveError(f"duration {duration} s is shorter than {fit_periods} periods")
    keep = t >= fit_start - 1e-9 * duration
    basis = np.column_stack([np.cos(omega * t[keep]), np.sin(omega * t[keep])])
    coef, _, _, _ = np.linalg.lstsq(basis, w[keep], rcond=None)
    return HarmonicSteadyState(
        omega,
        complex(coef[0] - 1j * coef[1]) / force,
        math.exp(-0.5 * damping * fit_start),
        elements,
        steps,
        run.wall,
    )
