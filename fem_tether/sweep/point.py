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
    from fem_tether.cases import parse_case
    from fem_tether.pipeline import solve_case

    try:
        case = parse_case(point.tables, source=point.source)
        result = solve_case(case)
        if not result.solved:
            return PointOutcome(point.index, point.key, result.exit_code, result.message)
        failed = [c.name for c in result.failed_checks]
        reason = ""
        if failed:
            shown = ", ".join(failed[:3]) + (
                f" and {len(failed) - 3} more" if len(failed) > 3 else ""
            )
            reason = f"{len(failed)} verification check(s) failed: {shown}"
        return PointOutcome(
            point.index,
            point.key,
            result.exit_code,
            reason,
            output_values(result.results, outputs),
            _modes(result.results),
        )
    except CaseError as exc:
        return PointOutcome(point.index, point.key, EXIT_BAD_INPUT, "; ".join(exc.problems))
    except Exception as exc:  # noqa: BLE001 - a bug at one point: its row says where
        return PointOutcome(
            point.index, point.key, EXIT_INTERNAL, internal_error_message(exc, f"{point.source}")
        )
