"""A :class:`~fem_tether.model.Case` (or a mapping) as the TOML tables the validator reads.

The inverse of :func:`fem_tether.cases.parse_case`: a case built in Python is written back
into the tables of the equivalent case file, so the one validator judges it with the
file's rules and messages (:func:`fem_tether.cases.validate_case`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from fem_tether.errors import CaseError
from fem_tether.model import (
    Case,
    ExudynSettings,
    Fluid,
    Forced,
    GravityGradientTension,
    RotatingTension,
    Solver,
    StabilitySettings,
    Tether,
    Transient,
    UniformTension,
)

#: Source shown in the messages about a case built in Python.
PYTHON_SOURCE = "<python>"


def _plain(value: Any) -> Any:
    """A Python value as TOML would hold it: mappings as dicts, sequences as lists,
    numpy scalars as Python numbers; anything else as it is (the validator judges it)."""
    if isinstance(value, Mapping):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    item = getattr(value, "item", None)  # a numpy scalar (np.float64, np.int64, np.bool_)
    if callable(item) and getattr(value, "shape", None) == ():
        return item()
    return value


def plain_tables(data: Mapping[str, Any]) -> dict:
    """A mapping of TOML tables as ``tomllib`` would give it (dicts, lists, Python numbers)."""
    return {str(k): _plain(v) for k, v in data.items()}


def _table(value: Any, expected: tuple[type, ...]) -> dict | None:
    """The TOML table of one field of a Case: a dataclass's fields (None left out, as TOML
    has no null) or a mapping as given; None when ``value`` is neither."""
    if isinstance(value, Mapping):
        return plain_tables(value)
    if isinstance(value, expected):
        return {
            f.name: _plain(getattr(value, f.name))
            for f in dataclasses.fields(value)
            if getattr(value, f.name) is not None
        }
    return None


def case_tables(case: Case) -> dict:
    """The TOML tables of a :class:`Case` (the inverse of :func:`parse_case`).

    Optional values that are None are left out (TOML has no null); ``[exudyn]`` and
    ``[stability]`` are written only when they differ from the defaults,
    ``[tolerances]`` only when not empty.

    Parameters
    ----------
    case : Case

    Returns
    -------
    dict
        ``{"case": {...}, "tether": {...}, "tension": {...}, ...}``, as ``tomllib`` would
        read the equivalent case file.

    Raises
    ------
    CaseError
        A field holds an object of the wrong kind (not the dataclass, nor a mapping).
    """
    source = case.source or PYTHON_SOURCE
    problems: list[str] = []

    def table(name: str, value: Any, expected: tuple[type, ...], what: str) -> dict | None:
        got = _table(value, expected)
        if got is None:
            problems.append(f"{source}: [{name}] = {value!r}: expected {what}")
        return got

    head: dict[str, Any] = {"name": _plain(case.name)}
    if case.description:
        head["description"] = _plain(case.description)
    if case.analyses is not None:
        head["analyses"] = (
            _plain(list(case.analyses))
            if isinstance(case.analyses, (list, tuple))
            else case.analyses
        )
    reason = getattr(case.tolerances, "reason", "")
    if reason:
        head["tolerances_reason"] = reason
    tables: dict[str, Any] = {"case": head}
    tether = table("tether", case.tether, (Tether,), "a Tether")
    if tether is not None:
        if isinstance(case.tether, Tether):
            # [[tether.sections]] and [[tether.point_masses]]: arrays of tables; with
            # sections the length and mass per length are theirs, not given
            for key in ("sections", "point_masses"):
                items = getattr(case.tether, key)
                tether.pop(key, None)
                if items:
                    tether[key] = [_table(item, (type(item),)) or item for item in items]
            if case.tether.sections:
                tether.pop("length", None)
                tether.pop("mass_per_length", None)
        tables["tether"] = tether
    if case.tension is not None:
        models = (UniformTension, RotatingTension, GravityGradientTension)
        tension = table("tension", case.tension, models, " or ".join(m.__name__ for m in models))
        if tension is not None:
            if isinstance(case.tension, models):
                tension = {"model": case.tension.model, **tension}
            tables["tension"] = tension
    for name, value, kind in (
        ("fluid", case.fluid, Fluid),
        ("transient", case.transient, Transient),
    ):
        if value is not None:
            got = table(name, value, (kind,), f"a {kind.__name__} or None")
            if got is not None:
                tables[name] = got
    solver = table("solver", case.solver, (Solver,), "a Solver")
    if solver:
        tables["solver"] = solver
    if case.exudyn != ExudynSettings():
        exudyn = table("exudyn", case.exudyn, (ExudynSettings,), "an ExudynSettings")
        if exudyn is not None:
            tables["exudyn"] = exudyn
    stability = getattr(case, "stability", StabilitySettings())
    if stability != StabilitySettings():
        got = table("stability", stability, (StabilitySettings,), "a StabilitySettings")
        if got is not None:
            tables["stability"] = got
    forced = getattr(case, "forced", None)
    if forced is not None:
        got = table("forced", forced, (Forced,), "a Forced or None")
        if got is not None:
            tables["forced"] = got
    if isinstance(case.tolerances, Mapping):
        if len(case.tolerances):
            tables["tolerances"] = plain_tables(case.tolerances)
    else:
        tables["tolerances"] = _plain(case.tolerances)  # the validator names it
    if problems:
        raise CaseError(problems)
    return tables
