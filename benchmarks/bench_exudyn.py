"""Exudyn cross-checks: wall time and accuracy next to the FEM and the Galerkin model.

Prints, and records with ``--record`` into ``benchmarks/results/exudyn.txt``:

1. eigenvalues: Exudyn linearised ANCF cable vs exact (taut string, end-mass string,
   gyroscopic fluid line) for N elements, with the FEM's wall time and error;
2. transients: Exudyn vs the Galerkin model, element count and step size (steady flow,
   pulsating stable and unstable), normalised RMS difference, fitted frequency or
   growth rate, and the Galerkin model's own truncation (modes);
3. rotating tether in the inertial frame: fitted frequencies (5 sines, 3 reported) vs
   the FEM (``fem`` out of plane, ``fem_coriolis`` in plane) for two step sizes;
4. rotating-frame and orbit-frame eigenvalues vs the FEM.

Run: ``python benchmarks/bench_exudyn.py [--record] [--quick]``.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import _setup  # noqa: F401  (repository on sys.path, one BLAS thread: before numpy)
import numpy as np

from fem_tether import exact, galerkin
from fem_tether.exudyn_models import linearized_modes, simulate_rotating, simulate_uniform
from fem_tether.model import Case, Fluid, RotatingTension, Solver, Tether, Transient, UniformTension
from fem_tether.signals import (
    fit_damped_sine,
    fit_frequencies,
    generalized_alpha_correction,
    normalised_rms_difference,
    windowed_growth_rate,
)

L, RHO, EA, T = 100.0, 0.5, 1.0e6, 100.0


def _e(values) -> str:
    return "[" + ", ".join(f"{v:+.2e}" for v in np.asarray(values)) + "]"


def _timed(fun, *args, **kw):
    start = time.perf_counter()
    out = fun(*args, **kw)
    return out, time.perf_counter() - start


def eigen_study(lines: list[str]) -> None:
    lines.append("## 1. Eigenvalues (6 modes), max relative error vs exact; wall time")
    cases = {
        "taut string (fixed)": (
            Case(name="t", tether=Tether(L, RHO, EA), tension=UniformTension(T)),
            exact.taut_string_omega(np.arange(1, 7), L, T, RHO, EA),
        ),
        "end masses 50 kg (free)": (
            Case(name="m", tether=Tether(L, RHO, EA), tension=UniformTension(T, "free", 50.0)),
            exact.end_mass_string_omega(6, L, T, RHO, 50.0, EA),
        ),
        "fluid line c0 = 5 m/s": (
            Case(
                name="f",
                tether=Tether(L, RHO, EA),
                tension=UniformTension(T),
                fluid=Fluid(0.25, 5.0),
            ),
            exact.fluid_string_omega(np.arange(1, 7), L, T, RHO, 0.25, 5.0, axial_stiffness=EA),
        ),
    }
    from fem_tether.fem import solve_modal

    for label, (case, ref) in cases.items():
        flexible = ref > 0
        for n in (8, 16, 32, 48, 64):
            modes, wall = _timed(linearized_modes, case, elements=n, n_modes=6)
            err = np.max(np.abs(modes.omega[flexible] / ref[flexible] - 1))
            lines.append(
                f"exudyn  {label:26s} N={n:3d}  max err {err:.2e}  "
                f"mode-6 err {abs(modes.omega[-1] / ref[-1] - 1):.2e}  "
                f"wall {wall * 1e3:7.1f} ms"
            )
        fem, wall = _timed(solve_modal, case)
        err = np.max(np.abs(fem.in_plane.omega[:6][flexible] / ref[flexible] - 1))
        lines.append(
            f"fem     {label:26s} default mesh  max err {err:.2e}  "
            f"wall {wall * 1e3:7.1f} ms (both planes)"
        )


def transient_study(lines: list[str], quick: bool) -> None:
    lines.append("")
    lines.append(
        "## 2. Transients vs the Galerkin model (midspan); Exudyn on the Galerkin line (no stretch)"
    )
    setups = {
        "steady c0=5, zeta=1%": (Fluid(0.25, 5.0), 0.01, 200.0, 0.01, (8, 16)),
        "pulsating stable": (Fluid(0.5, 8.0, 0.4, 0.3), 0.0, 240.0, 0.001, (32, 48)),
        "pulsating unstable": (Fluid(0.5, 8.0, 0.4, 0.7), 0.0, 240.0, 0.001, (32, 64)),
    }
    for label, (fluid, zeta, duration, a, gal_modes) in setups.items():
        case = Case(
            name="x",
            tether=Tether(L, RHO, EA, damping_ratio=zeta),
            tension=UniformTension(T),
            fluid=fluid,
            transient=Transient(duration=duration, initial_midspan=a, modes=8),
        )
        refs = {}
        for m in gal_modes:
            refs[m], wall = _timed(galerkin.simulate_case, case, modes=m)
            lines.append(f"galerkin {label:22s} modes={m:3d}  wall {wall:6.2f} s")
        ref = refs[gal_modes[-1]]
        lines.append(
            f"galerkin {label:22s} truncation RMS({gal_modes[0]} vs {gal_modes[-1]}) "
            f"{normalised_rms_difference(refs[gal_modes[0]].midspan, ref.midspan):.2e}"
        )
        pulsating = fluid.pulsation_amplitude > 0
        window = 4.0 * math.pi / fluid.pulsation_frequency if pulsating else None
        guess = float(exact.fluid_string_omega(1, L, T, RHO, fluid.mass_per_length, fluid.velocity))
        if pulsating:
            g_ref = windowed_growth_rate(ref.t, ref.midspan, window)
        else:
            f_ref = fit_damped_sine(ref.t, ref.midspan, guess).omega
        grid = (
            [(16, 400), (32, 400), (16, 800)]
            if quick
            else [(16, 200), (16, 400), (16, 800), (32, 400), (64, 400), (64, 1600)]
        )
        period = 2.0 * math.pi / guess
        for n, steps in grid:
            exu = simulate_uniform(case, elements=n, step_size=period / steps)
            rms = normalised_rms_difference(exu.midspan, ref.midspan)
            if pulsating:
                g = windowed_growth_rate(exu.t, exu.midspan, window)
                metric = f"growth {g:.6f} vs {g_ref:.6f} 1/s ({g / g_ref - 1:+.2e})"
            else:
                f = fit_damped_sine(exu.t, exu.midspan, guess).omega
                metric = f"omega {f:.7f} vs {f_ref:.7f} rad/s ({f / f_ref - 1:+.2e})"
            lines.append(
                f"exudyn   {label:22s} N={n:3d} h={exu.step_size:.4f} s "
                f"(P/{period / exu.step_size:4.0f}) RMS {rms:.2e}  "
                f"{metric}  wall {exu.wall_time:6.2f} s"
            )


def frame_eigen_study(lines: list[str]) -> None:
    """Rotating-frame and orbit-frame Exudyn eigenvalues vs the FEM (6 modes)."""
    from fem_tether.cases import load_case
    from fem_tether.exudyn_models import orbit_frame_modes, rotating_frame_modes
    from fem_tether.fem import solve_modal

    lines.append("")
    lines.append("## 4. Frame eigenvalues (6 modes) vs the FEM: max relative difference; wall")
    root = Path(__file__).resolve().parents[1] / "cases"
    cases = [
        (
            "rotating M_E=10 fixed",
            Case(
                name="r", tether=Tether(L, RHO, EA), tension=RotatingTension(math.sqrt(0.1), 10.0)
            ),
        ),
        (
            "rotating free tip M_E=0",
            Case(name="f", tether=Tether(L, RHO, EA), tension=RotatingTension(0.2, 0.0, "free")),
        ),
        ("gravity gradient l/r1=0.01", load_case(root / "gravity-gradient-l10-m0p8.toml")),
    ]
    for label, case in cases:
        fem, fem_wall = _timed(solve_modal, case)
        fun = (
            orbit_frame_modes if case.tension.model == "gravity_gradient" else rotating_frame_modes
        )
        ex, wall = _timed(fun, case)

        def diff(a, b):
            a, b = np.asarray(a), np.asarray(b)[: a.size]
            nz = b > 0
            return float(np.max(np.abs(a[nz] / b[nz] - 1)))

        lines.append(
            f"{label:28s} N={ex.elements:3d}"
            f" in {diff(ex.in_plane, fem.in_plane.omega):.1e}"
            f" out {diff(ex.out_of_plane, fem.out_of_plane.omega):.1e}"
            f" coriolis {diff(ex.in_plane_coriolis, fem.in_plane_coriolis):.1e}"
            f"  exudyn wall {wall * 1e3:.0f} ms, fem {fem_wall * 1e3:.0f} ms"
        )


def rotating_study(lines: list[str], quick: bool) -> None:
    from fem_tether.fem import solve_modal

    lines.append("")
    lines.append(
        "## 3. Rotating tether (L=100 m, rho=0.5, EA=1e6, M_E=10 kg, "
        "Omega=sqrt(0.1), fixed tip), inertial frame, 400 s, 16 elements"
    )
    case = Case(
        name="r",
        tether=Tether(L, RHO, EA),
        tension=RotatingTension(math.sqrt(0.1), 10.0, "fixed"),
        solver=Solver(modes=5),
    )
    fem, wall = _timed(solve_modal, case, coriolis=True)
    lines.append(
        f"fem out-of-plane {np.array2string(fem.out_of_plane.omega[:3], precision=8)}"
        f"  in-plane coriolis "
        f"{np.array2string(np.asarray(fem.in_plane_coriolis[:3]), precision=8)}"
        f"  wall {wall * 1e3:.1f} ms"
    )
    for h in (0.04,) if quick else (0.04, 0.02):
        run = simulate_rotating(case, step_size=h, duration=400.0)
        w_out = generalized_alpha_correction(
            fit_frequencies(run.t, run.out_of_plane, fem.out_of_plane.omega[:5], trend=True)[:3],
            h,
            run.spectral_radius,
        )
        w_in = fit_frequencies(run.t, run.in_plane, fem.in_plane_coriolis[:5], trend=True)[:3]
        lines.append(
            f"exudyn h={h}: out-of-plane (period-corrected) rel. err "
            f"{_e(w_out / fem.out_of_plane.omega[:3] - 1)}"
            f"; in-plane raw rel. err {_e(w_in / fem.in_plane_coriolis[:3] - 1)}"
            f"  wall {run.wall_time:.1f} s"
        )


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--record", action="store_true", help="write benchmarks/results/exudyn.txt")
    parser.add_argument("--quick", action="store_true", help="fewer meshes and steps")
    parser.add_argument("--skip-rotating", action="store_true")
    args = parser.parse_args(argv)
    lines = [
        f"# bench_exudyn ({time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, "
        f"python {sys.version.split()[0]})"
    ]
    eigen_study(lines)
    print("\n".join(lines), flush=True)
    n = len(lines)
    transient_study(lines, args.quick)
    print("\n".join(lines[n:]), flush=True)
    if not args.skip_rotating:
        n = len(lines)
        rotating_study(lines, args.quick)
        print("\n".join(lines[n:]), flush=True)
    n = len(lines)
    frame_eigen_study(lines)
    print("\n".join(lines[n:]), flush=True)
    if args.record:
        out = Path(__file__).parent / "results" / "exudyn.txt"
        out.parent.mkdir(exist_ok=True)
        out.write_text("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
