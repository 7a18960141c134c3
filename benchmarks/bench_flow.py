"""Flow model benchmarks: Galerkin transients (adaptive vs the paper's fixed-step RK4) and
the Floquet stability chart.

Prints, and records with ``--record`` into ``benchmarks/results/flow.txt``:

1. transient, N = 4 modes per plane, 200 cycles (2 pi / omega_1 of eq. (30)) of the
   reconstructed Fig. 6 case (pulsating, unstable then saturated by the stretching term):
   simulated seconds per wall second and the accuracy reached (max |v(l/2)| error over
   max |v(l/2)|, against DOP853 at rtol 1e-13), for DOP853 / RK45 / Radau at the case
   tolerances and classical RK4 at 6000 (the paper's), 1000 and 300 steps per cycle;
2. the 64-mode Galerkin reference of the unstable pulsating case
   (``exudyn-pulsating-unstable``, DOP853 rtol 1e-10, 240 s): before (the right-hand side
   assembled as a (4N, 4N) matrix per call, ``solve_ivp`` with dense output on every
   step: the code before issue 14) and after (``simulate_case``), CPU seconds, median of
   repeats, in the same run, and the largest difference of the two midspan histories;
3. the 40 x 40 Floquet chart, N = 4: before (one batched RK4 per lambda column, the
   columns one after the other) and after (``floquet_chart``: the whole grid as one
   batched integration), the largest multiplier difference and the verdicts, and its
   accuracy at 6 grid points against adaptive DOP853 monodromies.

Run: ``python benchmarks/bench_flow.py [--record] [--quick]`` (quick: 20 cycles, a
tenth of the 64-mode reference's 240 s).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import platform
import sys
import time
from pathlib import Path

import _setup  # noqa: F401  (repository on sys.path, one BLAS thread: before numpy)
import numpy as np
from scipy.integrate import solve_ivp

from fem_tether.cases import load_case
from fem_tether.galerkin import FlowParameters, GalerkinModel, initial_state, simulate_case
from fem_tether.resources import cases_dir
from fem_tether.stability import (
    floquet_multipliers,
    monodromy_batch,
    rk4_steps,
    stability_chart,
)

REPEATS = 3


def _load() -> str:
    return f"load {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores"


def _cpu(fun, repeats=REPEATS):
    """(median CPU seconds, median wall seconds, last result) of ``repeats`` calls."""
    cpu, wall, out = [], [], None
    for _ in range(repeats):
        c0, w0 = time.process_time(), time.perf_counter()
        out = fun()
        cpu.append(time.process_time() - c0)
        wall.append(time.perf_counter() - w0)
    return float(np.median(cpu)), float(np.median(wall)), out


def _assembled_rhs(model: GalerkinModel):
    """The right-hand side before issue 14: (A_0 + c A_c + c^2 A_cc + c_dot A_cdot) y with
    the (4N, 4N) matrices summed on every call, then the stretching term (baseline)."""
    a0, ac, acc, acd, beta, weights = model._two_plane_parts
    p, n = model.params, model.modes

    def rhs(t, y):
        phase = p.pulsation_frequency * t
        c = p.velocity * (1.0 + p.pulsation_amplitude * math.cos(phase))
        cdot = -p.velocity * p.pulsation_amplitude * p.pulsation_frequency * math.sin(phase)
        out = (a0 + c * ac + (c * c) * acc + cdot * acd) @ y
        q = y[: 2 * n]
        out[2 * n :] -= (beta * (weights @ (q * q))) * q
        return out

    return rhs


def reference_rows(duration_fraction: int):
    """The 64-mode reference before/after (see the module docstring)."""
    case = load_case(cases_dir() / "exudyn-pulsating-unstable.toml")
    tr = case.transient
    span = dataclasses.replace(
        tr,
        duration=tr.duration / duration_fraction,
        samples=(tr.samples - 1) // duration_fraction + 1,
    )
    case = dataclasses.replace(case, transient=span)
    model = GalerkinModel.from_case(case)
    t = np.linspace(0.0, span.duration, span.samples)
    y0 = initial_state(model, span.initial_midspan, span.initial_midspan_out)

    def before():
        return solve_ivp(
            _assembled_rhs(model),
            (0.0, span.duration),
            y0,
            method="DOP853",
            t_eval=t,
            rtol=span.rtol,
            atol=span.atol,
            dense_output=True,
        )

    load = _load()
    cpu_b, wall_b, old = _cpu(before)
    cpu_a, wall_a, new = _cpu(lambda: simulate_case(case))
    old_mid = model.midspan(old.y[: model.modes])
    scale = float(np.max(np.abs(old_mid)))
    diff = float(np.max(np.abs(new.midspan - old_mid))) / scale
    steps_b = len(old.sol.ts) - 1
    return {
        "case": case.name,
        "modes": model.modes,
        "duration": span.duration,
        "load": load,
        "rows": [
            ("before: assembled rhs, solve_ivp", cpu_b, wall_b, int(old.nfev), steps_b),
            ("after: simulate_case", cpu_a, wall_a, new.rhs_evaluations, new.steps),
        ],
        "ratio": cpu_b / cpu_a,
        "diff": diff,
        "rtol": span.rtol,
    }


def transient_rows(case, cycles: int):
    params = FlowParameters.from_case(case)
    duration = cycles * 2.0 * math.pi / params.omega1_eq30
    base = dataclasses.replace(case.transient, duration=duration, samples=4001)
    ref_case = dataclasses.replace(
        case, transient=dataclasses.replace(base, rtol=1e-13, atol=1e-16)
    )
    t0 = time.perf_counter()
    ref = simulate_case(ref_case)
    t_ref = time.perf_counter() - t0
    scale = np.max(np.abs(ref.midspan))
    rows = [("DOP853 rtol 1e-13 (reference)", t_ref, duration / t_ref, ref.rhs_evaluations, 0.0)]
    runs = [("DOP853", {}), ("RK45", {}), ("Radau", {})]
    runs += [("rk4", {"steps_per_cycle": n}) for n in (6000, 1000, 300)]
    for method, extra in runs:
        # Radau (implicit, analytic Jacobian) is slow at rtol 1e-10: only the first tenth
        part = 10 if method == "Radau" else 1
        span = dataclasses.replace(
            base,
            method=method,
            duration=duration / part,
            samples=(base.samples - 1) // part + 1,
            **extra,
        )
        c = dataclasses.replace(case, transient=span)
        t0 = time.perf_counter()
        tr = simulate_case(c)
        wall = time.perf_counter() - t0
        err = np.max(np.abs(tr.midspan - ref.midspan[: tr.t.size])) / scale
        label = method if method != "rk4" else f"rk4 {extra['steps_per_cycle']} steps/cycle"
        if method != "rk4":
            label += f" rtol {base.rtol:g}"
        if part > 1:
            label += f" ({cycles // part} cycles)"
        rows.append((label, wall, span.duration / wall, tr.rhs_evaluations, err))
    return duration, scale, rows


def _chart_by_columns(model, ratios, mus, omega1):
    """The chart before issue 14: one batched RK4 over mu per lambda column, the columns
    one after the other (baseline)."""
    out = np.empty((mus.size, ratios.size))
    for j, ratio in enumerate(ratios):
        lam = ratio * omega1
        phi = monodromy_batch(model, mus, lam, rk4_steps(model, float(np.max(mus)), lam))
        out[:, j] = np.max(np.abs(np.linalg.eigvals(phi)), axis=1)
    return out


def chart_rows(case):
    model = GalerkinModel.from_case(case, modes=4)
    load = _load()
    cpu_a, wall_a, chart = _cpu(lambda: stability_chart(model, progress=False))
    mus = chart.amplitude  # all below divergence here (c_0 (1 + 0.8) < c_div)
    assert np.all(np.isfinite(chart.max_multiplier))
    cpu_b, wall_b, before = _cpu(
        lambda: _chart_by_columns(model, chart.frequency_ratio, mus, chart.omega1)
    )
    same = float(np.max(np.abs(before - chart.max_multiplier)))
    verdicts = bool(np.array_equal(before >= 1.0, chart.unstable))
    errs = []
    for i, j in [(0, 0), (10, 5), (20, 19), (39, 39), (16, 23), (30, 34)]:
        lam = chart.frequency_ratio[j] * chart.omega1
        ref = floquet_multipliers(
            model, pulsation_amplitude=chart.amplitude[i], pulsation_frequency=lam, method="DOP853"
        )
        errs.append(abs(chart.max_multiplier[i, j] - ref.max_abs))
    timings = [("before: by columns", cpu_b, wall_b), ("after: one batch", cpu_a, wall_a)]
    return timings, same, verdicts, max(errs), chart, load


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--record", action="store_true", help="write benchmarks/results/flow.txt")
    ap.add_argument("--quick", action="store_true", help="20 cycles instead of 200")
    args = ap.parse_args(argv)
    case = load_case(cases_dir() / "flow-fig6-growing.toml")
    cycles = 20 if args.quick else 200
    lines = [
        f"# bench_flow.py  ({platform.processor() or platform.machine()}, "
        f"python {platform.python_version()}, numpy {np.__version__})",
        f"# case {case.name}: N = {case.transient.modes} modes per plane (2 planes, "
        f"{4 * case.transient.modes} states)",
        "",
    ]
    duration, scale, rows = transient_rows(case, cycles)
    lines.append(
        f"## transient: {cycles} cycles of 2 pi/omega_1 = {duration:.1f} s simulated, "
        f"max |v(l/2)| = {scale:.4g} m"
    )
    lines.append(
        f"{'method':<34} {'wall [s]':>9} {'sim s / wall s':>15} {'RHS evals':>10} "
        f"{'max err / max|v|':>17}"
    )
    for label, wall, speed, nfev, err in rows:
        lines.append(f"{label:<34} {wall:9.3f} {speed:15.1f} {nfev:10d} {err:17.2e}")
    lines.append("")
    print("\n".join(lines), flush=True)
    ref = reference_rows(10 if args.quick else 1)
    ref_lines = [
        f"## 64-mode Galerkin reference: {ref['case']}, N = {ref['modes']}, DOP853 rtol "
        f"{ref['rtol']:g}, {ref['duration']:g} s simulated ({ref['load']}; CPU s, median "
        f"of {REPEATS})",
        f"{'run':<34} {'CPU [s]':>9} {'wall [s]':>9} {'RHS evals':>10} {'steps':>7}",
    ]
    for label, cpu, wall, nfev, steps in ref["rows"]:
        ref_lines.append(f"{label:<34} {cpu:9.2f} {wall:9.2f} {nfev:10d} {steps:7d}")
    ref_lines += [
        f"speed-up (CPU): {ref['ratio']:.1f}x",
        f"after vs before: max |v(l/2) difference| / max |v(l/2)| = {ref['diff']:.1e}",
        "",
    ]
    print("\n".join(ref_lines), flush=True)
    timings, same, verdicts, err, chart, load = chart_rows(case)
    more = [
        f"## Floquet chart 40 x 40 (lambda/omega_1 in [0.5, 4.5], mu in [0, 0.8]), N = 4, "
        f"c_0 = {chart.velocity:g} m/s ({load}; median of {REPEATS})"
    ]
    for label, cpu, wall in timings:
        more.append(
            f"{label:<22} CPU {cpu:.2f} s, wall {wall:.2f} s ({1600 / cpu:.0f} points/CPU s)"
        )
    more += [
        f"before vs after: max |multiplier difference| = {same:.1e}, verdicts identical: "
        f"{verdicts}",
        f"batched RK4 vs DOP853 (rtol 1e-11) at 6 grid points: max |error| = {err:.1e}",
        f"unstable fraction of the chart: {np.mean(chart.unstable):.3f}",
    ]
    print("\n".join(more))
    if args.record:
        path = Path(__file__).resolve().parent / "results" / "flow.txt"
        path.parent.mkdir(exist_ok=True)
        path.write_text("\n".join(lines + ref_lines + more) + "\n", encoding="utf-8")
        print(f"recorded in {path}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
