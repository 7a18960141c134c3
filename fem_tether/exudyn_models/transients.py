"""Time histories of a released ``uniform`` line (:func:`simulate_uniform`), and the
amplitude-dependent (stretching) frequency shift that says how linear a release is."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fem_tether.errors import SolveError
from fem_tether.exudyn_models.cable import build_uniform, cable_map, damping_coefficient, flow_speed
from fem_tether.exudyn_models.engine import Convention, solve_dynamic
from fem_tether.model import Case


@dataclass(frozen=True)
class ExudynTransient:
    """A time history of an Exudyn model.

    Parameters
    ----------
    t : ndarray [s]
    midspan : ndarray [m]
        In-plane transverse displacement of the node at s = L/2.
    midspan_out : ndarray [m]
        Out-of-plane displacement there (zeros for a 2-D model).
    step_size : float [s]
    elements : int
    wall_time : float [s]
    newton_tolerance : float [m]
        Newton's increment tolerance (:func:`set_newton_increment_test`).
    """

    t: np.ndarray
    midspan: np.ndarray
    midspan_out: np.ndarray
    step_size: float
    elements: int
    wall_time: float
    newton_tolerance: float = 0.0


def simulate_uniform(
    case: Case,
    *,
    elements: int | None = None,
    step_size: float | None = None,
    duration: float | None = None,
    initial_midspan: float | None = None,
    initial_midspan_out: float | None = None,
    convention: Convention = "galerkin",
    spectral_radius: float = 1.0,
    samples: int | None = None,
    output_dir=None,
    dim: int | None = None,
    steps_per_sample: int | None = None,
) -> ExudynTransient:
    """Release a ``uniform`` line from a(sin pi s/L) at rest and integrate in time.

    Generalized-alpha (``spectral_radius`` = 1: the trapezoidal rule, no
    numerical damping), the flow speed c(t) of eq. (28) prescribed on the ALE
    coordinate, the damping kappa_0 rho_T r_t of eqs. (23)-(25) through the
    tether's consistent mass matrix.

    Parameters
    ----------
    case : Case
        ``uniform``; ``case.transient`` supplies duration and initial deflection
        unless given here.
    elements : int, optional
        Default ``case.exudyn.elements``.
    step_size : float [s], optional
        Default ``case.exudyn.step_size`` or, if None, 1/400 of the period of
        the line at rest (period error of the trapezoidal rule (w h)^2/12 = 2e-5);
        rounded down so that the step count is a multiple of ``samples - 1``.
    convention : {"galerkin", "contract"}
        ``galerkin`` (default): the line of the Galerkin model (no stretch).
    samples : int, optional
        Output samples (default ``case.transient.samples`` or 2000), at
        integrator steps (the step count is a multiple of samples - 1).
    output_dir : path, optional
        Where Exudyn may write its solver information file (nothing by default).
    dim : {2, 3}, optional
        3 for out-of-plane motion (no fluid).

    steps_per_sample : int, optional
        Integrator steps per output sample (replaces ``step_size``): a resolution study
        needs steps that are exactly 2 or 1/2 of another run's.

    Newton converges on its increments (:func:`set_newton_increment_test`): a force
    residual test cannot be met by a stiff tether (EA/T above ~1e6).

    Returns
    -------
    ExudynTransient
    """
    import exudyn as exu
    from exudyn.itemInterface import SensorNode

    tr = case.transient
    duration = duration if duration is not None else tr.duration
    a = initial_midspan if initial_midspan is not None else (tr.initial_midspan if tr else 0.0)
    a_out = (
        initial_midspan_out
        if initial_midspan_out is not None
        else (tr.initial_midspan_out if tr else 0.0)
    )
    samples = samples or (tr.samples if tr else 2000)
    elements = elements or case.exudyn.elements
    if dim is None:
        dim = 3 if a_out != 0.0 else 2
    rho = case.tether.mass_per_length + (case.fluid.mass_per_length if case.fluid else 0.0)
    omega_rest = math.pi / case.tether.length * math.sqrt(case.tension.value / rho)
    if step_size is None:
        step_size = case.exudyn.step_size or (2.0 * math.pi / omega_rest) / 400.0
    per_sample = max(1, math.ceil(duration / step_size / (samples - 1)))
    if steps_per_sample is not None:
        per_sample = int(steps_per_sample)
    n_steps = per_sample * (samples - 1)
    step_size = duration / n_steps
    cmap = cable_map(case, convention)
    flow = flow_speed(case.fluid) if case.fluid is not None else None
    model = build_uniform(
        case,
        cmap,
        elements,
        dim,
        flow=flow,
        initial_midspan=a,
        initial_midspan_out=a_out,
        damping=damping_coefficient(case),
    )
    mid = model.nodes[elements // 2]
    sensor = model.mbs.AddSensor(
        SensorNode(
            nodeNumber=mid,
            storeInternal=True,
            writeToFile=False,
            outputVariableType=exu.OutputVariableType.Displacement,
        )
    )
    run = solve_dynamic(
        model.mbs,
        steps=n_steps,
        duration=duration,
        spectral_radius=spectral_radius,
        amplitude=max(abs(a), abs(a_out)),
        length=cmap.reference_length,
        what="Exudyn time integration",
        elements=elements,
        output_dir=output_dir,
    )
    data = model.mbs.GetSensorStoredData(sensor)
    t_grid = np.linspace(0.0, duration, samples)
    step_of = np.rint(data[:, 0] / step_size).astype(int)
    rows = np.searchsorted(step_of, np.arange(samples) * per_sample)
    if rows.max() >= len(step_of) or np.any(step_of[rows] != np.arange(samples) * per_sample):
        raise SolveError("Exudyn sensor history does not hold every output step")
    midspan = data[rows, 2]
    midspan_out = data[rows, 3] if dim == 3 else np.zeros(samples)
    return ExudynTransient(
        t_grid, midspan, midspan_out, step_size, elements, run.wall, run.newton_tolerance
    )


#: Largest amplitude-dependent (stretching) frequency shift accepted for a "linear"
#: release: sets the default perturbation of the rotating transient. Small, because a
#: spinning tether has other geometric nonlinearities of the same order (a radially
#: free tip mass moving in as the tether bows out lowered out-of-plane omega_1 by 8x
#: the stretching estimate on a 100 km tether with a 2.5 t tip: -7.8e-6 at a = 9 m).
LINEAR_SHIFT = 1e-8


def stretching_shift(
    axial_stiffness: float, tension: float, length: float, amplitude: float
) -> float:
    """Relative frequency shift of a taut string released from a sin(pi s/L) [-].

    The stretch of the deflected string raises the tension uniformly (quasi-static
    axial response, axial waves much faster than transverse) by
    dT = EA/(2L) int w_s^2 ds = EA pi^2 q^2/(4 L^2) for w = q(t) sin(pi s/L), so the
    modal equation is Duffing's, q'' + omega_0^2 q + beta q^3 = 0 with
    beta = EA pi^4/(4 rho L^4), omega_0^2 = pi^2 T/(rho L^2). Lindstedt-Poincare:
    omega = omega_0 (1 + 3 eps/8 - 21 eps^2/256 + ...), eps = beta a^2/omega_0^2, so

        omega/omega_0 - 1 = 3 EA pi^2 a^2 / (32 T L^2)  (+ O(shift^2): -0.58 shift^2).

    Parameters
    ----------
    axial_stiffness : float [N]
    tension : float [N]
        For bending stiffness or another tension field, T = rho L^2 omega_0^2/pi^2.
    length : float [m]
    amplitude : float [m]

    Returns
    -------
    float [-]
    """
    return 3.0 * axial_stiffness * math.pi**2 * amplitude**2 / (32.0 * tension * length**2)


def duffing_shift(shift: float) -> float:
    """Relative frequency shift [-] of the released string to second order in the
    first-order shift s = :func:`stretching_shift`: Lindstedt-Poincare for
    q'' + omega_0^2 q + beta q^3 = 0 from rest at q = a, eps = beta a^2/omega_0^2 =
    8 s/3: omega/omega_0 - 1 = 3 eps/8 - 21 eps^2/256 (+ 81 eps^3/2048 ...)
    = s - (7/12) s^2 (+ 0.75 s^3)."""
    return shift - 7.0 / 12.0 * shift**2


def linear_amplitude(axial_stiffness: float, tension: float, length: float) -> float:
    """Perturbation amplitude [m] of a linear release: 1e-4 L, or less so that
    :func:`stretching_shift` stays at :data:`LINEAR_SHIFT` (EA/T above ~0.3)."""
    limit = length * math.sqrt(32.0 * LINEAR_SHIFT * tension / (3.0 * math.pi**2 * axial_stiffness))
    return min(1e-4 * length, limit)
