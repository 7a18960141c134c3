"""The check record: kinds, stated scales, ceilings, bounded overrides, non-finite values."""

from __future__ import annotations

import json
import math

import pytest

from fem_tether.analysis import AnalysisOutput
from fem_tether.checks import CEILING, OVERRIDE_FACTOR, Check, NotVerified, Overrides, make_check
from fem_tether.pipeline import (
    EXIT_BAD_INPUT,
    EXIT_CHECK_FAILED,
    EXIT_INTERNAL,
    EXIT_NO_SOLUTION,
    EXIT_OK,
    worst_exit_code,
)


def test_relative_error_is_against_the_reference_or_the_stated_scale():
    c = make_check("modal.x", "verification", 1.001, 1.0, 2e-3, error_model="m")
    assert isinstance(c, Check) and c.passed and c.scale is None
    assert math.isclose(c.rel_error, 1e-3, rel_tol=1e-9)
    d = make_check("modal.y", "verification", 3.0, 2.0, 1e-2, scale=1000.0, error_model="m")
    assert d.passed and d.scale == 1000.0 and math.isclose(d.rel_error, 1e-3)
    z = make_check("modal.z", "verification", 5e-10, 0.0, 1e-9, error_model="m")
    assert z.passed and z.scale == 1.0  # a zero reference states its scale
    assert not make_check("modal.z", "verification", 2e-9, 0.0, 1e-9).passed


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_a_non_finite_value_fails_and_is_written_as_null(bad):
    c = make_check("modal.x", "verification", bad, 1.0, 1e-3)
    assert not c.passed
    text = json.dumps(c.to_dict(), allow_nan=False)  # never NaN in results.json
    assert json.loads(text)["value"] is None and json.loads(text)["passed"] is False


def test_a_tolerance_above_the_ceiling_is_refused_not_a_check():
    for kind, ceiling in CEILING.items():
        ok = make_check("modal.x", kind, 1.0, 1.0, ceiling)
        assert isinstance(ok, Check)
        refused = make_check("modal.x", kind, 1.0, 1.0, 1.5 * ceiling, error_model="fit")
        assert isinstance(refused, NotVerified)
        assert "not checkable here" in refused.reason and "fit" in refused.reason
    assert isinstance(make_check("modal.x", "verification", 1.0, 1.0, 0.05, ceiling=0.1), Check)
    with pytest.raises(ValueError, match="kind must be one of"):
        make_check("modal.x", "verifcation", 1.0, 1.0, 1e-3)


def test_an_override_is_capped_without_a_reason_and_kept_with_one():
    name = "modal.in_plane.fem.omega_1.vs_exact"
    capped = make_check(name, "verification", 1.5, 1.0, 1e-7, Overrides({name: 1.0}))
    assert capped.tolerance == pytest.approx(OVERRIDE_FACTOR * 1e-7)
    assert capped.default_tolerance == 1e-7 and capped.override_reason is None
    assert not capped.passed
    kept = make_check(
        name,
        "verification",
        1.5,
        1.0,
        1e-7,
        Overrides({name: 1.0}, reason="measured hardware scatter"),
    )
    assert kept.tolerance == 1.0 and kept.passed
    assert kept.override_reason == "measured hardware scatter"
    tighter = make_check(name, "verification", 1.0, 1.0, 1e-7, Overrides({name: 1e-9}))
    assert tighter.tolerance == 1e-9
    plain = make_check(name, "verification", 1.0, 1.0, 1e-7, Overrides({}))
    assert "default_tolerance" not in plain.to_dict()


def test_analysis_output_moves_refused_checks_to_not_verified():
    items = (
        make_check("modal.a", "verification", 1.0, 1.0, 1e-7),
        make_check("modal.b", "verification", 1.0, 1.0, 0.5),
    )
    out = AnalysisOutput("modal", {}, items, not_verified=(NotVerified("modal.c", "none"),))
    assert [c.name for c in out.checks] == ["modal.a"]
    assert [n.name for n in out.not_verified] == ["modal.c", "modal.b"]


def test_worst_exit_code_ranks_bad_input_then_internal_then_no_solution_then_failed():
    assert worst_exit_code([]) == EXIT_OK
    assert worst_exit_code([EXIT_OK, EXIT_CHECK_FAILED]) == EXIT_CHECK_FAILED
    assert worst_exit_code([EXIT_CHECK_FAILED, EXIT_NO_SOLUTION]) == EXIT_NO_SOLUTION
    assert worst_exit_code([EXIT_NO_SOLUTION, EXIT_INTERNAL]) == EXIT_INTERNAL
    assert worst_exit_code([EXIT_INTERNAL, EXIT_BAD_INPUT, EXIT_OK]) == EXIT_BAD_INPUT
