"""Number and status formatting shared by the report sections."""

from __future__ import annotations

import math


def number(x: float, digits: int = 7) -> str:
    """A float with ``digits`` significant digits (exponent form when very large/small)."""
    x = float(x)
    if not math.isfinite(x):
        return str(x)
    if x == 0.0:
        return "0"
    if 1e-4 <= abs(x) < 1e7:
        return f"{x:.{digits}g}"
    return f"{x:.{digits - 1}e}"


def error(x: float) -> str:
    """A relative (or absolute) error, 3 significant digits."""
    x = float(x)
    if not math.isfinite(x):
        return str(x)
    if x == 0.0:
        return "0"
    return f"{x:.3g}"


def check_error(check: dict) -> str:
    """The check's error with '(abs)' when its reference is zero."""
    text = error(check["rel_error"])
    return text + " (abs)" if float(check["reference"]) == 0.0 else text


def status(check: dict) -> str:
    """PASS/FAIL for verification checks; comparison checks never fail."""
    if check["kind"] == "verification":
        return "PASS" if check["passed"] else "FAIL"
    return "within expected" if check["passed"] else "outside expected (reported only)"


def seconds(t: float) -> str:
    return f"{t:.2f} s" if t < 100 else f"{t / 60:.1f} min"
