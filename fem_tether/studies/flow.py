"""Section III of the paper: the Galerkin flow model against exact solutions.

- Steady flow: the frequencies of the quadratic eigenproblem (s^2 I + s c_0 G + K) q = 0
  of the Galerkin model (corrected eq. 27) with N = 4 and 16 modes against the exact
  pinned-pinned string with flow (:func:`fem_tether.exact.fluid_string_omega`) and the
  paper's eq. (30) (no gyroscopic term); the convergence in N with its measured order
  (3 expected: the sine basis is not the travelling flow mode shape), the one
  verification check of the section; the eq. (30) error against the flow speed.
- The Floquet exponent of a pulsating case over the number of modes N (slow: the c_dot
  coupling entries decay like 1/n).
- The stability chart of the Fig. 6 line as a sweep (:func:`chart_sweep`, the bundled
  ``cases/sweeps/stability-chart-fig6.toml``, solved by the stability analysis's batch
  executor :mod:`fem_tether.sweep.batch_stability`).

``run()`` returns a :class:`FlowStudy`; no plotting.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from fem_tether import exact
from fem_tether.checks import Check, make_check
from fem_tether.galerkin import FlowParameters, steady_flow_omega
from fem_tether.model import Case

__all__ = [
    "REFERENCE",
    "ORDER_MODES",
    "TABLE_MODES",
    "EXPECTED_ORDER",
    "ORDER_TOLERANCE",
    "FLOQUET_MODES",
    "SPEEDS",
    "SteadyFlowStudy",
    "FloquetConvergence",
    "FlowStudy",
    "exact_omega",
    "eq30_omega",
    "steady_flow",
    "floquet_convergence",
    "CHART_SWEEP",
    "CHART_CASE",
    "chart_sweep",
    "run",
]

#: Reference line of the study (the hose of the bundled flow cases).
REFERENCE = FlowParameters(
    length=100.0,
    tension=40.0,
    tether_mass_per_length=0.5,
    fluid_mass_per_length=0.3,
    axial_stiffness=1.0e5,
    velocity=5.0,
)
#: Numbers of modes N the order in N is fitted over.
ORDER_MODES = (16, 32, 64, 128)
#: Numbers of modes N tabulated.
TABLE_MODES = (4, 8, 16, 32, 64, 128)
EXPECTED_ORDER = 3.0
ORDER_TOLERANCE = 0.1
#: Numbers of modes of the Floquet convergence.
FLOQUET_MODES = (3, 4, 6, 8, 12, 16, 24)
#: Flow speeds of the eq. (30) table [m/s].
SPEEDS = (0.0, 1.0, 2.0, 5.0, 8.0, 10.0, 11.0)


def exact_omega(p: FlowParameters, n, velocity=None) -> np.ndarray:
    """Exact pinned-pinned string with flow, mode(s) ``n`` [rad/s] (speed default p's)."""
    return p.exact_omega(n, velocity)


def eq30_omega(p: FlowParameters, n, velocity=None) -> np.ndarray:
    """The paper's eq. (30) (no gyroscopic term), mode(s) ``n`` [rad/s]."""
    c = p.velocity if velocity is None else velocity
    return exact.fluid_string_omega_no_gyro(
        n, p.length, p.tension, p.tether_mass_per_length, p.fluid_mass_per_length, c
    )


@dataclass(frozen=True)
class SteadyFlowStudy:
    """Steady-flow eigenvalues of the Galerkin model against the exact string with flow.

    Attributes
    ----------
    params : FlowParameters
    exact, eq30, galerkin_4, galerkin_16 : ndarray [rad/s], modes 1-4
    table_modes : ndarray of int
        N of ``errors``.
    errors : ndarray [-], shape (len(table_modes), 2)
        |omega_N - omega_exact| / omega_exact of modes 1 and 2.
    observed_orders : ndarray [-], shape (2,)
        -slope of log error vs log N over ``ORDER_MODES``, modes 1 and 2.
    speeds : ndarray [m/s]
    exact_vs_speed, eq30_vs_speed : ndarray [rad/s]
        omega_1 at each speed, exact and eq. (30).
    """

    params: FlowParameters
    exact: np.ndarray
    eq30: np.ndarray
    galerkin_4: np.ndarray
    galerkin_16: np.ndarray
    table_modes: np.ndarray
    errors: np.ndarray
    observed_orders: np.ndarray
    speeds: np.ndarray
    exact_vs_speed: np.ndarray
    eq30_vs_speed: np.ndarray


@dataclass(frozen=True)
class FloquetConvergence:
    """The largest Floquet multiplier and the exponent of one case over N.

    Attributes
    ----------
    case : Case
    modes : ndarray of int
    max_multiplier : ndarray [-]
    exponent : ndarray [1/s]
    """

    case: Case
    modes: np.ndarray
    max_multiplier: np.ndarray
    exponent: np.ndarray

    def exponent_at(self, n: int) -> float:
        """The exponent with ``n`` modes [1/s] (n among ``modes``)."""
        return float(self.exponent[list(self.modes).index(n)])


@dataclass(frozen=True)
class FlowStudy:
    """The steady-flow study, the optional Floquet convergence and the checks."""

    steady: SteadyFlowStudy
    floquet: FloquetConvergence | None
    checks: tuple[Check, ...]


def steady_flow(params: FlowParameters = REFERENCE) -> SteadyFlowStudy:
    """Galerkin steady-flow eigenvalues, their convergence in N and eq. (30)."""
    n = np.arange(1, 5)
    ex = exact_omega(params, n)
    errors = np.array(
        [
            [abs(steady_flow_omega(params, m)[k] - ex[k]) / ex[k] for k in (0, 1)]
            for m in TABLE_MODES
        ]
    )
    sel = np.isin(TABLE_MODES, ORDER_MODES)
    rates = np.array(
        [
            -np.polyfit(np.log(np.array(TABLE_MODES)[sel]), np.log(errors[sel, k]), 1)[0]
            for k in (0, 1)
        ]
    )
    return SteadyFlowStudy(
        params,
        ex,
        eq30_omega(params, n),
        steady_flow_omega(params, 4)[:4],
        steady_flow_omega(params, 16)[:4],
        np.array(TABLE_MODES),
        errors,
        rates,
        np.array(SPEEDS),
        np.array([float(exact_omega(params, 1, c)) for c in SPEEDS]),
        np.array([float(eq30_omega(params, 1, c)) for c in SPEEDS]),
    )


def order_check(steady: SteadyFlowStudy) -> Check:
    """The measured order in N of mode 1 (verification, 3 expected)."""
    return make_check(
        "flow.galerkin.steady_omega_1.order_in_modes",
        "verification",
        steady.observed_orders[0],
        EXPECTED_ORDER,
        ORDER_TOLERANCE,
        ceiling=ORDER_TOLERANCE,
        error_model="least-squares slope of log error vs log N on the exact "
        "gyroscopic string; pre-asymptotic curvature of the log-log line",
    )


def floquet_convergence(case: Case, modes=FLOQUET_MODES) -> FloquetConvergence:
    """Largest multiplier and Floquet exponent of a pulsating ``case`` over ``modes``."""
    from fem_tether.galerkin import GalerkinModel
    from fem_tether.stability import floquet_multipliers

    results = [floquet_multipliers(GalerkinModel.from_case(case, n)) for n in modes]
    return FloquetConvergence(
        case,
        np.array(modes),
        np.array([r.max_abs for r in results]),
        np.array([r.exponent for r in results]),
    )


#: The bundled sweep of the stability chart, and the case whose line it charts.
CHART_SWEEP = "stability-chart-fig6"
CHART_CASE = "flow-fig6-growing"


def chart_sweep(spec=CHART_SWEEP, workers: int = 1):
    """The stability chart of a chart sweep (default the bundled :data:`CHART_SWEEP`).

    The sweep's points (lambda x mu) through the sweep machinery, solved by the
    stability analysis's batch executor (the rows of ``fem-tether run`` at each point),
    read back as a :class:`fem_tether.stability.StabilityChart`
    (:func:`fem_tether.sweep.batch_stability.chart_from_rows`).

    Parameters
    ----------
    spec : str, path or mapping
        A sweep file, a bundled sweep's name or the tables (lambda and mu on a product
        grid; outputs ``stability.floquet_exponent`` and ``stability.omega1``).
    workers : int
        Processes for the sweep's groups (1: in this process).

    Returns
    -------
    StabilityChart

    Raises
    ------
    CaseError
        The sweep is not a stability chart.
    """
    from fem_tether.errors import CaseError
    from fem_tether.sweep.batch_stability import chart_from_rows, is_chart
    from fem_tether.sweep.expand import load_sweep
    from fem_tether.sweep.run import collect

    plan = load_sweep(spec, origin="studies.flow")
    if not is_chart(plan):
        raise CaseError(
            f"{plan.source}: not a stability chart: expected a product grid of "
            "fluid.pulsation_frequency and fluid.pulsation_amplitude with outputs "
            "stability.floquet_exponent and stability.omega1"
        )
    return chart_from_rows(plan, collect(plan, workers=workers).rows)


def run(params: FlowParameters = REFERENCE, floquet_case: Case | None = None) -> FlowStudy:
    """The flow study.

    Parameters
    ----------
    params : FlowParameters
        The steady line (default :data:`REFERENCE`; the report passes a steady case's).
    floquet_case : Case, optional
        A pulsating case whose Floquet exponent is converged in N; None: not done.

    Returns
    -------
    FlowStudy
    """
    steady = steady_flow(params)
    floquet = None if floquet_case is None else floquet_convergence(floquet_case)
    return FlowStudy(steady, floquet, (order_check(steady),))
