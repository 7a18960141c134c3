"""Exudyn engine helpers shared by every model of the package.

Quiet runs that write no files (:func:`quiet`, :func:`settings`), Newton's increment test
(:func:`set_newton_increment_test`), the fixed-step generalized-alpha integration every
time-domain model runs (:func:`solve_dynamic`), the rigid-body threshold of the contract
and the consistent mass of one cubic Hermite (ANCF cable) element.
"""

from __future__ import annotations

import contextlib
import io
import time
from dataclasses import dataclass
from typing import Literal

import numpy as np

from fem_tether.errors import ConvergenceError
from fem_tether.limits import RIGID_FRACTION

Convention = Literal["contract", "galerkin"]
Plane = Literal["in_plane", "out_of_plane"]

#: Relative threshold on omega^2 below which a mode is rigid-body (the contract's, one home).
RIGID_BODY_THRESHOLD = RIGID_FRACTION


@contextlib.contextmanager
def quiet():
    """Silence Exudyn's console output (C++ side and Python prints)."""
    import exudyn as exu

    previous = exu.config.printToConsole
    exu.config.printToConsole = False
    buffer = io.StringIO()
    try:
        with contextlib.redirect_stdout(buffer):
            yield
    finally:
        exu.config.printToConsole = previous


def settings(output_dir=None):
    """Simulation settings that write no files and print nothing."""
    import exudyn as exu

    ss = exu.SimulationSettings()
    ss.solution.file.write = False
    ss.solution.sensors.active = True
    ss.show.computationTime = False
    ss.show.statistics = False
    ss.show.globalTimers = False
    ss.timeIntegration.verboseMode = 0
    ss.staticSolver.verboseMode = 0
    if output_dir is not None:
        ss.solution.solverInformationFileName = str(output_dir / "exudyn_solver_information.txt")
        ss.solution.file.name = str(output_dir / "exudyn_solution.txt")
    return ss


#: Newton's convergence test of the time integration: every iteration's coordinate
#: increment below this fraction of the release amplitude (Exudyn's residual mode 1).
NEWTON_INCREMENT = 1e-8


def set_newton_increment_test(ss, amplitude: float, length: float) -> float:
    """Let Newton converge on its coordinate increments, not on the force residual.

    Exudyn's default test is ``|r| <= absoluteTolerance`` or ``|r|/|r_0| <=
    relativeTolerance`` on the L2 norm of the force residual r [N]. That norm mixes
    the axial forces, whose round-off is eps EA per unit strain (|r| cannot fall below
    ~4 eps EA sqrt(n): measured, EA = 1e6 ... 1.4e10 N), with transverse forces of
    T (n pi/L)^2 a L/N. A fixed absolute tolerance (1e-8 T) then lies below the floor
    once EA/T exceeds ~1e6 and every step stalls ("time integration failed" at any step
    size: a 64 m hose with EA/T = 1.8e7); one above the floor lets unconverged transverse
    motion pass when the release is small (a spinning tether with EA/T = 1e8, a/L = 1e-7:
    frequencies 1.5e-3 off); and the relative test is measured against the predictor's
    residual, which for a spinning stiff cable is huge (2e8 N at EA = 1e10 N). The
    increment test (``residualMode = 1``, both tolerances equal as Exudyn asks)
    accepts an iterate whose coordinates moved by less than NEWTON_INCREMENT x the
    release amplitude [m]: the axial round-off moves them by only ~eps L/N, so the test is
    reachable at any EA, and it bounds the transverse error directly.

    The increments cannot fall below the round-off of the coordinates, eps times the
    positions (~L): the tolerance is at least 100 eps L (a linear release of a stiff
    spinning tether, a/L = 1.6e-8, made 1e-8 a fall below it and Newton fail).

    Parameters
    ----------
    ss : exudyn.SimulationSettings
    amplitude : float [m]
        Release amplitude (> 0).
    length : float [m]
        Size of the coordinates (the tether's length).

    Returns
    -------
    float [m]
        The increment tolerance.
    """
    tolerance = max(
        NEWTON_INCREMENT * float(amplitude), 100.0 * float(np.finfo(float).eps) * float(length)
    )
    newton = ss.timeIntegration.newton
    newton.residualMode = 1
    newton.relativeTolerance = tolerance
    newton.absoluteTolerance = tolerance
    return tolerance


@dataclass(frozen=True)
class DynamicRun:
    """What :func:`solve_dynamic` reports besides the sensors' stored histories.

    Parameters
    ----------
    step_size : float [s]
        duration / steps.
    newton_tolerance : float [m]
        Newton's increment tolerance (:func:`set_newton_increment_test`).
    wall : float [s]
        Wall time of assembly and integration.
    """

    step_size: float
    newton_tolerance: float
    wall: float


def solve_dynamic(
    mbs,
    *,
    steps: int,
    duration: float,
    spectral_radius: float,
    amplitude: float,
    length: float,
    what: str,
    elements: int,
    output_dir=None,
    modified_newton: bool = True,
    newmark: bool = False,
) -> DynamicRun:
    """Assemble ``mbs`` and integrate it from t = 0 to ``duration`` in ``steps`` equal steps.

    Generalized-alpha with spectral radius ``spectral_radius`` (1: the trapezoidal rule),
    fixed steps (a Newton failure must raise, not crawl on with tiny steps), Newton's
    increment test at ``amplitude`` (:func:`set_newton_increment_test`), every step
    stored in the sensors (``storeInternal``), nothing printed or written.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        The built, not yet assembled, system.
    steps : int
    duration : float [s]
    spectral_radius : float [-]
    amplitude : float [m]
        Size of the motion Newton's increments are measured against.
    length : float [m]
        Size of the coordinates.
    what : str
        The run's name in the error message (``"Exudyn harmonic run"``).
    elements : int
        The model's number of elements (in the error message).
    output_dir : path, optional
        Where Exudyn's solver information goes (:func:`settings`).
    modified_newton : bool
        Modified Newton (Jacobian kept while it converges).
    newmark : bool
        Newmark's method with index-2 constraints (needs ``spectral_radius = 1``; the
        index-3 form drifts off with the undamped trapezoidal rule).

    Raises
    ------
    ConvergenceError
        Exudyn's integration failed.
    """
    import exudyn as exu

    step_size = duration / steps
    ss = settings(output_dir)
    ss.timeIntegration.numberOfSteps = steps
    ss.timeIntegration.endTime = duration
    ss.timeIntegration.generalizedAlpha.spectralRadius = spectral_radius
    ss.timeIntegration.generalizedAlpha.useIndex2Constraints = newmark
    ss.timeIntegration.generalizedAlpha.useNewmark = newmark
    if modified_newton:
        ss.timeIntegration.newton.useModifiedNewton = True
    ss.timeIntegration.adaptiveStep = False
    # Eigen's sparse LU: the cable's Jacobian is banded (a dense LU costs n^3/3 per update
    # and n^2 per Newton iteration; measured 1.45x faster on the 16-element spinning
    # tether, 102 coordinates)
    ss.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    newton_tolerance = set_newton_increment_test(ss, amplitude, length)
    ss.solution.sensors.writePeriod = step_size
    start = time.perf_counter()
    with quiet():
        mbs.Assemble()
        try:
            ok = mbs.SolveDynamic(ss, solverType=exu.DynamicSolverType.GeneralizedAlpha)
        except exu.SolverError:
            ok = False
    wall = time.perf_counter() - start
    if not ok:
        raise ConvergenceError(f"{what} failed (h = {step_size:g} s, {elements} elements)")
    return DynamicRun(step_size, newton_tolerance, wall)


def hermite_element_mass(length: float, mass_per_length: float) -> np.ndarray:
    """Consistent mass [kg, kg m, kg m^2] of one scalar cubic Hermite element, dofs
    (w0, w0', w1, w1'), of length ``length`` [m] and ``mass_per_length`` [kg/m]."""
    le = length
    return (
        mass_per_length
        * le
        / 420.0
        * np.array(
            [
                [156.0, 22.0 * le, 54.0, -13.0 * le],
                [22.0 * le, 4.0 * le**2, 13.0 * le, -3.0 * le**2],
                [54.0, 13.0 * le, 156.0, -22.0 * le],
                [-13.0 * le, -3.0 * le**2, -22.0 * le, 4.0 * le**2],
            ]
        )
    )


def hermite_density_correction(length: float, deviation) -> np.ndarray:
    """Consistent mass [kg, kg m, kg m^2] of a density deviation over one cubic Hermite
    element, dofs (w0, w0', w1, w1'): int_0^l S^T delta(x) S dx.

    An Exudyn cable element has one ``massPerLength``; a tapered section's density
    varies within the element. With the element's mean density in the cable, this
    matrix of the linear remainder delta(x) = rho(x) - mean restores the exact
    consistent mass (5-point Gauss: exact for S^T delta S, degree 7), and with it the
    cable's order 6 (the mean alone converges at order 2: measured 3.7e-4 on mode 1 of
    a 20 km tapered rotating tether at 48 elements).

    Parameters
    ----------
    length : float [m]
        Element reference length.
    deviation : callable
        delta(xi) [kg/m] per reference length at xi in [0, 1] (vectorised).
    """
    gx, gw = np.polynomial.legendre.leggauss(5)
    xi = 0.5 * (gx + 1.0)
    wq = 0.5 * gw * length * np.asarray(deviation(xi), float)
    le = length
    shape = np.array(
        [
            1 - 3 * xi**2 + 2 * xi**3,
            le * (xi - 2 * xi**2 + xi**3),
            3 * xi**2 - 2 * xi**3,
            le * (-(xi**2) + xi**3),
        ]
    )
    return (shape * wq) @ shape.T
