"""Test-session settings and fixtures shared by all test files."""

from __future__ import annotations

import pytest

from fem_tether.blas import default_to_one_blas_thread

# As the CLI does: one BLAS thread for our small dense matrices, set before numpy is
# imported by any test module.
default_to_one_blas_thread()

# --------------------------------------------------------------------------- shared case texts
# Used by several test files through the fixtures below (``def test_x(small_taut): ...``).

#: A small taut string, modal only, 3 modes: quick through the pipeline and the report.
_SMALL_TAUT = """
[case]
name = "small-taut"
description = "Taut string for the report test"
analyses = ["modal"]

[tether]
length = 50.0
mass_per_length = 0.4
axial_stiffness = 1.0e6

[tension]
model = "uniform"
value = 60.0

[solver]
modes = 3
"""

#: The contract's gravity-gradient example (contract.md, "Three valid examples"), verbatim.
_ORBIT_RADIAL = """
[case]
name = "orbit-radial"

[tether]
length = 20000.0
mass_per_length = 0.02
axial_stiffness = 2.0e6

[tension]
model = "gravity_gradient"
lower_mass = 1000.0
upper_mass = 1000.0
lower_radius = 6.778e6
"""


def _orbit_at_rate(name: str, orbit_rate: float) -> str:
    """``_ORBIT_RADIAL`` named ``name``, modal only, orbiting at ``orbit_rate`` [rad/s].

    Its equilibrium orbit rate is about 1.13e-3 rad/s; far below it the tether is slack.
    """
    header = 'name = "orbit-radial"\n'
    assert header in _ORBIT_RADIAL
    return (
        _ORBIT_RADIAL.replace(header, f'name = "{name}"\nanalyses = ["modal"]\n')
        + f"orbit_rate = {orbit_rate!r}\n"
    )


@pytest.fixture(scope="session")
def small_taut() -> str:
    """Case text: a small taut string, modal only, 3 modes (quick through the report)."""
    return _SMALL_TAUT


@pytest.fixture(scope="session")
def orbit_radial() -> str:
    """Case text: the contract's gravity-gradient example, verbatim."""
    return _ORBIT_RADIAL


@pytest.fixture(scope="session")
def orbit_at_rate():
    """``orbit_at_rate(name, rate)``: the gravity-gradient example text, modal only, at
    orbit rate ``rate`` [rad/s] (equilibrium about 1.13e-3 rad/s; far below: slack)."""
    return _orbit_at_rate
