"""Agreement checks: one number compared with a reference and a tolerance.

Every check carries an *error model*: the stated estimate its tolerance is made of
(round-off from the size of the terms that cancel and the conditioning,
discretisation from a solver's own estimate, truncation, the record length and step
of a fitted frequency, known physical effects such as stretch or amplitude). A
tolerance is never computed from the difference it judges.

Three kinds (the contract's ``kind`` field):

- ``verification``: against an exact solution or an independent method; a failure
  makes exit code 1;
- ``consistency``: the same model computed another way, or one of its invariants
  (RK4 vs DOP853, an energy drift, Exudyn's own element convergence); failures are
  shown and counted, they do not decide the exit code;
- ``comparison``: against the paper or an approximate theory, the tolerance being the
  expected size of the difference; reported, never failing the run.

Where nothing independent exists, or the error model gives a tolerance so large that
the check could not fail (above :data:`CEILING` of its kind), the number is recorded
as :class:`NotVerified` with the reason instead: results.json lists it under
``not_verified`` and the report counts it, so a missing check is never silent.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from typing import Literal

CheckKind = Literal["verification", "consistency", "comparison"]
#: The check kinds, in report order.
KINDS: tuple[str, ...] = ("verification", "consistency", "comparison")

#: Largest default tolerance (relative, or relative to the stated ``scale``) of a check
#: of each kind. Beyond it the check could not fail on any error worth finding, so it
#: is refused ("not checkable here", a :class:`NotVerified`). A user override given
#: with a reason (``case.tolerances_reason``) is not limited by it.
CEILING: Mapping[str, float] = {"verification": 1e-2, "consistency": 1e-2, "comparison": 0.5}
#: An override may loosen a default tolerance this many times without a stated reason.
OVERRIDE_FACTOR = 10.0


class Overrides(Mapping):
    """The case's tolerance overrides (``[tolerances]``), by check name, and the reason.

    Parameters
    ----------
    values : mapping of str to float [-]
        Check name -> tolerance (relative, or relative to the check's scale).
    reason : str
        ``case.tolerances_reason``: why the overrides are needed ("" when none is given).
        Without a reason an override is capped at ``OVERRIDE_FACTOR`` x the default.
    """

    __slots__ = ("_values", "reason")

    def __init__(self, values: Mapping[str, float] | None = None, reason: str = ""):
        self._values = dict(values or {})
        self.reason = str(reason or "")

    def __getitem__(self, key: str) -> float:
        return self._values[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._values)

    def __len__(self) -> int:
        return len(self._values)

    def __repr__(self) -> str:
        return f"Overrides({self._values!r}, reason={self.reason!r})"

    def __eq__(self, other) -> bool:
        if isinstance(other, Overrides):
            return self._values == other._values and self.reason == other.reason
        return isinstance(other, Mapping) and not self.reason and self._values == dict(other)

    def __hash__(self) -> int:
        return hash((tuple(sorted(self._values.items())), self.reason))


@dataclass(frozen=True)
class Check:
    """One entry of ``results.json["checks"]``.

    Parameters
    ----------
    name : str
        Unique within a case, e.g. ``"modal.in_plane.fem.omega_1.vs_exact"``.
    kind : {"verification", "consistency", "comparison"}
    value, reference : float
        Same unit. A non-finite value or reference fails the check (written as null).
    rel_error : float [-]
        ``|value - reference| / scale``; ``scale`` is ``|reference|`` unless stated.
    tolerance : float [-]
        Applied tolerance on ``rel_error``.
    passed : bool
    error_model : str
        What the tolerance is made of (the stated estimate behind it).
    scale : float or None
        The absolute scale ``rel_error`` is taken against, when it is not
        ``|reference|`` (always stated for a zero reference).
    default_tolerance : float or None
        The error model's tolerance, when a ``[tolerances]`` override replaced it.
    override_reason : str or None
        ``case.tolerances_reason`` when an override was applied.
    """

    name: str
    kind: CheckKind
    value: float
    reference: float
    rel_error: float
    tolerance: float
    passed: bool
    error_model: str = ""
    scale: float | None = None
    default_tolerance: float | None = None
    override_reason: str | None = None

    def to_dict(self) -> dict:
        """JSON-ready: non-finite numbers become None; unset optional fields are left out."""
        out: dict = {}
        for key in (
            "name",
            "kind",
            "value",
            "reference",
            "rel_error",
            "tolerance",
            "passed",
            "error_model",
            "scale",
            "default_tolerance",
            "override_reason",
        ):
            value = getattr(self, key)
            if value is None and key in ("scale", "default_tolerance", "override_reason"):
                continue
            if isinstance(value, float) and not math.isfinite(value):
                value = None
            out[key] = value
        return out


@dataclass(frozen=True)
class NotVerified:
    """A reported number that no check verifies here, and why.

    Parameters
    ----------
    name : str
        The quantity (or the check that was refused), e.g.
        ``"modal.in_plane.fem.omega_1"``.
    reason : str
        Why: no independent reference for this case, or the error model's tolerance
        exceeds the ceiling of its kind ("not checkable here").
    """

    name: str
    reason: str

    def to_dict(self) -> dict:
        return {"name": self.name, "reason": self.reason}


def make_check(
    name: str,
    kind: CheckKind,
    value: float,
    reference: float,
    tolerance: float,
    tolerances: Mapping[str, float] | None = None,
    *,
    error_model: str = "",
    scale: float | None = None,
    ceiling: float | None = None,
) -> Check | NotVerified:
    """Build a :class:`Check` (or a :class:`NotVerified` when it could not fail).

    Parameters
    ----------
    name : str
        Check name, unique within a case, e.g. ``"fem.in_plane.omega_1.exact"``.
    kind : {"verification", "consistency", "comparison"}
    value, reference : float
        Same unit.
    tolerance : float [-]
        Default tolerance from the error model, on ``|value - reference| / scale``.
    tolerances : mapping, optional
        ``case.tolerances`` (an :class:`Overrides`); an entry named ``name`` replaces
        ``tolerance``, capped at ``OVERRIDE_FACTOR`` x the default unless the case
        states a reason.
    error_model : str
        What the tolerance is made of.
    scale : float, optional
        Absolute scale of the error (same unit as ``value``); default ``|reference|``,
        and 1 (the value is already dimensionless) when the reference is 0.
    ceiling : float, optional
        Largest sensible default tolerance for this check; default ``CEILING[kind]``.
        A default tolerance above it gives a :class:`NotVerified` instead.
    """
    if kind not in KINDS:
        raise ValueError(f"check {name!r}: kind must be one of {KINDS}, not {kind!r}")
    default = float(tolerance)
    limit = CEILING[kind] if ceiling is None else float(ceiling)
    if not (default <= limit):  # also NaN
        return NotVerified(
            name,
            f"not checkable here: the error model gives a tolerance of "
            f"{default:.3g} ({error_model or 'no model stated'}), above "
            f"the ceiling {limit:.3g} of a {kind} check, so it could "
            "not fail",
        )
    applied, default_out, reason_out = default, None, None
    if tolerances is not None and name in tolerances:
        requested = float(tolerances[name])
        reason = getattr(tolerances, "reason", "")
        applied = requested
        if requested > OVERRIDE_FACTOR * default and not reason:
            applied = OVERRIDE_FACTOR * default
        default_out, reason_out = default, (reason or None)
    value = float(value)
    reference = float(reference)
    if scale is None:
        scale_used = abs(reference) if reference != 0.0 else 1.0
        stated = None if reference != 0.0 else 1.0
    else:
        scale_used = float(scale)
        stated = scale_used
    if math.isfinite(value) and math.isfinite(reference) and scale_used > 0.0:
        err = abs(value - reference) / scale_used
    else:
        err = math.nan
    passed = bool(math.isfinite(err) and err <= applied)
    return Check(
        name,
        kind,
        value,
        reference,
        err,
        float(applied),
        passed,
        error_model=error_model,
        scale=stated,
        default_tolerance=default_out,
        override_reason=reason_out,
    )


def split(
    items: Iterable[Check | NotVerified],
) -> tuple[tuple[Check, ...], tuple[NotVerified, ...]]:
    """Separate checks from not-verified entries (order kept)."""
    items = tuple(items)
    return (
        tuple(i for i in items if isinstance(i, Check)),
        tuple(i for i in items if isinstance(i, NotVerified)),
    )
