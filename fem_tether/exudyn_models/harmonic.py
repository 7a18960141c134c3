"""A held ``uniform`` cable driven harmonically in Exudyn (steady state): by a point
force (:func:`point_force_steady_state`) or by the motion of its support at s = 0
(:func:`support_motion_steady_state`).

The independent engine's side of the forced response's time-domain checks: the ANCF
cable of :func:`fem_tether.exudyn_models.cable.build_uniform` (contract convention, in
plane), the distributed damping kappa rho r_t of the cable model (mass-proportional, on
the absolute velocity: every mode decays at kappa / 2, so the transient from rest dies
as exp(-kappa t / 2) whatever the mode), integrated from rest by the trapezoidal rule
(generalized-alpha, rho_inf = 1); the steady response at a node is the least-squares
fit of a constant, cos and sin on the last ``fit_periods`` whole forcing periods.

Time step: for a linear system the trapezoidal rule (generalized-alpha with
rho_inf = 1: alpha_m = alpha_f = 1/2, the bilinear map i omega -> (2/h)(z - 1)/(z + 1),
z = e^(i omega h)) has a discrete steady state that is exactly the continuous response
at the warped frequency

    omega_h = (2 / h) tan(omega h / 2) = omega (1 + (omega h)^2 / 12 + ...)      (T1)

sampled at the steps (:func:`warped_frequency`): the integrator's error is
H(omega_h) - H(omega), known a priori from the model's own response.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fem_tether.errors import SolveError
from fem_tether.exudyn_models.cable import build_uniform, cable_map
from fem_tether.exudyn_models.engine import solve_dynamic


def warped_frequency(omega: float, step_size: float) -> float:
    """omega_h = (2/h) tan(omega h / 2) [rad/s], (T1): the frequency whose exact
    response the trapezoidal rule's steady state at ``omega`` [rad/s] is."""
    return 2.0 / step_size * math.tan(0.5 * omega * step_size)


@dataclass(frozen=True)
class HarmonicSteadyState:
    """Steady response of the Exudyn cable to F cos(omega t) or to the support's motion.

    Parameters
    ----------
    omega : float [rad/s]
    response : ndarray, shape (n_r,), complex [m/N or m/m]
        w(b)/F or w(b)/Y (w = Re(W e^(i omega t))) at each response node.
    transient : float [-]
        exp(-kappa t_fit / 2): what is left of the start from rest at the fit's start.
    elements, steps : int
    wall : float [s]
    step_size : float [s]
    previous : ndarray, shape (n_r,), complex [m/N or m/m]
        The same fit over the ``fit_periods`` periods just before the last ones.
    window_decay : float [-]
        q = exp(-kappa T_fit / 2): the transient's decay over one fit window.
    residual : ndarray, shape (n_r,) [m/N or m/m]
        RMS of the last fit's residual, per unit drive.
    """

    omega: float
    response: np.ndarray
    transient: float
    elements: int
    steps: int
    wall: float
    step_size: float
    previous: np.ndarray
    window_decay: float
    residual: np.ndarray

    @property
    def transient_estimate(self) -> np.ndarray:
        """|H_last - H_before| q / (1 - q) [m/N or m/m], per response node: what the
        last fit holds of the start from rest, a-posteriori. The transient decays by q
        per window (every mode at kappa / 2: mass-proportional damping), so the fit
        over the earlier window holds 1/q times the last one's share; their difference
        is (1 - q)/q of it."""
        q = self.window_decay
        return abs(self.response - self.previous) * q / (1.0 - q)


def _nodes(positions, length: float, elements: int) -> list[int]:
    nodes = []
    for s in positions:
        index = s / length * elements
        if abs(index - round(index)) > 1e-9:
            raise ValueError(f"s = {s} m is not a node of {elements} elements")
        nodes.append(int(round(index)))
    return nodes


def _fit(t: np.ndarray, w: np.ndarray, omega: float, start: float, stop: float, scale: float):
    """Least-squares c + a cos + b sin on [start, stop] of each column of ``w``:
    (a - i b) / scale and the RMS of the residual / |scale|, per column."""
    keep = (t >= start - 1e-9 * stop) & (t <= stop + 1e-9 * stop)
    tk = t[keep]
    basis = np.column_stack([np.ones_like(tk), np.cos(omega * tk), np.sin(omega * tk)])
    coef, _, _, _ = np.linalg.lstsq(basis, w[keep], rcond=None)
    residual = w[keep] - basis @ coef
    rms = np.sqrt(np.mean(residual**2, axis=0)) / abs(scale)
    return (coef[1] - 1j * coef[2]) / scale, rms


def _steady_state(
    case,
    model,
    omega: float,
    response_nodes: list[int],
    *,
    damping: float,
    elements: int,
    steps_per_period: int,
    duration: float,
    fit_periods: int,
    amplitude: float,
    drive: float,
    what: str,
) -> HarmonicSteadyState:
    """Integrate a built driven cable and fit its steady harmonic at ``response_nodes``;
    ``drive``: the drive's harmonic amplitude per ``amplitude`` (the support's: -1)."""
    import exudyn as exu
    from exudyn.itemInterface import SensorNode

    mbs = model.mbs
    sensors = [
        mbs.AddSensor(
            SensorNode(
                nodeNumber=model.nodes[node],
                storeInternal=True,
                writeToFile=False,
                outputVariableType=exu.OutputVariableType.Displacement,
            )
        )
        for node in response_nodes
    ]
    period = 2.0 * math.pi / omega
    fit_start = duration - fit_periods * period
    if fit_start - fit_periods * period <= 0.0:
        raise SolveError(f"duration {duration} s is shorter than {2 * fit_periods} periods")
    steps = int(math.ceil(duration / period * steps_per_period))
    run = solve_dynamic(
        mbs,
        steps=steps,
        duration=duration,
        spectral_radius=1.0,
        amplitude=amplitude,
        length=case.tether.length,
        what=what,
        elements=elements,
    )
    histories = [mbs.GetSensorStoredData(sensor) for sensor in sensors]
    t = histories[0][:, 0]
    w = np.column_stack([data[:, 2] for data in histories])
    scale = amplitude * drive
    last, residual = _fit(t, w, omega, fit_start, duration, scale)
    before, _ = _fit(t, w, omega, fit_start - fit_periods * period, fit_start, scale)
    return HarmonicSteadyState(
        omega,
        last,
        math.exp(-0.5 * damping * fit_start),
        elements,
        steps,
        run.wall,
        run.step_size,
        before,
        math.exp(-0.5 * damping * fit_periods * period),
        residual,
    )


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
    """Integrate the cable driven by F cos(omega t) and fit its steady harmonic at one node.

    Parameters
    ----------
    case : Case
        ``uniform``, ``fixed`` ends.
    omega : float [rad/s]
    force_position : float [m]
        Unstretched s on a node of the ``elements`` equal elements.
    response_position : float or sequence of float [m]
        Unstretched s, each on a node (one sensor each, one run).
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
    from exudyn.itemInterface import LoadForceVector, MarkerNodePosition

    positions = np.atleast_1d(np.asarray(response_position, dtype=float))
    nodes = _nodes([force_position, *positions], case.tether.length, elements)
    cmap = cable_map(case, "contract")
    model = build_uniform(case, cmap, elements, 2, damping=damping, kinks=(nodes[0],))
    mbs = model.mbs
    marker = mbs.AddMarker(MarkerNodePosition(nodeNumber=model.nodes[nodes[0]]))

    def load(mbs_, t, vector):  # noqa: ARG001 (Exudyn signature)
        return [0.0, force * math.cos(omega * t), 0.0]

    mbs.AddLoad(
        LoadForceVector(
            markerNumber=marker, loadVector=[0.0, 0.0, 0.0], loadVectorUserFunction=load
        )
    )
    return _steady_state(
        case,
        model,
        omega,
        nodes[1:],
        damping=damping,
        elements=elements,
        steps_per_period=steps_per_period,
        duration=duration,
        fit_periods=fit_periods,
        amplitude=force,
        drive=1.0,
        what="Exudyn harmonic run",
    )


def support_motion_steady_state(
    case,
    omega: float,
    response_position: float,
    *,
    damping: float,
    elements: int = 20,
    steps_per_period: int = 100,
    duration: float = 200.0,
    fit_periods: int = 10,
    amplitude: float = 1e-3,
) -> HarmonicSteadyState:
    """Integrate the cable whose s = 0 support moves transversely and fit the steady
    transmissibility w(b)/Y [m/m] at one node.

    The support follows y0(t) = Y (1 - cos(omega t)) in plane (``build_uniform``'s
    ``support_offset``): at rest and in place at t = 0, so the start from the
    reference configuration at rest is consistent (no velocity jump at the constrained
    node); its constant part Y is the static offset the fit's constant takes, its
    harmonic part has complex amplitude -Y.

    Parameters
    ----------
    case : Case
        ``uniform``, ``fixed`` ends.
    omega : float [rad/s]
    response_position : float or sequence of float [m]
        Unstretched s, each on a node of the ``elements`` equal elements.
    damping : float [1/s]
        kappa (mass-proportional on the absolute velocity, > 0: the transient decays).
    amplitude : float [m]
        Y (small: the stretching of the deflected cable is O(EA/T (Y k)^2)).

    Raises
    ------
    ValueError
        The response position not on a node.
    ConvergenceError
        Exudyn's integration failed.
    """
    positions = np.atleast_1d(np.asarray(response_position, dtype=float))
    nodes = _nodes(positions, case.tether.length, elements)
    cmap = cable_map(case, "contract")

    def support(t: float) -> float:
        return amplitude * (1.0 - math.cos(omega * t))

    model = build_uniform(case, cmap, elements, 2, damping=damping, support_offset=support)
    return _steady_state(
        case,
        model,
        omega,
        nodes,
        damping=damping,
        elements=elements,
        steps_per_period=steps_per_period,
        duration=duration,
        fit_periods=fit_periods,
        amplitude=amplitude,
        drive=-1.0,
        what="Exudyn support-motion run",
    )
