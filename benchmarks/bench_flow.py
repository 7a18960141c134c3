"""Flow model benchmarks: Galerkin transients (adaptive vs the paper's fixed-step RK4) and
the Floquet stability chart.

Prints, and records with ``--record`` into ``benchmarks/results/flow.txt``:

1. transient, N = 4 modes per plane, 200 cycles (2 pi / omega_1 of eq. (30)) of the
   reconstructed Fig. 6 case (pulsating, unstable then saturated by the stretching term):
   simulated seconds per wall second and the accuracy reached (max |v(l/2)| error over
   max |v(l/2)|, against DOP853 at rtol 1e-13), for DOP853 / RK45 / Radau at the case
   tolerances and classical RK4 at 6000 (the paper's), 1000 and 300 steps per cycle;
2. the 40 x 40 Floquet chart, N = 4, on 1 and 2 processes, and its accuracy at 6 grid
   points against adaptive DOP853 monodromies.

Run: ``python benchmarks/bench_flow.py [--record] [--quick]`` (quick: 20 cycles).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import platform
import sys
import time
from pathlib import Path

import _setup  # noqa: F401  (repository on sys.path, one BLAS thread: before numpy)
import numpy as np

from fem_tether.cases import load_case
from fem_tether.galerkin import FlowParameters, GalerkinModel, simulate_case
from fem_tether.resources import cases_dir
from fem_tether.stability import floquet_multipliers, stability_chart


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


def chart_rows(case):
    model = GalerkinModel.from_case(case, modes=4)
    out = []
    charts = {}
    for workers in (1, 2):
        t0 = time.perf_counter()
        charts[workers] = stability_chart(model, workers=workers, progress=False)
        out.append((workers, time.perf_counter() - t0))
    chart = charts[2]
    same = float(np.max(np.abs(charts[1].max_multiplier - charts[2].max_multiplier)))
    errs = []
    for i, j in [(0, 0), (10, 5), (20, 19), (39, 39), (16, 23), (30, 34)]:
        lam = chart.frequency_ratio[j] * chart.omega1
        ref = floquet_multipliers(
            model, pulsation_amplitude=chart.amplitude[i], pulsation_frequency=lam, method="DOP853"
        )
        errs.append(abs(chart.max_multiplier[i, j] - ref.max_abs))
    return out, same, max(errs), chart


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
    timings, same, err, chart = chart_rows(case)
    more = [
        f"## Floquet chart 40 x 40 (lambda/omega_1 in [0.5, 4.5], mu in [0, 0.8]), N = 4, "
        f"c_0 = {chart.velocity:g} m/s"
    ]
    for workers, wall in timings:
        more.append(f"workers = {workers}: {wall:.2f} s  ({1600 / wall:.0f} points/s)")
    more.append(f"1 vs 2 workers: max |difference| = {same:.1e}")
    more.append(f"batched RK4 vs DOP853 (rtol 1e-11) at 6 grid points: max |error| = {err:.1e}")
    more.append(f"unstable fraction of the chart: {np.mean(chart.unstable):.3f}")
    print("\n".join(more))
    if args.record:
        path = Path(__file__).resolve().parent / "results" / "flow.txt"
        path.parent.mkdir(exist_ok=True)
        path.write_text("\n".join(lines + more) + "\n", encoding="utf-8")
        print(f"recorded in {path}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
