"""The time-domain check of the forced response with an independent model: the sine-mode
Galerkin model of the taut string driven harmonically (``fem_tether.galerkin_forced``).

References: the closed-form receptance (R1) and transmissibility (R2) of
``fem_tether.exact_forced`` (undamped), and the FEM direct solve of the forced analysis
(damped, itself verified against (R1)/(R2)); each within the Galerkin error model, and a
deliberately wrong modal load must fall outside it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import fem_tether as ft
from fem_tether import exact_forced, galerkin_forced
from fem_tether.analyses import forced

ROOT = Path(__file__).resolve().parents[1]
LENGTH, RHO, EA, TENSION = 100.0, 0.5, 1.0e6, 100.0
P = TENSION / (1.0 + TENSION / EA)
POSITIONS = [10.0, 30.0, 50.0, 85.0]
FORCE_AT = 30.0
OMEGA = 2.1  # rad/s, between modes 4 (1.78) and 5 (2.22)


def exact(excitation, omega):
    if excitation == "point_force":
        return exact_forced.string_receptance(
            [omega], FORCE_AT, POSITIONS, LENGTH, TENSION, RHO, EA
        )[:, 0]
    return exact_forced.string_transmissibility([omega], POSITIONS, LENGTH, TENSION, RHO, EA)[:, 0]


@pytest.mark.parametrize("excitation", ["point_force", "support_motion"])
def test_driven_galerkin_model_matches_the_exact_string_within_its_error_model(excitation):
    string = galerkin_forced.StringData(LENGTH, P, RHO, 0.0)
    steady = galerkin_forced.steady_state(string, excitation, OMEGA, POSITIONS, FORCE_AT)
    reference = exact(excitation, OMEGA)
    for response in (steady.response, steady.response_out):
        error = np.max(np.abs(response - reference))
        assert error <= steady.budget
        # a budget that can fail: below 1 % of the response (the truncation bound
        # ignores the signs of sin(r pi b / L): up to ~40x the actual error here)
        assert steady.budget <= 1e-2 * np.max(np.abs(reference))


@pytest.mark.parametrize(
    "excitation, factor", [("point_force", -1.0), ("support_motion", 2.0), ("support_motion", -1.0)]
)
def test_a_wrong_modal_load_is_outside_the_error_model(excitation, factor):
    string = galerkin_forced.StringData(LENGTH, P, RHO, 0.0)
    right = galerkin_forced.modal_load(string, galerkin_forced.MODES, excitation, OMEGA, FORCE_AT)
    steady = galerkin_forced.steady_state(
        string, excitation, OMEGA, POSITIONS, FORCE_AT, load=factor * right
    )
    error = np.max(np.abs(steady.response - exact(excitation, OMEGA)))
    assert error > 10.0 * steady.budget


def taut_case(excitation, zeta):
    table = {
        "excitation": excitation,
        "response_positions": POSITIONS,
        "frequency_min": 0.5,
        "frequency_max": 3.0,
        "points": 40,
    }
    if excitation == "point_force":
        table["force_position"] = FORCE_AT
    return ft.load_case(
        {
            "case": {"name": "forced-galerkin-test"},
            "tether": {
                "length": LENGTH,
                "mass_per_length": RHO,
                "axial_stiffness": EA,
                "damping_ratio": zeta,
            },
            "tension": {"model": "uniform", "value": TENSION},
            "solver": {"modes": 8},
            "forced": table,
        }
    )


@pytest.mark.parametrize("excitation", ["point_force", "support_motion"])
def test_the_forced_analysis_verifies_direct_against_the_damped_galerkin_model(excitation):
    out = forced.run(taut_case(excitation, 0.02), {})
    checks = {c.name: c for c in out.checks}
    for plane in ("in_plane", "out_of_plane"):
        check = checks[f"forced.{plane}.direct.vs_galerkin"]
        assert check.kind == "verification"
        assert check.passed
        assert 0.0 < check.value <= check.tolerance < 0.01


def test_the_bundled_taut_string_case_has_the_galerkin_check_and_the_others_say_why_not():
    case = ft.load_case(ROOT / "cases" / "forced-taut-string.toml")
    assert forced.galerkin_applies(case) is None
    for name in (
        "forced-support-rotating",
        "forced-thruster-tip",
        "forced-support-gravity-gradient",
        "two-section-taut-string",
        "climber-on-taut-string",
    ):
        reason = forced.galerkin_applies(ft.load_case(ROOT / "cases" / f"{name}.toml"))
        assert reason is not None and "held ends" in reason


def test_static_correction_is_the_exact_static_deflection_less_the_mode_sum():
    string = galerkin_forced.StringData(LENGTH, P, RHO, 0.0)
    model = galerkin_forced.galerkin_model(string, 4000)
    w_r = galerkin_forced.modal_omega(model)
    # with many modes the mode sum converges to the static deflection: the remainder -> 0
    remainder = galerkin_forced.static_correction(string, w_r, FORCE_AT, np.array(POSITIONS))
    static = FORCE_AT * (LENGTH - 50.0) / (P * LENGTH)
    assert np.max(np.abs(remainder)) < 1e-3 * static


def _readme_forced_example() -> str:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    start = text.index("The forced response of a bundled case")
    body = text[start:].split("```python\n", 1)[1].split("```", 1)[0]
    return body


@pytest.mark.slow
def test_the_readme_forced_example_runs_and_its_check_passes():
    namespace: dict = {}
    exec(_readme_forced_example(), namespace)  # the README's code, as a user runs it
    assert namespace["receptance"].shape == (3, 2000)
    assert namespace["checks"]["forced.in_plane.direct.vs_galerkin"].passed
    # the direct receptance at the force point is the exact (R1) away from resonances
    omega = namespace["omega"]
    exact_pf = exact_forced.string_receptance(
        omega[[100, 500]], 30.0, [30.0], LENGTH, TENSION, RHO, EA
    )[0]
    np.testing.assert_allclose(namespace["receptance"][0, [100, 500]], exact_pf, rtol=1e-7)
