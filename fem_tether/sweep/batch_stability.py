"""The ``stability`` analysis over many sweep points at once: a Floquet stability chart.

The point path (:func:`fem_tether.sweep.point.solve_point`) runs the ``stability``
analysis of each point in full: its Floquet multipliers, the DOP853 consistency check,
the one-mode Mathieu verification and a 40 x 40 chart at its c_0 -- a chart per point.
A sweep over (lambda, mu) *is* a chart, so this executor computes per point only what
the rows hold:

- points are grouped by everything but the pulsation (mu, lambda) (one group: one line
  at one c_0, a whole chart); the group's Galerkin model, omega_1 and tolerances are
  built once (the matrices do not depend on the pulsation);
- each pulsating point gets the RK4 step count the point path gives it
  (:func:`fem_tether.stability.rk4_steps` at its own mu and lambda; all of them from one
  stacked eigenvalue call, :func:`fem_tether.stability.rk4_step_counts`), and all the
  group's pulsating points share one batched RK4 monodromy
  (:func:`fem_tether.stability.monodromy_points`, each point with its own lambda and
  steps): a point's arithmetic does not depend on the batch, so its multipliers are
  those of the point path bit for bit;
- a steady point (mu = 0) is the analysis's steady result (eigenvalues of the steady
  system, period 2 pi / omega_1) and its exact-string verification check;
- the one-mode Mathieu verification does not depend on mu or lambda (it picks its own
  at the line's c_0): it runs once per group and decides the exit code of the group's
  pulsating points, as it does for each point on the point path. The DOP853 check is a
  consistency check (no exit code) and the chart a not-verified diagnostic: left out.

Rows: the ``stability.<key>`` outputs of :data:`OUTPUTS` (the analysis's results.json
fragment without the chart); a point that is bad input or has no solution (divergence)
goes through the point path (it stops there before any chart).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from fem_tether.errors import CaseError, SolveError
from fem_tether.sweep.batch import BatchExecutor
from fem_tether.sweep.expand import SweepPoint
from fem_tether.sweep.point import (
    PointOutcome,
    failure_reason,
    output_values,
    point_case,
    solve_point,
)
from fem_tether.vocabulary import EXIT_CHECK_FAILED, EXIT_OK

#: The analysis's results.json keys this executor produces (``stability.<key>``).
KEYS = (
    "max_floquet_multiplier",
    "stable",
    "multipliers_abs",
    "floquet_exponent",
    "period",
    "modes",
    "rk4_steps",
    "omega1",
    "frequency_ratio",
    "steady_flow",
    "divergence_speed",
    "max_speed",
)
OUTPUTS = tuple(f"stability.{key}" for key in KEYS)


#: The keys that vary inside a group: the pulsation (mu, lambda) of one line.
PULSATION_KEYS = ("pulsation_amplitude", "pulsation_frequency")


def group_key(point: SweepPoint) -> str:
    """The point's tables without ``fluid.pulsation_amplitude`` and
    ``fluid.pulsation_frequency`` (one line at one c_0: a whole chart)."""
    tables = dict(point.tables)  # shallow: only the fluid table changes
    fluid = tables.get("fluid")
    if isinstance(fluid, dict):
        tables["fluid"] = {k: v for k, v in fluid.items() if k not in PULSATION_KEYS}
    return json.dumps(tables, sort_keys=True)


def floquet_column(model, amplitudes, frequency: float, steps: int) -> list:
    """Floquet results of several mu at one lambda and one RK4 step count.

    The same monodromy and multipliers as :func:`fem_tether.stability.floquet_multipliers`
    with ``steps`` given, batched over mu.
    """
    return floquet_points(model, amplitudes, frequency, steps)


def floquet_points(model, amplitudes, frequencies, steps) -> list:
    """Floquet results of several (mu, lambda) points, each with its own RK4 steps.

    One batched RK4 monodromy over all the points (:func:`fem_tether.stability.
    monodromy_points`, the kernel of the 40 x 40 chart): point p is
    :func:`fem_tether.stability.floquet_multipliers` at (mu_p, lambda_p) with
    ``steps[p]`` given (the same arithmetic).
    """
    from fem_tether.stability import floquet_result, monodromy_points

    mus, lams, counts = np.broadcast_arrays(
        np.asarray(amplitudes, dtype=float),
        np.asarray(frequencies, dtype=float),
        np.asarray(steps, dtype=int),
    )
    phis = monodromy_points(model, mus, lams, counts)
    return [
        floquet_result(phi, float(lam), int(n))
        for phi, lam, n in zip(phis, lams.ravel(), counts.ravel(), strict=True)
    ]


def _fragment(res, model, params, omega1: float, steady: bool) -> dict:
    """The analysis's results.json fragment (``fem_tether.analyses.stability.run``), no chart."""
    fragment = {
        "max_floquet_multiplier": res.max_abs,
        "stable": res.stable,
        "multipliers_abs": np.abs(res.multipliers).tolist(),
        "floquet_exponent": res.exponent,
        "period": res.period,
        "modes": model.modes,
        "rk4_steps": res.steps,
        "omega1": omega1,
        "frequency_ratio": 0.0 if steady else params.pulsation_frequency / omega1,
        "steady_flow": steady,
        "divergence_speed": params.divergence_speed,
        "max_speed": params.max_speed,
    }
    if steady:
        for key in ("rk4_steps", "frequency_ratio"):
            fragment.pop(key)
    return {"stability": fragment}


def _outcome(point: SweepPoint, checks: list, results: dict, outputs) -> PointOutcome:
    failed = [c.name for c in checks if c.kind == "verification" and not c.passed]
    return PointOutcome(
        point.index,
        point.key,
        EXIT_CHECK_FAILED if failed else EXIT_OK,
        failure_reason(failed),
        output_values(results, outputs),
    )


@dataclass(frozen=True)
class _Line:
    """What the points of one :func:`group_key` share whatever their (mu, lambda): the
    Galerkin model (its matrices do not depend on the pulsation), omega_1 and the
    tolerances (built once, not per point)."""

    model: object
    omega1: float
    tolerances: object


def solve(points: Sequence[SweepPoint], outputs: Sequence[str]) -> list[PointOutcome]:
    """One group of :func:`group_key` (module docstring): the points' outcomes."""
    from fem_tether.analyses.stability import mathieu_check, steady_check, steady_result
    from fem_tether.checks import Check
    from fem_tether.galerkin import FlowParameters, GalerkinModel, check_divergence
    from fem_tether.stability import rk4_step_counts

    out: list[PointOutcome] = []
    lines: dict[str, _Line] = {}  # group_key -> the line (any points may be passed)
    pulsating: dict[str, list] = {}  # group_key -> [(point, params)]
    steady: dict[str, tuple] = {}  # group_key -> (steady result, its checks)
    for point in points:
        try:
            case = point_case(point)  # validated once, when the sweep was expanded
            params = FlowParameters.from_case(case)
            check_divergence(params)
        except (CaseError, SolveError):
            out.append(solve_point(point, outputs))  # its message, as `run` words it
            continue
        key = group_key(point)
        line = lines.get(key)
        if line is None:
            omega1 = float(params.exact_omega(1))
            line = lines[key] = _Line(GalerkinModel.from_case(case), omega1, case.tolerances)
        if params.pulsation_amplitude == 0.0 or params.pulsation_frequency == 0.0:
            if key not in steady:  # the steady line's result: the same at every lambda
                res = steady_result(line.model, line.omega1)
                check = steady_check(line.model, res, line.tolerances)
                steady[key] = (res, [check] if isinstance(check, Check) else [])
            res, checks = steady[key]
            fragment = _fragment(res, line.model, params, line.omega1, True)
            out.append(_outcome(point, checks, fragment, outputs))
            continue
        pulsating.setdefault(key, []).append((point, params))
    for key, members in pulsating.items():
        line = lines[key]
        # the Mathieu check picks its own (mu, lambda) at the line's c_0: once per line
        mathieu = mathieu_check(line.model, line.tolerances)
        checks = [mathieu] if isinstance(mathieu, Check) else []
        amplitudes = np.array([p.pulsation_amplitude for _, p in members])
        frequencies = np.array([p.pulsation_frequency for _, p in members])
        # each point's own steps (rk4_steps at its mu and lambda), all in one batch
        steps = rk4_step_counts(line.model, amplitudes, frequencies)
        results = floquet_points(line.model, amplitudes, frequencies, steps)
        for (point, params), res in zip(members, results, strict=True):
            fragment = _fragment(res, line.model, params, line.omega1, False)
            out.append(_outcome(point, checks, fragment, outputs))
    return sorted(out, key=lambda o: o.index)


EXECUTOR = BatchExecutor("stability", OUTPUTS, group_key, solve)


#: The swept keys of a stability chart: lambda [rad/s] and mu [-].
CHART_PARAMETERS = ("fluid.pulsation_frequency", "fluid.pulsation_amplitude")


def is_chart(plan) -> bool:
    """Whether a sweep is a stability chart: a product grid of lambda and mu (either
    order) collecting ``stability.floquet_exponent`` and ``stability.omega1``."""
    return (
        plan.grid == "product"
        and set(plan.parameters) == set(CHART_PARAMETERS)
        and len(plan.parameters) == 2
        and {"stability.floquet_exponent", "stability.omega1"} <= set(plan.outputs)
    )


def chart_from_rows(plan, rows):
    """The rows of a stability-chart sweep (:func:`is_chart`) -> a
    :class:`fem_tether.stability.StabilityChart`.

    ``max_multiplier[i, j]`` is the largest |multiplier| per pulsation period
    2 pi / lambda_j at mu_i: exp(exponent 2 pi / lambda) from
    ``stability.floquet_exponent`` (for a pulsating point the multiplier itself, to
    round-off; at mu = 0 the steady line's decay over one pulsation period, what the
    analysis's chart holds there); inf where a point has no solution (divergence).
    ``frequency_ratio`` is lambda / omega_1 with the points' ``stability.omega1``.

    Raises
    ------
    ValueError
        The points do not share one omega_1 (not one line at one c_0).
    """
    from fem_tether.stability import StabilityChart

    lam_key, mu_key = CHART_PARAMETERS
    lams = sorted({float(r[lam_key]) for r in rows})
    mus = sorted({float(r[mu_key]) for r in rows})
    omega1 = {float(r["stability.omega1"]) for r in rows if r.get("stability.omega1") is not None}
    if len(omega1) != 1:
        raise ValueError(f"a stability chart has one omega_1, these rows have {sorted(omega1)}")
    grid = np.full((len(mus), len(lams)), np.inf)
    for r in rows:
        exponent = r.get("stability.floquet_exponent")
        if exponent is None:
            continue
        lam = float(r[lam_key])
        grid[mus.index(float(r[mu_key])), lams.index(lam)] = np.exp(
            float(exponent) * 2.0 * np.pi / lam
        )
    tables = plan.points[0].tables
    (w1,) = omega1
    return StabilityChart(
        np.array(lams) / w1,
        np.array(mus),
        grid,
        w1,
        float(tables["fluid"]["velocity"]),
        int(tables["transient"]["modes"]),
        float(tables["tether"].get("damping_ratio", 0.0)),
    )


__all__ = [
    "KEYS",
    "OUTPUTS",
    "EXECUTOR",
    "CHART_PARAMETERS",
    "PULSATION_KEYS",
    "group_key",
    "floquet_column",
    "floquet_points",
    "solve",
    "is_chart",
    "chart_from_rows",
]
