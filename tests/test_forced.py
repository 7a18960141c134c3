"""The forced analysis: exact taut-string response, modal vs direct, participation, input.

References: the closed-form receptance and support transmissibility of the stretched
string (``fem_tether.exact_forced``, derived in its docstring), the exact effective
masses 2 rho L / (n pi)^2 of support excitation, the rigid swing of a rotating tether's
free tip (modal mass at the tip I / x_tip^2 = M_E + rho L / 3 when inextensible).
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

import fem_tether as ft
from fem_tether import exact_forced
from fem_tether.analyses import forced
from fem_tether.errors import CaseError
from fem_tether.fem import harmonic

LENGTH, RHO, EA, TENSION = 100.0, 0.5, 1.0e6, 100.0
P = TENSION / (1.0 + TENSION / EA)
OMEGA_1 = np.pi / LENGTH * np.sqrt(P / RHO)
POSITIONS = [10.0, 30.0, 50.0, 85.0]


def taut(
    excitation="point_force",
    *,
    zeta=0.0,
    modes=6,
    frequency_max=5.0,
    points=300,
    tension=None,
    extra=None,
):
    forced_table = {
        "excitation": excitation,
        "response_positions": POSITIONS,
        "frequency_min": 0.02,
        "frequency_max": frequency_max,
        "points": points,
    }
    if excitation == "point_force":
        forced_table["force_position"] = 30.0
    forced_table.update(extra or {})
    return ft.load_case(
        {
            "case": {"name": "forced-test"},
            "tether": {
                "length": LENGTH,
                "mass_per_length": RHO,
                "axial_stiffness": EA,
                "damping_ratio": zeta,
            },
            "tension": tension or {"model": "uniform", "value": TENSION},
            "solver": {"modes": modes},
            "forced": forced_table,
        }
    )


def away_from_resonances(omega, window=0.02):
    n = np.arange(1, int(omega[-1] / OMEGA_1) + 3)
    return np.min(np.abs(omega[:, None] / (n * OMEGA_1)[None, :] - 1.0), axis=1) > window


# --------------------------------------------------------------------------- exact
@pytest.mark.parametrize("excitation", ["point_force", "support_motion"])
def test_direct_solve_matches_the_exact_taut_string_within_1e_8(excitation):
    case = taut(excitation, modes=16)
    out = forced.run(case, {})
    omega = out.data.planes["in_plane"].omega
    keep = away_from_resonances(omega)
    if excitation == "point_force":
        exact = exact_forced.string_receptance(omega, 30.0, POSITIONS, LENGTH, TENSION, RHO, EA)
    else:
        exact = exact_forced.string_transmissibility(omega, POSITIONS, LENGTH, TENSION, RHO, EA)
    for plane in ("in_plane", "out_of_plane"):
        direct = out.data.planes[plane].responses["direct"]
        error = np.max(np.abs(direct - exact)[:, keep]) / np.max(np.abs(exact[:, keep]))
        assert error <= 1e-8, f"{plane}: {error:.3g}"
    verification = [c for c in out.checks if c.name.endswith("direct.vs_exact")]
    assert len(verification) == 2 and all(c.passed for c in verification)


def test_static_limit_is_positive_and_the_string_flexibility():
    """A positive force gives a positive static deflection: w = b (L - a) / (p L)."""
    case = taut(extra={"frequency_min": 1e-4, "frequency_max": 1e-3, "points": 10})
    out = forced.run(case, {})
    direct = out.data.planes["out_of_plane"].responses["direct"][:, 0]
    b = np.array(POSITIONS)
    static = np.where(b <= 30.0, b * (LENGTH - 30.0), 30.0 * (LENGTH - b)) / (P * LENGTH)
    # omega = 1e-4 rad/s: the dynamic part is (omega / omega_1)^2 ~ 5e-8 of the static
    assert_allclose(direct.real, static, rtol=1e-6)
    assert np.all(direct.real > 0.0)


def test_the_exact_check_fails_when_the_fem_is_wrong(monkeypatch):
    """A 1e-6 too large tension in the closed form must fail the verification."""
    original = exact_forced.string_receptance

    def skewed(omega, a, b, length, tension, rho, ea):
        return original(omega, a, b, length, tension * (1 + 1e-6), rho, ea)

    monkeypatch.setattr(exact_forced, "string_receptance", skewed)
    out = forced.run(taut(modes=16), {})
    checks = [c for c in out.checks if c.name.endswith("direct.vs_exact")]
    assert checks and not any(c.passed for c in checks)


# --------------------------------------------------------------------------- modal vs direct
@pytest.mark.parametrize("excitation", ["point_force", "support_motion"])
def test_modal_within_1e_3_with_the_static_correction_and_worse_without(excitation):
    # 10 modes, frequency_max = 2.5 rad/s between omega_5 and omega_6, half of omega_11 =
    # 4.9 rad/s: what the static correction leaves out is ~ (omega / omega_11)^2 = 0.26 of
    # the left-out modes' part (and 2 zeta omega / omega_11 for their damping)
    case = taut(excitation, zeta=0.02, modes=10, frequency_max=2.5)
    out = forced.run(case, {})
    data = out.data.planes["in_plane"]
    direct = data.responses["direct"]
    scale = np.max(np.abs(direct))
    corrected = np.max(np.abs(data.responses["modal"] - direct)) / scale
    truncated = np.max(np.abs(data.truncated - direct)) / scale
    assert corrected <= 1e-3, corrected
    assert truncated >= 4.0 * corrected, (truncated, corrected)
    # the stated bound of the left-out modes holds pointwise
    assert np.all(np.abs(data.responses["modal"] - direct) <= data.bound + 1e-12 * scale)
    check = next(c for c in out.checks if c.name == "forced.in_plane.modal.vs_direct")
    assert check.passed and check.kind == "consistency"


def test_all_modes_superposed_equal_the_damped_direct_solve():
    """With every mode the residual vanishes: modal == direct with C = M Phi 2 zeta Omega
    Phi^T M (the dense, damped path of the direct solve)."""
    case = taut(zeta=0.05, frequency_max=3.0, points=40)
    model = harmonic.build_model(case, n_modes=6, breakpoints=(30.0,))
    system = model.planes["in_plane"]
    free = system.free
    k, m = system.stiffness[free][:, free], system.mass[free][:, free]
    basis = harmonic.modal_basis(k, m, 6)
    excitation = forced._excitation(case, model, "in_plane")
    omega = forced.frequency_grid(case.forced)
    direct = harmonic.direct_response(
        forced._direct_plain(system, excitation, harmonic.modal_damping(m, basis, 0.05)), omega
    )
    every = harmonic.modal_response(
        k, m, basis, k.shape[0], 0.05, excitation.load, excitation.rows, excitation.offset, omega
    )
    assert_allclose(every.response, direct, rtol=0, atol=1e-10 * np.max(np.abs(direct)))


# --------------------------------------------------------------------------- participation
def test_support_effective_masses_are_exact_and_sum_to_r_m_r():
    case = taut("support_motion", modes=6, frequency_max=2.5, points=20)
    model = harmonic.build_model(case, n_modes=6)
    system = model.planes["out_of_plane"]
    free = system.free
    k, m = system.stiffness[free][:, free], system.mass[free][:, free]
    basis = harmonic.modal_basis(k, m, 6)
    excitation = forced._excitation(case, model, "out_of_plane")
    gamma = basis.vectors.T @ excitation.load  # every mode
    # r extended by the support's 1: r^T M r, less the support node's own consistent mass
    full = np.zeros(system.mass.shape[0])
    full[free], full[system.support_dof] = excitation.influence, 1.0
    s0 = system.support_dof
    own = system.mass[s0, s0] - system.mass[s0, free] @ np.linalg.solve(m, system.mass[free, s0])
    assert_allclose(np.sum(gamma**2), full @ system.mass @ full - own, rtol=1e-12)
    # the influence vector is the exact quasi-static shape 1 - s/L (linear: in the space)
    s = np.linspace(0.0, LENGTH, 41)
    assert_allclose(model.interpolation(s) @ full, 1.0 - s / LENGTH, atol=1e-12)
    assert_allclose(full @ system.mass @ full, RHO * LENGTH / 3.0, rtol=1e-12)
    # first modes against 2 rho L / (n pi)^2 (a functional of the mode: h^(p+1) accurate)
    n = np.arange(1, 7)
    assert_allclose(
        gamma[:6] ** 2, exact_forced.string_support_effective_mass(n, LENGTH, RHO), rtol=1e-8
    )
    out = forced.run(case, {})
    check = next(c for c in out.checks if c.name == "forced.in_plane.modal.effective_mass_sum")
    assert check.passed
    fragment = out.results["forced"]["out_of_plane"]["modal"]["participation"]
    assert_allclose(
        fragment["effective_mass"],  # the analysis's own (refined) mesh
        exact_forced.string_support_effective_mass(n, LENGTH, RHO),
        rtol=1e-8,
    )


def test_rigid_swing_of_a_free_tip_has_the_tip_body_plus_a_third_of_the_tether():
    """Point force at a free tip: modal mass of the rigid in-plane swing at the tip is
    I / x_tip^2 = M_E + rho L / 3 (inextensible; stretch T/EA ~ 2e-4 changes it by less)."""
    end_mass = 50.0
    case = taut(
        tension={"model": "rotating", "spin_rate": 0.2, "end_mass": end_mass, "boundary": "free"},
        modes=8,
        frequency_max=4.0,
        points=100,
        extra={"force_position": LENGTH, "spacing": "log"},
    )
    out = forced.run(case, {})
    plane = out.data.planes["in_plane"]
    assert plane.modal_omega[0] == 0.0
    assert_allclose(plane.effective_mass[0], end_mass + RHO * LENGTH / 3.0, rtol=1e-3)
    modal_vs_direct = [c for c in out.checks if c.name.endswith("modal.vs_direct")]
    assert len(modal_vs_direct) == 2 and all(c.passed for c in modal_vs_direct)
    # Coriolis changes the in-plane response, and only there
    fragment = out.results["forced"]
    assert "direct_no_coriolis" in fragment["in_plane"]
    assert "direct_no_coriolis" not in fragment["out_of_plane"]
    coupled = plane.responses["direct"]
    plain = plane.responses["direct_no_coriolis"]
    assert np.max(np.abs(coupled - plain)) > 1e-6 * np.max(np.abs(plain))


# --------------------------------------------------------------------------- input
GOOD = """
[case]
name = "forced-input"
[tether]
length = 100.0
mass_per_length = 0.5
axial_stiffness = 1.0e6
[tension]
model = "uniform"
value = 100.0
[forced]
force_position = 30.0
response_positions = [50.0]
frequency_min = 0.1
frequency_max = 2.0
"""


def messages(tmp_path, text):
    path = tmp_path / "case.toml"
    path.write_text(text)
    with pytest.raises(CaseError) as info:
        ft.load_case(path)
    return info.value.problems


@pytest.mark.parametrize(
    "change, expected",
    [
        (
            ("frequency_max = 2.0", "frequency_max = 0.05"),
            "forced.frequency_max = 0.05: expected > forced.frequency_min = 0.1 [rad/s]",
        ),
        (
            ("frequency_min = 0.1", "frequency_min = 0.0"),
            "forced.frequency_min = 0.0: expected > 0 [rad/s]",
        ),
        (
            ("frequency_max = 2.0", "frequency_max = 2.0\npoints = 5"),
            "forced.points = 5: expected in 10..20000",
        ),
        (
            ("frequency_max = 2.0", "frequency_max = 2.0\npoints = 20.5"),
            "forced.points = 20.5: expected an integer",
        ),
        (
            ("frequency_max = 2.0", 'frequency_max = 2.0\nspacing = "cubic"'),
            "forced.spacing = 'cubic': expected one of linear, log",
        ),
        (
            ("frequency_max = 2.0", 'frequency_max = 2.0\nexcitation = "shaker"'),
            "forced.excitation = 'shaker': expected one of point_force, support_motion",
        ),
        (
            ("force_position = 30.0\n", ""),
            "forced.force_position: missing; required with forced.excitation = 'point_force'",
        ),
        (
            ("force_position = 30.0", "force_position = 120.0"),
            "forced.force_position = 120.0: expected in [0, tether.length = 100.0] [m]",
        ),
        (
            ("force_position = 30.0", "force_position = 0.0"),
            "forced.force_position = 0.0: the end there is held transversely",
        ),
        (
            ("response_positions = [50.0]", "response_positions = [50.0, 101.0]"),
            "forced.response_positions = [50.0, 101.0]: 101.0 beyond tether.length = 100.0",
        ),
        (
            ("response_positions = [50.0]", 'response_positions = ["mid"]'),
            "forced.response_positions = ['mid']: expected a list of numbers [m]",
        ),
        (
            ("response_positions = [50.0]", "response_positions = []"),
            "forced.response_positions = []: expected a list of 1..50 positions >= 0 [m]",
        ),
        (
            ("frequency_max = 2.0", "frequency_max = 2.0\nfrequency_step = 0.1"),
            "forced.frequency_step = 0.1: unknown key",
        ),
        (
            ("force_position = 30.0", 'excitation = "support_motion"\nforce_position = 30.0'),
            "forced.force_position = 30.0: applies only with forced.excitation = 'point_force'",
        ),
    ],
)
def test_bad_forced_input_names_file_key_value_and_unit(tmp_path, change, expected):
    old, new = change
    problems = messages(tmp_path, GOOD.replace(old, new))
    assert any(expected in p for p in problems), problems
    assert all(p.startswith(str(tmp_path / "case.toml")) for p in problems)


def test_a_mesh_beyond_the_dense_limit_is_bad_input_for_forced(tmp_path):
    text = GOOD.replace("[forced]", "[solver]\nelements = 300\n[forced]")
    problems = messages(tmp_path, text)
    assert any(
        "solver.elements = 300: with solver.order = 8 the mesh has 2401 nodes; the "
        "forced analysis" in p
        for p in problems
    ), problems


def test_support_motion_needs_held_ends(tmp_path):
    text = GOOD.replace("force_position = 30.0\n", 'excitation = "support_motion"\n').replace(
        "value = 100.0", 'value = 100.0\nboundary = "free"\nend_mass = 5.0'
    )
    problems = messages(tmp_path, text)
    assert any(
        "forced.excitation = 'support_motion': needs both ends held" in p for p in problems
    ), problems


def test_the_forced_table_and_the_analysis_go_together(tmp_path):
    only_table = GOOD.replace("[case]", '[case]\nanalyses = ["modal"]')
    assert any(
        "[forced]: the [forced] table needs 'forced' in case.analyses" in p
        for p in messages(tmp_path, only_table)
    )
    only_name = GOOD[: GOOD.index("[forced]")].replace("[case]", '[case]\nanalyses = ["forced"]')
    assert any(
        "case.analyses includes 'forced': it needs a [forced] table" in p
        for p in messages(tmp_path, only_name)
    )
    fluid = GOOD.replace(
        "[forced]", "[fluid]\nmass_per_length = 0.1\nvelocity = 1.0\n[forced]"
    ).replace("[case]", '[case]\nanalyses = ["modal", "forced"]')
    assert any("'forced' does not apply" in p for p in messages(tmp_path, fluid))
    # without a [forced] table a case's default analyses are unchanged
    plain = GOOD[: GOOD.index("[forced]")]
    path = tmp_path / "plain.toml"
    path.write_text(plain)
    assert ft.load_case(path).analyses == ("modal",)


def test_bad_forced_input_is_exit_2_through_the_cli(tmp_path, capsys):
    from fem_tether.cli import main

    path = tmp_path / "bad.toml"
    path.write_text(GOOD.replace("frequency_max = 2.0", "frequency_max = -1.0"))
    assert main(["run", str(path), "--out", str(tmp_path / "out"), "--no-figures"]) == 2
    assert "forced.frequency_max = -1.0" in capsys.readouterr().err
    assert not (tmp_path / "out" / "forced-input").exists()


# --------------------------------------------------------------------------- end to end
def test_console_script_runs_a_forced_case_and_writes_its_results(tmp_path):
    script = shutil.which("fem-tether", path=str(Path(sys.executable).parent))
    assert script is not None, "the console script fem-tether is not installed"
    path = tmp_path / "case.toml"
    path.write_text(
        GOOD.replace("frequency_max = 2.0", "frequency_max = 2.0\npoints = 40")
        .replace("[case]", '[case]\nanalyses = ["forced"]')
        .replace("response_positions = [50.0]", "response_positions = [30.0, 70.0]")
    )
    done = subprocess.run(
        [script, "run", str(path), "--out", str(tmp_path / "out"), "--no-figures"],
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr
    folder = tmp_path / "out" / "forced-input"
    results = json.loads((folder / "results.json").read_text())
    fragment = results["forced"]
    assert fragment["unit"] == "m/N" and fragment["excitation"] == "point_force"
    for plane in ("in_plane", "out_of_plane"):
        for method in ("modal", "direct"):
            entry = fragment[plane][method]
            assert len(entry["omega"]) == 40
            assert np.array(entry["response_real"]).shape == (2, 40)
            assert np.array(entry["response_imag"]).shape == (2, 40)
        assert len(fragment[plane]["modal"]["participation"]["effective_mass"]) == 6
    names = {c["name"]: c for c in results["checks"]}
    assert names["forced.in_plane.direct.vs_exact"]["passed"]
    assert "forced" in results["timing"]


# --------------------------------------------------------------------------- time domain
ROTATING_FIXED = {"model": "rotating", "spin_rate": 0.2, "end_mass": 50.0}


@pytest.mark.parametrize("excitation", ["point_force", "support_motion"])
def test_time_integration_of_the_fem_reaches_the_direct_steady_state(excitation):
    case = taut(
        excitation,
        zeta=0.02,
        tension=ROTATING_FIXED,
        modes=8,
        frequency_max=4.0,
        points=60,
        extra={"force_position": 40.0} if excitation == "point_force" else None,
    )
    out = forced.run(case, {})
    check = next(c for c in out.checks if c.name == "forced.in_plane.direct.vs_time_domain")
    assert check.passed, (check.rel_error, check.tolerance)
    assert check.tolerance < 1e-3  # a check that can see a wrong sign of a term


def test_a_wrong_sign_of_the_damping_load_fails_the_time_domain_check(monkeypatch):
    """The frequency-domain load of support motion with the sign of its damping term
    i omega C r flipped (a plausible slip): the time integration, which builds its load
    from y(t), disagrees."""
    original = harmonic.harmonic_load

    def flipped(system, omega):
        load = original(system, omega)
        if system.support is None or system.damping is None:
            return load
        return load - 2j * omega * (system.damping @ system.support[3])

    monkeypatch.setattr(harmonic, "harmonic_load", flipped)
    case = taut(
        "support_motion", zeta=0.02, tension=ROTATING_FIXED, modes=8, frequency_max=4.0, points=60
    )
    out = forced.run(case, {})
    check = next(c for c in out.checks if c.name == "forced.in_plane.direct.vs_time_domain")
    assert not check.passed, (check.rel_error, check.tolerance)


def test_the_coriolis_direct_solve_resonates_at_the_modal_analysis_coriolis_frequency():
    """Undamped, the in-plane response changes sign through a resonance: just below and
    above omega_1 of the Coriolis eigenproblem (``solve_modal``'s gyroscopic solver, a
    different code path) for the coupled direct solve, not for the plain one, whose
    resonance is omega_1 without Coriolis (9e-5 higher here, a shift >> 1e-6)."""
    from fem_tether.fem import solve_modal

    case = taut(
        tension=ROTATING_FIXED,
        modes=6,
        frequency_max=1.0,
        points=20,
        extra={"force_position": 40.0},
    )
    modal = solve_modal(case)
    w_c, w_0 = float(modal.in_plane_coriolis[0]), float(modal.in_plane.omega[0])
    assert abs(w_0 / w_c - 1.0) > 5e-5
    model = forced._model(case, 1.0)
    system = model.planes["in_plane"]
    excitation = forced._excitation(case, model, "in_plane")
    around = w_c * np.array([1.0 - 1e-6, 1.0 + 1e-6])
    coupled = harmonic.direct_response(
        forced._direct_coriolis(system, excitation, None, 0.0, 6), around
    ).real
    plain = harmonic.direct_response(forced._direct_plain(system, excitation, None), around).real
    assert np.all(np.sign(coupled[:, 0]) == -np.sign(coupled[:, 1]))
    assert np.all(np.sign(plain[:, 0]) == np.sign(plain[:, 1]))
    # 1e-6 from its resonance against ~9e-5 from the plain one's: ~45x in the mode's term
    assert np.min(np.abs(coupled)) > 10.0 * np.max(np.abs(plain))


def test_bode_and_participation_figures_are_written(tmp_path):
    from fem_tether.analyses import REGISTRY

    case = taut(zeta=0.01, frequency_max=2.0, points=30, extra={"spacing": "log"})
    out = forced.run(case, {})
    paths = REGISTRY["forced"].write_figures(case, out, tmp_path)
    assert [p.name for p in paths] == [
        "forced_in_plane.png",
        "forced_out_of_plane.png",
        "forced_participation.png",
    ]
    assert all(p.stat().st_size > 1000 for p in paths)
