"""Agreement checks: one number compared with a reference and a tolerance."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Literal

CheckKind = Literal["verification", "comparison"]


@dataclass(frozen=True)
class Check:
    """One entry of ``results.json["checks"]``.

    ``kind == "verification"``: against an exact or independent result; a failure
    makes exit code 1. ``kind == "comparison"``: against the paper or the
    perturbation theory, with the expected size of the difference as tolerance;
    reported, never failing the run.
    A zero reference is compared with an absolute tolerance (``rel_error`` then
    holds the absolute error).
    """

    name: str
    kind: CheckKind
    value: float
    reference: float
    rel_error: float
    tolerance: float
    passed: bool

    def to_dict(self) -> dict:
        return asdict(self)


def make_check(
    name: str,
    kind: CheckKind,
    value: float,
    reference: float,
    tolerance: float,
    tolerances: dict | None = None,
) -> Check:
    """Build a :class:`Check`; ``tolerances`` (the case's overrides) win by name.

    Parameters
    ----------
    name : str
        Check name, unique within a case, e.g. ``"fem.in_plane.omega_1.exact"``.
    kind : {"verification", "comparison"}
    value, reference : float
        Same unit.
    tolerance : float [-]
        Default relative tolerance (absolute when ``reference == 0``).
    tolerances : mapping, optional
        ``case.tolerances``; an entry named ``name`` overrides ``tolerance``.
    """
    if tolerances and name in tolerances:
        tolerance = float(tolerances[name])
    value = float(value)
    reference = float(reference)
    if reference == 0.0:
        err = abs(value)
    else:
        err = abs(value - reference) / abs(reference)
    passed = bool(math.isfinite(err) and err <= tolerance)
    return Check(name, kind, value, reference, err, float(tolerance), passed)
