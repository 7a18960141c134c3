"""Property-based sweep of the mission envelope over its dimensionless groups (hypothesis).

Each test draws the groups of one kind of tether, writes the case as TOML text, runs it
as ``fem-tether check`` + ``run`` would (``envelope_harness.run_text``) and asserts the
same outcomes as the envelope cases: exit 0 with every verification check passing and a
clean results.json (no NaN, every omega list ascending and >= 0), or exit 3 with the
physical reason where the physics has no solution (here: flow beyond divergence).

Groups drawn (logarithmically where they span decades):

- EA/T (largest tension) 1e2..1e9, span L 1 m..100 km, reported modes 1..12;
- uniform with free ends: M_T/M_E 1e-5..1e4;
- rotating: M_T/M_E 1e-5..1e4 (tip fixed or free);
- gravity gradient: l/r_1 1e-6..1e-2, M_T/M_1 1e-5..1e2, M_2/M_1 1e-2..1e2;
- fluid line: c/c_div 0..0.95 (or 1.05..2: divergence, exit 3), release a/L
  1e-6..1e-2, Galerkin modes 2..8, pulsation amplitude mu 0..0.5 with peak speed
  below 0.95 c_div.

Profiles (environment variable ``FEM_TETHER_HYPOTHESIS``):

- ``ci`` (default): derandomised (a fixed sequence of examples, the same on every
  machine), 6 examples per test (30 in all), no shrinking, under a minute on the 2-core
  CI machine;
- ``large``: 200 random examples per test with shrinking (a failing example is reduced
  to a simple one), about 20-40 minutes: ``FEM_TETHER_HYPOTHESIS=large .venv/bin/python
  -m pytest tests/test_envelope_properties.py``.
"""

from __future__ import annotations

import math
import os
import tempfile
from pathlib import Path

from envelope_harness import EXIT_NO_SOLUTION, EXIT_OK, judge, run_text
from hypothesis import HealthCheck, Phase, given, note, settings
from hypothesis import strategies as st

GM = 3.986004418e14

settings.register_profile(
    "ci",
    max_examples=6,
    derandomize=True,
    deadline=None,
    database=None,
    phases=(Phase.explicit, Phase.generate),
    print_blob=True,
    suppress_health_check=(HealthCheck.too_slow,),
)
settings.register_profile(
    "large",
    max_examples=200,
    deadline=None,
    print_blob=True,
    suppress_health_check=(HealthCheck.too_slow,),
)
PROFILE = settings.get_profile(os.environ.get("FEM_TETHER_HYPOTHESIS", "ci"))


def decades(lo: float, hi: float):
    """10**x for x uniform in [lo, hi]."""
    return st.floats(min_value=lo, max_value=hi, allow_nan=False).map(lambda x: 10.0**x)


def _value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    return repr(v)


def toml_text(tables: dict[str, dict]) -> str:
    """A case as TOML text (tables of scalars and lists of strings)."""
    lines = []
    for table, values in tables.items():
        lines.append(f"[{table}]")
        lines += [f"{k} = {_value(v)}" for k, v in values.items()]
        lines.append("")
    return "\n".join(lines)


def assert_outcome(tables: dict, expect: int = EXIT_OK, reason: str = "") -> None:
    text = toml_text(tables)
    note(text)
    with tempfile.TemporaryDirectory() as tmp:
        outcome = run_text(text, Path(tmp))
    problems = judge(outcome, expect, reason)
    assert not problems, "\n".join(problems)  # the case text is in the note above


# --------------------------------------------------------------------------- uniform tension
@settings(PROFILE)
@given(ea_over_t=decades(2, 9), length=decades(0, 5), modes=st.integers(1, 12))
def test_uniform_fixed(ea_over_t, length, modes):
    tension = 100.0
    assert_outcome(
        {
            "case": {"name": "prop-uniform-fixed", "analyses": ["modal"]},
            "tether": {
                "length": length,
                "mass_per_length": 0.1,
                "axial_stiffness": ea_over_t * tension,
            },
            "tension": {"model": "uniform", "value": tension},
            "solver": {"modes": modes},
        }
    )


@settings(PROFILE)
@given(
    ea_over_t=decades(2, 9),
    length=decades(0, 5),
    mass_ratio=decades(-5, 4),
    modes=st.integers(1, 12),
)
def test_uniform_free_end_masses(ea_over_t, length, mass_ratio, modes):
    tension, rho = 100.0, 0.1
    assert_outcome(
        {
            "case": {"name": "prop-uniform-free", "analyses": ["modal"]},
            "tether": {
                "length": length,
                "mass_per_length": rho,
                "axial_stiffness": ea_over_t * tension,
            },
            "tension": {
                "model": "uniform",
                "boundary": "free",
                "value": tension,
                "end_mass": rho * length / mass_ratio,
            },
            "solver": {"modes": modes},
        }
    )


# --------------------------------------------------------------------------- rotating
@settings(PROFILE)
@given(
    ea_over_t=decades(2, 9), mass_ratio=decades(-5, 4), free=st.booleans(), modes=st.integers(1, 12)
)
def test_rotating(ea_over_t, mass_ratio, free, modes):
    length, rho, spin = 100.0, 0.5, 0.3
    tip = rho * length / mass_ratio
    t_max = tip * spin**2 * length + rho * spin**2 * length**2 / 2.0  # inextensible root
    tension = {"model": "rotating", "spin_rate": spin, "end_mass": tip}
    if free:
        tension["boundary"] = "free"
    assert_outcome(
        {
            "case": {
                "name": "prop-rotating",
                "analyses": ["modal"] if free else ["modal", "perturbation"],
            },
            "tether": {
                "length": length,
                "mass_per_length": rho,
                "axial_stiffness": ea_over_t * t_max,
            },
            "tension": tension,
            "solver": {"modes": modes},
        }
    )


# --------------------------------------------------------------------------- gravity gradient
@settings(PROFILE)
@given(
    ea_over_t=decades(2, 9),
    l_over_r=decades(-6, -2),
    mass_ratio=decades(-5, 2),
    upper_ratio=decades(-2, 2),
    modes=st.integers(1, 12),
)
def test_gravity_gradient(ea_over_t, l_over_r, mass_ratio, upper_ratio, modes):
    r1, rho = 6.778e6, 1.0e-3
    length = l_over_r * r1
    lower = rho * length / mass_ratio
    upper = upper_ratio * lower
    rate = math.sqrt(GM / r1**3)
    t_est = 3.0 * rate**2 * length * (upper + rho * length / 2.0)  # eq. (16)-size tension
    assert_outcome(
        {
            "case": {"name": "prop-gravity-gradient", "analyses": ["modal", "perturbation"]},
            "tether": {
                "length": length,
                "mass_per_length": rho,
                "axial_stiffness": ea_over_t * t_est,
            },
            "tension": {
                "model": "gravity_gradient",
                "lower_mass": lower,
                "upper_mass": upper,
                "lower_radius": r1,
            },
            "solver": {"modes": modes},
        }
    )


# --------------------------------------------------------------------------- fluid line
@settings(PROFILE)
@given(
    ea_over_t=decades(2, 8),
    speed=st.floats(0.0, 0.95),
    release=decades(-6, -2),
    galerkin_modes=st.integers(2, 8),
    mu=st.floats(0.0, 0.5),
    diverge=st.booleans(),
    modes=st.integers(1, 12),
)
def test_fluid_line(ea_over_t, speed, release, galerkin_modes, mu, diverge, modes):
    length, rho_t, rho_f, tension = 30.0, 0.45, 0.5, 200.0
    c_div = math.sqrt(tension / rho_f)
    if diverge:  # beyond divergence: no oscillation exists
        c0, mu, expect, reason = (1.05 + speed) * c_div, 0.0, EXIT_NO_SOLUTION, "divergence"
    else:
        c0, expect, reason = speed * c_div, EXIT_OK, ""
        mu = min(mu, max(0.0, 0.95 / max(speed, 1e-9) - 1.0))  # peak speed < 0.95 c_div
    m = rho_t + rho_f
    omega1 = math.pi / length * math.sqrt(max(tension - rho_f * c0**2, 1e-3 * tension) / m)
    fluid = {"mass_per_length": rho_f, "velocity": c0}
    analyses = ["modal", "transient"]
    if mu > 0.0:
        fluid |= {"pulsation_amplitude": mu, "pulsation_frequency": 2.0 * omega1}
        analyses.append("stability")
    assert_outcome(
        {
            "case": {"name": "prop-fluid-line", "analyses": analyses},
            "tether": {
                "length": length,
                "mass_per_length": rho_t,
                "axial_stiffness": ea_over_t * tension,
                "damping_ratio": 0.01,
            },
            "tension": {"model": "uniform", "value": tension},
            "fluid": fluid,
            "transient": {
                "duration": 10.0 * 2.0 * math.pi / omega1,
                "initial_midspan": release * length,
                "modes": galerkin_modes,
            },
            "solver": {"modes": modes},
        },
        expect,
        reason,
    )
