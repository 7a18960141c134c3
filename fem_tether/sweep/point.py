"""One sweep point through the pipeline of ``fem-tether run`` -> a :class:`PointOutcome`.

:func:`solve_point` is what every executor runs (a plain function of picklable data, so
a process pool and a Dask cluster run the same thing): it validates the point's tables
with :func:`fem_tether.cases.parse_case` and solves them with
:func:`fem_tether.pipeline.solve_case`, the code path of ``fem-tether run``. Any
failure becomes the point's exit code and reason, never an exception.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from fem_tether.errors import CaseError, internal_error_message
from fem_tether.sweep.expand import SweepPoint
from fem_tether.vocabulary import (
    EXIT_BAD_INPUT,
    EXIT_CHECK_FAILED,
    EXIT_INTERNAL,
    EXIT_NO_SOLUTION,
    EXIT_OK,
    PLANES,
)

#: Output groups computed from a solved point's data, not read from results.json.
COMPUTED_GROUPS = ("perturbation_terms", "continuum")

#: The ``status`` column: the exit code in words.
STATUS = {
    EXIT_OK: "ok",
    EXIT_CHECK_FAILED: "check failed",
    EXIT_BAD_INPUT: "bad input",
    EXIT_NO_SOLUTION: "no solution",
    EXIT_INTERNAL: "internal error",
}


@dataclass(frozen=True, eq=False)
class PointOutcome:
    """What one point produced (the row of the table, and the shapes for tracking).

    Attributes
    ----------
    index : int
    key : str
        The point's content hash (:func:`fem_tether.sweep.expand.point_key`).
    exit_code : int
        The contract's code for this point alone.
    reason : str
        Why it failed ("" when every verification check passed): the solver's message,
        or the failed checks.
    values : dict
        Output column -> value (float, int, bool or str).
    modes : dict
        Plane -> ``{"omega": [...], "shapes": [[...]]}``, shapes on the common stations of
        :mod:`fem_tether.sweep.tracking`; empty when unsolved.
    """

    index: int
    key: str
    exit_code: int
    reason: str
    values: dict = field(default_factory=dict)
    modes: dict = field(default_factory=dict)

    @property
    def status(self) -> str:
        """The exit code in words (:data:`STATUS`)."""
        return STATUS.get(self.exit_code, str(self.exit_code))

    def to_record(self) -> dict:
        """A JSON-ready record (what the resume files hold)."""
        return {
            "index": self.index,
            "key": self.key,
            "exit_code": self.exit_code,
            "reason": self.reason,
            "values": self.values,
            "modes": self.modes,
        }

    @classmethod
    def from_record(cls, record: Mapping[str, Any]) -> PointOutcome:
        """The inverse of :meth:`to_record`."""
        return cls(
            int(record["index"]),
            str(record["key"]),
            int(record["exit_code"]),
            str(record["reason"]),
            dict(record["values"]),
            dict(record["modes"]),
        )


def _path(results: Mapping, path: str) -> Any:
    node: Any = results
    for part in path.split("."):
        if not isinstance(node, Mapping) or part not in node:
            return None
        node = node[part]
    return node


def _scalar(value: Any) -> bool:
    return isinstance(value, (bool, int, float, str))


def _columns(name: str, value: Any, out: dict) -> None:
    """A results.json value -> columns: a scalar as it is, a list of scalars as
    ``name_1``, ``name_2``, ..., a table by its keys."""
    if _scalar(value):
        out[name] = value
    elif isinstance(value, list) and all(_scalar(v) for v in value):
        for i, v in enumerate(value):
            out[f"{name}_{i + 1}"] = v
    elif isinstance(value, Mapping):
        for key, v in value.items():
            _columns(f"{name}.{key}", v, out)


def output_values(results: Mapping, outputs: Sequence[str]) -> dict:
    """The output columns of one solved point (see ``sweep.outputs`` in the README).

    A results.json path the point does not have gives no column at that point (an empty
    cell in the table).
    """
    out: dict = {}
    for item in outputs:
        if item in COMPUTED_GROUPS:
            continue  # point_values
        if item == "frequencies":
            for plane in PLANES:
                omega = _path(results, f"modal.{plane}.fem.omega") or []
                for i, w in enumerate(omega):
                    out[f"{plane}.omega_{i + 1}"] = float(w)
        elif item == "checks":
            checks = results.get("checks", [])
            out["checks.verification_failed"] = sum(
                1 for c in checks if c["kind"] == "verification" and not c["passed"]
            )
            for c in checks:
                out[f"check.{c['name']}"] = bool(c["passed"])
        else:
            value = _path(results, item)
            if value is not None:
                _columns(item, value, out)
    return out


def _series(name: str, values, out: dict) -> None:
    """An array -> columns ``name_1``, ``name_2``, ... (floats)."""
    for i, v in enumerate(values):
        out[f"{name}_{i + 1}"] = float(v)


def perturbation_terms(result) -> dict:
    """The ``perturbation_terms`` output group of one solved point (README).

    The terms of the series as the point's perturbation analysis computed them (its
    ``AnalysisOutput.data``), per plane and mode, every mode (also where omega*_n^2 <= 0
    or an order gives omega^2 < 0, which results.json leaves out):
    ``<plane>.perturbation_terms.reference_squared_<n>`` (omega*_n^2 of eq. 7) [1/s^2],
    ``.b_<n>``, ``.b2_<n>``, ``.b3_<n>`` [-] (omega_n^2 = omega*_n^2 (1 + b + b2), b3 the
    size of the next order), and ``perturbation_terms.mass_ratio`` [-]. None when the
    point has no perturbation data (analysis not run or not applicable).
    """
    data = result.perturbation
    if data is None:
        return {}
    out: dict = {"perturbation_terms.mass_ratio": float(data.mass_ratio)}
    for plane, p in data.planes.items():
        sol, name = p.consistent, f"{plane}.perturbation_terms"
        _series(f"{name}.reference_squared", sol.omega_reference_squared, out)
        _series(f"{name}.b", sol.b, out)
        _series(f"{name}.b2", sol.b2, out)
        if sol.b3 is not None:
            _series(f"{name}.b3", sol.b3, out)
    return out


def continuum_omega_squared(case) -> dict:
    """The ``continuum`` output group: the independent continuum solver at the point.

    ``<plane>.continuum.omega_squared_<n>`` [1/s^2], n = 1..``solver.modes``, of
    :func:`fem_tether.continuum.continuum_modes` on the point's tether and tension
    (Legendre-Galerkin, degree raised to 1e-12; the stretched equilibrium of the case's
    EA). Where the solver does not take the case: ``<plane>.continuum.error`` (why).
    """
    from fem_tether.continuum import continuum_modes

    out: dict = {}
    for plane in PLANES:
        try:
            modes = continuum_modes(case.tether, case.tension, plane, case.solver.modes)
        except (ValueError, NotImplementedError, ArithmeticError) as exc:
            out[f"{plane}.continuum.error"] = f"{type(exc).__name__}: {exc}"
            continue
        _series(f"{plane}.continuum.omega_squared", modes.omega_squared, out)
    return out


def point_values(result, outputs: Sequence[str]) -> dict:
    """Every output column of one solved point: the results.json paths and groups
    (:func:`output_values`) and the groups computed from the point's data
    (``perturbation_terms``, ``continuum``)."""
    out = output_values(result.results, outputs)
    if "perturbation_terms" in outputs:
        out.update(perturbation_terms(result))
    if "continuum" in outputs:
        out.update(continuum_omega_squared(result.case))
    return out


def _modes(results: Mapping) -> dict:
    import numpy as np

    from fem_tether.sweep.tracking import on_common_stations

    modes = {}
    for plane in PLANES:
        fem = _path(results, f"modal.{plane}.fem")
        if not fem or not fem.get("omega"):
            continue
        shapes = on_common_stations(
            np.asarray(fem["shapes"]["s"], dtype=float),
            np.asarray(fem["shapes"]["modes"], dtype=float),
        )
        modes[plane] = {
            "omega": [float(w) for w in fem["omega"]],
            "shapes": [[float(v) for v in row] for row in shapes],
            "nodes": [int(label["nodes"]) for label in fem.get("labels", [])],
        }
    return modes


def failure_reason(failed: Sequence[str]) -> str:
    """The ``reason`` of a solved point: its failed verification checks ("" for none)."""
    if not failed:
        return ""
    shown = ", ".join(failed[:3]) + (f" and {len(failed) - 3} more" if len(failed) > 3 else "")
    return f"{len(failed)} verification check(s) failed: {shown}"


def point_case(point: SweepPoint):
    """The point's :class:`fem_tether.model.Case`: the one validated when the sweep was
    expanded, else ``parse_case`` of its tables (raises CaseError)."""
    if point.case is not None:
        return point.case
    from fem_tether.cases import parse_case

    return parse_case(point.tables, source=point.source)


def solve_point(point: SweepPoint, outputs: Sequence[str]) -> PointOutcome:
    """Solve one point as ``fem-tether run`` solves a case; never raises (but Ctrl-C).

    Parameters
    ----------
    point : SweepPoint
    outputs : sequence of str
        ``sweep.outputs``.

    Returns
    -------
    PointOutcome
    """
    from fem_tether.pipeline import solve_case

    try:
        case = point_case(point)
        result = solve_case(case)
        if not result.solved:
            return PointOutcome(point.index, point.key, result.exit_code, result.message)
        reason = failure_reason([c.name for c in result.failed_checks])
        return PointOutcome(
            point.index,
            point.key,
            result.exit_code,
            reason,
            point_values(result, outputs),
            _modes(result.results),
        )
    except CaseError as exc:
        return PointOutcome(point.index, point.key, EXIT_BAD_INPUT, "; ".join(exc.problems))
    except Exception as exc:  # noqa: BLE001 - a bug at one point: its row says where
        return PointOutcome(
            point.index, point.key, EXIT_INTERNAL, internal_error_message(exc, f"{point.source}")
        )
