"""Exudyn cross-checks: real Exudyn ANCF cable models against exact solutions and the
Galerkin model. References are closed forms (fem_tether.exact, derived independently),
an independent root solve of the end-mass frequency equation, and the Galerkin model.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose
from scipy.optimize import brentq

from fem_tether import exact, exudyn_models, galerkin, signals
from fem_tether.model import Case, ExudynSettings, Fluid, Solver, Tether, Transient, UniformTension

L, RHO, EA, T = 100.0, 0.5, 1.0e6, 100.0


def taut_case(**kw) -> Case:
    return Case(name="t", tether=Tether(L, RHO, EA), tension=UniformTension(T), **kw)


def end_mass_case(mass: float, **kw) -> Case:
    return Case(name="m", tether=Tether(L, RHO, EA), tension=UniformTension(T, "free", mass), **kw)


def end_mass_roots(mass: float, n: int) -> np.ndarray:
    """Independent reference: symmetric tan(kL/2) = -M k/rho, antisymmetric
    tan(kL/2) = rho/(M k) (derived from p w'(L) = M w_tt(L)), p = T/(1 + T/EA)."""
    p = T / (1.0 + T / EA)

    def sym(k):
        return np.sin(k * L / 2) + mass * k / RHO * np.cos(k * L / 2)

    def anti(k):
        return RHO * np.cos(k * L / 2) - mass * k * np.sin(k * L / 2)

    k = np.linspace(1e-9, (n + 1) * np.pi / L, 40001)
    roots = [0.0]
    for f in (sym, anti):
        v = f(k)
        for i in np.nonzero(v[:-1] * v[1:] < 0)[0]:
            roots.append(brentq(f, k[i], k[i + 1], xtol=1e-16))
    return np.sort(roots)[:n] * math.sqrt(p / RHO)


@pytest.mark.exudyn
@pytest.mark.parametrize("plane", ["in_plane", "out_of_plane"])
def test_taut_cable_vs_exact_stretched_string(plane):
    modes = exudyn_models.linearized_modes(taut_case(), plane, elements=36, n_modes=6)
    ref = exact.taut_string_omega(np.arange(1, 7), L, T, RHO, EA)
    assert_allclose(modes.omega, ref, rtol=1e-6, atol=0)
    # the stretch is resolved: the inextensible formula is 5e-5 away
    assert np.all(
        np.abs(modes.omega / exact.taut_string_omega(np.arange(1, 7), L, T, RHO) - 1) > 4e-5
    )


@pytest.mark.exudyn
def test_tensioned_beam_vs_exact_pinned_beam():
    # EI comparable to the tension term on the higher modes (26 % of omega_6^2): the
    # stretched mapping must carry EI (1 + T/EA)^3, or the error is ~3e-5 (measured)
    bending = 1000.0
    case = Case(
        name="b", tether=Tether(L, RHO, EA, bending_stiffness=bending), tension=UniformTension(T)
    )
    modes = exudyn_models.linearized_modes(case, "in_plane", elements=96, n_modes=6)
    ref = exact.pinned_beam_string_omega(np.arange(1, 7), L, T, RHO, bending, EA)
    assert np.all(modes.omega > 0.0)
    # bending-dominated cubic Hermite: order 4, ~0.07 (n/N)^4 = 1.1e-6 for mode 6
    assert_allclose(modes.omega, ref, rtol=2.5e-6, atol=0)
    # one reported mode that is rigid is not its own scale (free ends, modes = 1)
    free = end_mass_case(50.0)
    assert exudyn_models.linearized_modes(free, elements=16, n_modes=1).omega.tolist() == [0.0]


@pytest.mark.exudyn
def test_taut_cable_3d_in_plane_equals_2d():
    two = exudyn_models.linearized_modes(taut_case(), "in_plane", elements=16, n_modes=6)
    three = exudyn_models.linearized_modes(taut_case(), "in_plane", elements=16, n_modes=6, dim=3)
    assert_allclose(three.omega, two.omega, rtol=1e-12)


@pytest.mark.exudyn
def test_eigenvalue_convergence_rate():
    ref = exact.taut_string_omega(2, L, T, RHO, EA)
    counts = np.array([8, 16, 32])
    err = np.array(
        [
            np.abs(
                exudyn_models.linearized_modes(taut_case(), elements=n, n_modes=2).omega[1] / ref
                - 1
            )
            for n in counts
        ]
    )
    rate = -np.polyfit(np.log(counts), np.log(err), 1)[0]
    assert abs(rate - 6.0) < 0.3, f"observed order {rate:.2f}, expected 6 (cubic Hermite)"


@pytest.mark.exudyn
@pytest.mark.parametrize("mass", [500.0, 5.0])
def test_end_mass_tether_vs_transcendental_equation(mass):
    case = end_mass_case(mass)
    ref = end_mass_roots(mass, 6)
    for plane in ("in_plane", "out_of_plane"):
        modes = exudyn_models.linearized_modes(case, plane, elements=36, n_modes=6)
        assert modes.omega[0] == 0.0  # rigid translation, listed as exactly 0
        assert_allclose(modes.omega[1:], ref[1:], rtol=1e-6)
    assert_allclose(exact.end_mass_string_omega(6, L, T, RHO, mass, EA)[1:], ref[1:], rtol=1e-10)


@pytest.mark.exudyn
def test_fluid_line_gyroscopic_vs_exact():
    case = taut_case(fluid=Fluid(0.25, 5.0))
    modes = exudyn_models.linearized_modes(case, elements=48, n_modes=6)
    assert modes.gyroscopic
    p = T / (1.0 + T / EA)
    ref = exact.fluid_string_omega(np.arange(1, 7), L, p, RHO, 0.25, 5.0)
    assert_allclose(modes.omega, ref, rtol=1e-6)
    no_gyro = exact.fluid_string_omega_no_gyro(1, L, p, RHO, 0.25, 5.0)
    assert abs(modes.omega[0] / no_gyro - 1) > 1e-2  # gyroscopic term is in


@pytest.mark.exudyn
def test_galerkin_convention_is_the_unstretched_line():
    modes = exudyn_models.linearized_modes(
        taut_case(), elements=36, n_modes=6, convention="galerkin"
    )
    assert_allclose(modes.omega, exact.taut_string_omega(np.arange(1, 7), L, T, RHO), rtol=1e-6)


@pytest.mark.exudyn
def test_short_transient_vs_galerkin_steady_flow_damped():
    case = Case(
        name="f",
        tether=Tether(L, RHO, EA, damping_ratio=0.01),
        tension=UniformTension(T),
        fluid=Fluid(0.25, 5.0),
        transient=Transient(duration=100.0, initial_midspan=0.01, modes=8, samples=1001),
    )
    gal = galerkin.simulate_case(case)
    exu = exudyn_models.simulate_uniform(case)
    assert_allclose(exu.t, gal.t, rtol=0, atol=1e-12)
    rms = signals.normalised_rms_difference(exu.midspan, gal.midspan)
    assert rms < 2e-2
    guess = float(exact.fluid_string_omega(1, L, T, RHO, 0.25, 5.0))
    fe = signals.fit_damped_sine(exu.t, exu.midspan, guess)
    fg = signals.fit_damped_sine(gal.t, gal.midspan, guess)
    assert_allclose(fe.omega, fg.omega, rtol=1e-4)
    # damping kappa_0 rho_T r_t applied in Exudyn through the consistent mass matrix
    assert fg.growth_rate < -1e-3
    assert_allclose(fe.growth_rate, fg.growth_rate, rtol=5e-2)


@pytest.mark.exudyn
def test_heavy_end_masses_approach_pinned_ends():
    """Released from sin(pi s/L): the Exudyn frequency is the exact end-mass mode,
    and the pinned-end (Galerkin) idealisation error shrinks with the end mass."""
    pinned = float(exact.taut_string_omega(1, L, T, RHO))
    shifts = []
    for mass in (5000.0, 500.0):
        case = end_mass_case(
            mass, transient=Transient(duration=300.0, initial_midspan=0.001, modes=1, samples=2001)
        )
        exu = exudyn_models.simulate_uniform(case, convention="contract")
        spectrum = exact.end_mass_string_omega(4, L, T, RHO, mass, EA)
        target = spectrum[2]  # first symmetric flexible mode (0, antisym., sym., ...)
        fit = signals.fit_damped_sine(exu.t, exu.midspan, target)
        assert_allclose(fit.omega, target, rtol=1e-4)
        shifts.append(fit.omega / pinned - 1)
    assert 0 < shifts[0] < shifts[1]
    assert_allclose(shifts[1] / shifts[0], 10.0, rtol=0.1)  # ~ M_T / M


@pytest.mark.exudyn
def test_no_files_in_working_directory(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    case = taut_case(
        fluid=Fluid(0.25, 5.0),
        transient=Transient(duration=20.0, initial_midspan=0.01, modes=4, samples=501),
    )
    exudyn_models.simulate_uniform(case)
    exudyn_models.linearized_modes(case, elements=8, n_modes=2)
    assert list(tmp_path.iterdir()) == []


def test_cable_map_contract_is_the_stretched_line():
    cm = exudyn_models.cable_map(taut_case(), "contract")
    e = T / EA
    assert_allclose(cm.reference_length, L * (1 + e), rtol=1e-15)
    assert_allclose(cm.mass_per_length * cm.reference_length, RHO * L, rtol=1e-15)
    # axial force at the reference: EA_ref (1 - 1 - eps0) = T
    assert_allclose(-cm.axial_stiffness * cm.reference_axial_strain, T, rtol=1e-14)
    # incremental stiffness d force / d(|dr/ds|) = EA_ref / (1 + e) = EA
    assert_allclose(cm.axial_stiffness / cm.length_factor, EA, rtol=1e-15)


@pytest.mark.exudyn
def test_plugin_checks_pass_on_taut_case():
    from fem_tether.analyses import exudyn as plugin

    case = taut_case(
        analyses=("exudyn",), solver=Solver(modes=4), exudyn=ExudynSettings(elements=16)
    )
    out = plugin.run(case, {})
    names = [c.name for c in out.checks]
    assert "modal.out_of_plane.exudyn.omega_4.vs_exact" in names
    assert all(c.passed for c in out.checks), [c for c in out.checks if not c.passed]
    assert len(out.results["modal"]["in_plane"]["exudyn"]["omega"]) == 4


@pytest.mark.exudyn
def test_gravity_gradient_orbit_frame_vs_fem():
    """Orbit-frame Exudyn cables with the linearised body-force field vs the FEM; the
    transverse gravity stiffness GM/r^3 separates the planes (in plane GM/r^3 - Omega^2,
    out of plane GM/r^3), which both must reproduce."""
    from fem_tether.fem import solve_modal
    from fem_tether.model import GravityGradientTension

    case = Case(
        name="g",
        tether=Tether(20000.0, 0.02, 2e6),
        tension=GravityGradientTension(1000.0, 1000.0, 6.778e6),
        solver=Solver(modes=4),
    )
    fem = solve_modal(case)
    modes = exudyn_models.orbit_frame_modes(case)
    assert_allclose(modes.in_plane, fem.in_plane.omega[:4], rtol=1e-6)
    assert_allclose(modes.out_of_plane, fem.out_of_plane.omega[:4], rtol=1e-6)
    assert_allclose(modes.in_plane_coriolis, fem.in_plane_coriolis[:4], rtol=1e-6)
    assert abs(modes.out_of_plane[0] / modes.in_plane[0] - 1) > 1e-3


@pytest.mark.exudyn
@pytest.mark.slow
def test_rotating_tether_inertial_frame_vs_fem():
    """Hub turning in the inertial frame; rotating-frame frequencies fitted and
    compared with the FEM: out of plane vs ``fem`` (after the exact generalized-alpha
    period correction), in plane vs ``fem_coriolis`` (the plug-in's a-priori bounds)."""
    from fem_tether.analyses import exudyn as plugin
    from fem_tether.fem import solve_modal
    from fem_tether.model import RotatingTension

    case = Case(
        name="r",
        tether=Tether(L, RHO, EA),
        tension=RotatingTension(math.sqrt(0.1), 10.0, "fixed"),
        solver=Solver(modes=3),
    )
    fem = solve_modal(case)
    omegas, run, checks = plugin.rotating_cross_check(case)
    # the record covers ROTATING_MIN_PERIODS periods of the lowest mode
    assert run.t[-1] >= plugin.ROTATING_MIN_PERIODS * 2 * math.pi / fem.in_plane_coriolis[0]
    assert_allclose(omegas["out_of_plane"], fem.out_of_plane.omega[:3], rtol=1e-4)
    assert len(checks) == 6
    for check in checks:
        assert check.passed, check
    # Coriolis is in the transient: in plane it sits nearer fem_coriolis than fem
    assert abs(omegas["in_plane"][0] / fem.in_plane_coriolis[0] - 1) < abs(
        omegas["in_plane"][0] / fem.in_plane.omega[0] - 1
    )


@pytest.mark.exudyn
def test_rotating_transient_tolerances_override_by_their_reported_names():
    """``case.tolerances`` reach the inertial-frame checks under the names they are
    reported with, and an override of the frame model's check does not leak into them."""
    from fem_tether.analyses import exudyn as plugin
    from fem_tether.model import RotatingTension

    own = "modal.out_of_plane.exudyn_transient.omega_1.vs_fem"
    frame = "modal.out_of_plane.exudyn.omega_2.vs_fem"
    case = Case(
        name="r",
        tether=Tether(L, RHO, EA),
        tension=RotatingTension(math.sqrt(0.1), 10.0, "fixed"),
        solver=Solver(modes=3),
        exudyn=ExudynSettings(elements=8, step_size=0.05),
        tolerances={own: 1e-300, frame: 1e-300},
    )
    by_name = {check.name: check for check in plugin.run(case, {}).checks}
    assert by_name[own].tolerance == 1e-300 and not by_name[own].passed
    assert by_name[frame].tolerance == 1e-300
    assert by_name[own].default_tolerance > 1e-300  # the error model's, kept apart
    second = by_name["modal.out_of_plane.exudyn_transient.omega_2.vs_fem"]
    assert second.default_tolerance is None and second.tolerance > 1e-9


@pytest.mark.exudyn
def test_pulsating_flow_growth_rate_vs_galerkin():
    """Unstable (lambda = 0.7 rad/s ~ omega_1 + omega_2) and stable (0.3 rad/s)
    pulsating flow: Exudyn's ALE cable with c(t) prescribed vs the Galerkin model."""
    rates = {}
    for lam in (0.7, 0.3):
        case = Case(
            name="p",
            tether=Tether(L, RHO, EA),
            tension=UniformTension(T),
            fluid=Fluid(0.5, 8.0, 0.4, lam),
            transient=Transient(duration=240.0, initial_midspan=0.001, modes=32, samples=2001),
        )
        gal = galerkin.simulate_case(case)
        exu = exudyn_models.simulate_uniform(case, elements=32)
        window = 4.0 * math.pi / lam
        rates[lam] = (
            signals.windowed_growth_rate(exu.t, exu.midspan, window),
            signals.windowed_growth_rate(gal.t, gal.midspan, window),
        )
        if lam == 0.3:
            assert signals.normalised_rms_difference(exu.midspan, gal.midspan) < 2e-2
    exu_rate, gal_rate = rates[0.7]
    assert gal_rate > 5e-3  # clearly unstable: grows > e^1.2 over the run
    assert_allclose(exu_rate, gal_rate, rtol=5e-2)
    assert abs(rates[0.3][1]) < 1e-3 and abs(rates[0.3][0]) < 1e-3  # bounded


@pytest.mark.exudyn
def test_rotating_frame_free_tip_vs_legendre():
    """Free tip without end mass, nearly inextensible: (T w')' + rho (omega^2 - q) w = 0
    is Legendre's equation (exact.rotating_free_tip_omega), the rigid swing is 0."""
    from fem_tether.model import RotatingTension

    spin = 0.2
    case = Case(
        name="r",
        tether=Tether(L, RHO, 1e9),  # stretch T/EA <= 1e-7
        tension=RotatingTension(spin, 0.0, "free"),
        solver=Solver(modes=4),
    )
    modes = exudyn_models.rotating_frame_modes(case, elements=48)
    for plane, omega in (("in_plane", modes.in_plane), ("out_of_plane", modes.out_of_plane)):
        ref = exact.rotating_free_tip_omega(4, spin, plane)
        flexible = ref > 0
        assert_allclose(omega[flexible], ref[flexible], rtol=1e-6)
        assert np.all(omega[~flexible] == 0.0)
    assert modes.in_plane_coriolis[0] == 0.0


@pytest.mark.exudyn
def test_rotating_frame_coriolis_vs_fem():
    from fem_tether.fem import solve_modal
    from fem_tether.model import RotatingTension

    case = Case(
        name="r",
        tether=Tether(L, RHO, EA),
        tension=RotatingTension(math.sqrt(0.1), 10.0, "fixed"),
        solver=Solver(modes=4),
    )
    fem = solve_modal(case)
    modes = exudyn_models.rotating_frame_modes(case)
    assert_allclose(modes.in_plane_coriolis, fem.in_plane_coriolis[:4], rtol=1e-6)
    assert_allclose(modes.out_of_plane, fem.out_of_plane.omega[:4], rtol=1e-6)
    # Coriolis coupling lowers the in-plane frequencies measurably (3.4e-4 for mode 1)
    assert modes.in_plane_coriolis[0] < modes.in_plane[0] * (1 - 1e-4)


def heavy_tip_case() -> Case:
    """Rotating tether whose tip-mass axial bounce sqrt(EA/(L M_E) - Omega^2) = 7.99 rad/s
    lies among the transverse modes (omega_1 ~ 4.4 rad/s)."""
    from fem_tether.model import RotatingTension

    return Case(
        name="r",
        tether=Tether(L, RHO, 6.4e6),
        tension=RotatingTension(math.sqrt(0.1), 1000.0, "fixed"),
        solver=Solver(modes=4),
    )


def rotating_axial_roots(case: Case, n: int) -> np.ndarray:
    """Independent reference: EA u'' + rho (omega^2 + Omega^2) u = 0, u(0) = 0,
    EA u'(L) = M_E (omega^2 + Omega^2) u(L)  ->  kL tan(kL) = rho L / M_E."""
    t, m = case.tether, case.tension
    beta = t.mass_per_length * t.length / m.end_mass
    x = np.linspace(1e-12, (n + 1) * np.pi, 200001)
    g = x * np.sin(x) - beta * np.cos(x)
    roots = [
        brentq(lambda y: y * np.sin(y) - beta * np.cos(y), x[i], x[i + 1], xtol=1e-15)
        for i in np.nonzero(g[:-1] * g[1:] < 0)[0]
    ]
    k = np.array(roots[:n]) / t.length
    return np.sqrt(t.axial_stiffness * k**2 / t.mass_per_length - m.spin_rate**2)


@pytest.mark.exudyn
def test_rotating_frame_axial_bounce_is_labelled_not_compared_with_transverse_modes():
    """The Coriolis-coupled in-plane list holds transverse modes only, as the FEM's; the
    tip mass's axial bounce is classified by its kinetic energy (axial), listed apart and
    verified against the exact axial frequency."""
    from fem_tether.fem import solve_modal

    case = heavy_tip_case()
    fem = solve_modal(case)
    modes = exudyn_models.rotating_frame_modes(case)
    bounce = rotating_axial_roots(case, 1)[0]
    assert fem.in_plane_coriolis[0] < bounce < fem.in_plane_coriolis[3]  # interleaved
    assert_allclose(modes.in_plane_coriolis, fem.in_plane_coriolis[:4], rtol=1e-6)
    assert_allclose(modes.axial, rotating_axial_roots(case, modes.axial.size), rtol=1e-6)
    # the coupled axial mode is near the uncoupled one (Coriolis shifts it a little)
    assert_allclose(modes.coriolis_axial[0], bounce, rtol=5e-2)


@pytest.mark.exudyn
def test_rigid_threshold_is_relative_to_the_reported_modes():
    """A bending-dominated beam on a fine mesh: its discrete spectrum reaches
    EI (pi N/L)^4, so a threshold relative to the whole spectrum called modes 1-2 rigid.
    The contract's threshold is relative to the largest reported omega^2."""
    bending = 1e5
    case = Case(
        name="b", tether=Tether(L, RHO, EA, bending_stiffness=bending), tension=UniformTension(T)
    )
    modes = exudyn_models.linearized_modes(case, "in_plane", elements=96, n_modes=6)
    ref = exact.pinned_beam_string_omega(np.arange(1, 7), L, T, RHO, bending, EA)
    assert np.all(modes.omega > 0.0)
    # bending-dominated cubic Hermite: order 4, ~0.07 (n/N)^4 = 1.1e-6 for mode 6
    assert_allclose(modes.omega, ref, rtol=2.5e-6, atol=0)


@pytest.mark.exudyn
def test_symbolic_flow_speed_gives_the_python_callback_history():
    """The ALE speed c(t) of eq. (28) runs as an Exudyn symbolic user function (C++): the
    same doubles as the Python callback it replaces, at every time and in the history
    (a short pulsating run, both ways, compared bit for bit)."""
    import exudyn as exu
    from exudyn.itemInterface import SensorNode

    from fem_tether.exudyn_models.cable import _speed_function, build_uniform, cable_map
    from fem_tether.exudyn_models.engine import solve_dynamic

    fluid = Fluid(0.5, 8.0, 0.4, 0.7)
    case = Case(name="p", tether=Tether(L, RHO, EA), tension=UniformTension(T), fluid=fluid)
    speed = exudyn_models.flow_speed(fluid)
    probe = exu.SystemContainer().AddSystem()
    symbolic = _speed_function(probe, speed, 1.0 + 1e-3)
    times = np.linspace(0.0, 240.0, 2001)
    values = np.array([symbolic.Evaluate(probe, t, 0, 0.0) for t in times])
    assert np.array_equal(values, np.array([(1.0 + 1e-3) * speed(t) for t in times]))
    assert np.ptp(values) > 6.0  # it pulsates: 8 (1 +- 0.4) m/s

    histories = []
    for flow in (speed, lambda t: speed(t)):  # the second is a plain Python callback
        model = build_uniform(
            case, cable_map(case, "galerkin"), 8, 2, flow=flow, initial_midspan=0.001
        )
        sensor = model.mbs.AddSensor(
            SensorNode(
                nodeNumber=model.nodes[4],
                storeInternal=True,
                writeToFile=False,
                outputVariableType=exu.OutputVariableType.Displacement,
            )
        )
        solve_dynamic(
            model.mbs,
            steps=400,
            duration=40.0,
            spectral_radius=1.0,
            amplitude=0.001,
            length=L,
            what="test",
            elements=8,
        )
        histories.append(model.mbs.GetSensorStoredData(sensor))
    assert np.array_equal(histories[0], histories[1])
    assert np.max(np.abs(histories[0][:, 2])) > 5e-4  # the midspan moves
