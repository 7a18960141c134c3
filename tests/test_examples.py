"""The scripts in examples/ run (compute at import) and give the right numbers.

Each example is imported as a module, as scikit-fem's tests import its examples, and its
numbers are compared with references computed here, independently of fem_tether: closed
forms written out from their derivation, and a shooting solution of the rotating
tether's continuum problem with scipy alone.

Tolerance: the FEM's default mesh is built to meet the relative tolerance of its
verification checks, 1e-7 per frequency (``fem_tether.analyses.modal.TOLERANCE``;
measured 1e-10 to 1e-13 for the strings, but 6e-8 for the sixth mode of the hose at 0.87
of its divergence speed, where the modes carry a phase exp(i k s) whose wavenumber grows
as p - rho_F c^2 -> 0). The references below are exact to round-off (closed forms) or to
about 1e-11 (the shooting: DOP853 at rtol 1e-12, roots to 1e-14), so 1e-7 is the error
model of every FEM comparison here.
"""

from __future__ import annotations

import importlib.util
import math
import re
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
FEM_ACCURACY = 1e-7  # relative: the tolerance the default mesh is built to meet


def _import(name: str):
    spec = importlib.util.spec_from_file_location(
        f"fem_tether_example_{name}", EXAMPLES / f"{name}.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)  # computes, plots nothing (that is under __main__)
    return module


@pytest.fixture(scope="module")
def taut_string():
    return _import("taut_string")


@pytest.fixture(scope="module")
def rotating_tether():
    return _import("rotating_tether")


@pytest.fixture(scope="module")
def steady_flow_hose():
    return _import("steady_flow_hose")


def test_every_example_is_tested():
    from fem_tether.analyses.modal import TOLERANCE

    tested = {"taut_string", "rotating_tether", "steady_flow_hose"}
    assert {p.stem for p in EXAMPLES.glob("*.py")} == tested
    assert FEM_ACCURACY == TOLERANCE  # the checks' error model, stated once above


# --------------------------------------------------------------------------- (a) taut string
def test_taut_string_matches_the_exact_stretched_string(taut_string):
    ex = taut_string
    # rho w_tt = p w_ss on 0 < s < L, w = 0 at both ends, p = T / (1 + T/EA) (the tension
    # per unit stretched length seen in the material coordinate): w = sin(n pi s / L),
    # omega_n^2 = p (n pi / L)^2 / rho.
    p = ex.TENSION / (1.0 + ex.TENSION / ex.EA)
    n = np.arange(1, ex.MODES + 1)
    reference = n * math.pi / ex.LENGTH * math.sqrt(p / ex.RHO)
    assert_allclose(ex.omega, reference, rtol=FEM_ACCURACY, atol=0.0)
    assert_allclose(ex.omega_out, reference, rtol=FEM_ACCURACY, atol=0.0)
    assert_allclose(ex.exact, reference, rtol=4e-16 * 8, atol=0.0)  # the example's own formula
    assert ex.result.passed and ex.result.message == ""
    assert len(ex.result.checks) == len(ex.result.results["checks"]) > 0


# --------------------------------------------------------------------------- (b) rotating
def _rotating_reference(length, rho, ea, spin_rate, end_mass, n_modes):
    """Out-of-plane eigenvalues lambda_n = omega_n^2 [1/s^2] of a spinning tether by shooting.

    Statics, in the material coordinate s (unstretched): x' = 1 + T/EA (cable law), T' =
    -rho Omega^2 x (centrifugal load), x(0) = 0 at the spin axis, T(L) = M_E Omega^2 x(L) at
    the tip mass. Modes: (p w')' + rho lambda w = 0, p = T / (1 + T/EA), w(0) = w(L) = 0
    (tip held transversely). Integrated together as [x, T, w, p w'] from s = 0.
    """
    w2 = spin_rate**2

    def statics(s, y):
        x, t = y
        return [1.0 + t / ea, -rho * w2 * x]

    def tip_balance(t0):
        y = solve_ivp(statics, (0.0, length), [0.0, t0], method="DOP853", rtol=1e-13, atol=1e-12).y[
            :, -1
        ]
        return y[1] - end_mass * w2 * y[0]

    guess = end_mass * w2 * length + 0.5 * rho * w2 * length**2  # inextensible root tension
    root_tension = brentq(tip_balance, 0.5 * guess, 2.0 * guess, xtol=1e-12, rtol=1e-15)

    def tip_deflection(lam):
        def rhs(s, y):
            x, t, w, pw = y
            return [1.0 + t / ea, -rho * w2 * x, pw * (1.0 + t / ea) / t, -rho * lam * w]

        y = solve_ivp(
            rhs,
            (0.0, length),
            [0.0, root_tension, 0.0, 1.0],
            method="DOP853",
            rtol=1e-12,
            atol=1e-14,
        ).y[:, -1]
        return y[2]

    # w(L; lambda) changes sign once per mode: bracket on a grid fine against the spacing
    mean_speed = math.sqrt(root_tension / rho)  # upper bound of the wave speed
    grid = np.linspace(1e-6, ((n_modes + 1) * math.pi * mean_speed / length) ** 2, 40 * n_modes)
    values = [tip_deflection(lam) for lam in grid]
    roots = [
        brentq(tip_deflection, a, b, xtol=1e-14, rtol=1e-14)
        for a, b, fa, fb in zip(grid[:-1], grid[1:], values[:-1], values[1:], strict=True)
        if fa * fb < 0.0
    ]
    assert len(roots) >= n_modes
    return np.array(roots[:n_modes])


def test_rotating_tether_spectra_match_an_independent_shooting_solution(rotating_tether):
    ex = rotating_tether
    tether, tension = ex.case.tether, ex.case.tension
    lam = _rotating_reference(
        tether.length,
        tether.mass_per_length,
        tether.axial_stiffness,
        tension.spin_rate,
        tension.end_mass,
        ex.out_of_plane.size,
    )
    # out of plane q = 0: omega^2 = lambda; in plane q = -Omega^2: omega^2 = lambda - Omega^2
    assert_allclose(ex.out_of_plane, np.sqrt(lam), rtol=FEM_ACCURACY, atol=0.0)
    assert_allclose(ex.in_plane, np.sqrt(lam - tension.spin_rate**2), rtol=FEM_ACCURACY, atol=0.0)
    # what the example prints beside them is what results.json holds
    assert ex.coriolis.size == ex.in_plane.size and ex.result.passed
    for plane in ("in_plane", "out_of_plane"):
        assert ex.perturbation[plane] == ex.result.results["modal"][plane]["perturbation"]["omega"]


# --------------------------------------------------------------------------- (c) flow
def test_steady_flow_hose_matches_the_exact_string_with_flow(steady_flow_hose):
    ex = steady_flow_hose
    # (rho_F + rho_T) w_tt + 2 rho_F c w_st - (p - rho_F c^2) w_ss = 0, w = 0 at both
    # ends: w = exp(i omega t) sin(n pi s / L) exp(i k s) with the travelling-wave
    # dispersion gives omega_n = n pi (p - rho_F c^2) / (L sqrt((rho_F + rho_T) p -
    # rho_F rho_T c^2)), p = T / (1 + T/EA) for the stretched line.
    p = ex.TENSION / (1.0 + ex.TENSION / ex.EA)
    n = np.arange(1, ex.omega.shape[1] + 1)
    for c, omega in zip(ex.SPEEDS, ex.omega, strict=True):
        rf, rt = ex.RHO_F, ex.RHO_T
        reference = (
            n * math.pi * (p - rf * c**2) / (ex.LENGTH * math.sqrt((rf + rt) * p - rf * rt * c**2))
        )
        assert_allclose(omega, reference, rtol=FEM_ACCURACY, atol=0.0, err_msg=f"c = {c}")
    assert ex.divergence_speed == pytest.approx(math.sqrt(p / ex.RHO_F), rel=1e-15)
    assert ex.SPEEDS[-1] < ex.divergence_speed < ex.TOO_FAST
    assert "divergence" in ex.beyond.message and ex.beyond.results == {}


# --------------------------------------------------------------------------- the README
def _readme_python_blocks() -> list[str]:
    text = (EXAMPLES.parent / "README.md").read_text(encoding="utf-8")
    section = text[text.index("\n## Python\n") :]
    section = section[: section.index("\n## ", 1)]
    return re.findall(r"```python\n(.*?)```", section, flags=re.S)


def _readme_block(marker: str) -> str:
    """The one Python block of the README's Python section that contains ``marker``."""
    found = [block for block in _readme_python_blocks() if marker in block]
    assert len(found) == 1, f"{len(found)} README Python blocks contain {marker!r}"
    return found[0]


def test_the_readme_python_section_runs(tmp_path, monkeypatch):
    import fem_tether as ft

    overview = _readme_python_blocks()[0]
    taut = _readme_block("ft.solve_case(ft.Case(")
    monkeypatch.chdir(tmp_path)
    exec(compile(overview, "README overview", "exec"), {})  # noqa: S102
    assert (tmp_path / "out" / "rotating-mass-ratio-1p0" / "results.json").is_file()
    # the second block ends in the invalid case its last comment shows
    body, _, raising = taut.rpartition("ft.solve_case(ft.Case(")
    namespace: dict = {}
    exec(compile(body, "README taut string", "exec"), namespace)  # noqa: S102
    p = 100.0 / (1.0 + 100.0 / 1.0e6)
    assert_allclose(
        namespace["omega"],
        np.arange(1, 9) * math.pi / 100.0 * math.sqrt(p / 0.5),
        rtol=FEM_ACCURACY,
        atol=0.0,
    )
    message = re.search(r"# CaseError: (.*)", raising).group(1)
    with pytest.raises(ft.CaseError) as info:
        exec(
            compile("ft.solve_case(ft.Case(" + raising, "README raising", "exec"),  # noqa: S102
            namespace,
        )
    assert info.value.problems == (message,)


def test_the_readme_kernel_block_runs():
    """The README's kernel example: the kernel fed by hand and the case adapter give the
    same history to the bit, and the Fig. 6 case grows in both the transient fit and the
    Floquet exponent (the paper's verdict)."""
    kernels = _readme_block("galerkin.simulate(")
    namespace: dict = {}
    exec(compile(kernels, "README kernels", "exec"), namespace)  # noqa: S102
    np.testing.assert_array_equal(namespace["same"].coordinates, namespace["tr"].coordinates)
    assert namespace["growth"] > 0.0 and namespace["floquet"] > 0.0


@pytest.mark.slow
def test_the_readme_studies_block_runs():
    """The README's "Studies from Python" block runs and says what its comments claim:
    FEM orders 2p on the taut string, Table 1 to half its last printed digit, the
    accuracy map's first-order error slope ~2 (the error of a first-order theory is
    second order in the mass ratio)."""
    studies = _readme_block("from fem_tether.studies import")
    namespace: dict = {}
    exec(compile(studies, "README studies", "exec"), namespace)  # noqa: S102
    taut = next(p for p in namespace["study"].problems if p.problem.key == "taut_string")
    assert_allclose([s.observed_order for s in taut.series], [2.0, 4.0, 6.0], rtol=0.1)
    assert namespace["table1"].residual <= 5e-4
    assert_allclose(namespace["amap"].first_slope, 2.0, rtol=0.1)
