"""Benchmark of the cable FEM modal solve: accuracy per DOF and per millisecond.

For each bundled modal case and each element order p: the smallest number of elements
(and the DOFs of one plane's transverse eigenproblem) for which the first 5 frequencies
of both planes are within 1e-6, 1e-8 and 1e-10 (relative) of the reference (the exact
closed form where one applies, else the independent spectral continuum solver), with
the FEM solve time at that mesh (``coriolis=False``: statics and the per-plane eigenproblems
the targets refer to; the gravity-gradient orbit rate is always included). Then, at the
default settings: the full solve time (Coriolis included, what ``timing.modal`` reports),
the error and the peak memory (tracemalloc).

Run:  python benchmarks/bench_modal.py [--quick]    (writes benchmarks/results/modal.txt)
BLAS runs single-threaded (set below before numpy is imported): on the 2-core machine
threads only add contention for matrices of this size.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
import tracemalloc
from pathlib import Path

import _setup  # noqa: F401  (repository on sys.path, one BLAS thread)
import numpy as np
import scipy

from fem_tether.analyses.modal import _exact_reference
from fem_tether.cases import load_case
from fem_tether.continuum import continuum_modes
from fem_tether.errors import SolveError
from fem_tether.fem import solve_modal
from fem_tether.fem.solve import MAX_DENSE_NODES
from fem_tether.resources import bundled_case_paths

N_FREQUENCIES = 5
TOLERANCES = (1e-6, 1e-8, 1e-10)
ORDERS = (1, 2, 4, 6, 8, 10)
PLANES = ("in_plane", "out_of_plane")
#: Largest mesh tried for orders 1 and 2 (the dense solve of a few thousand DOFs takes
#: seconds); beyond it the needed elements are extrapolated from the measured rate.
LOW_ORDER_NODES = 257


def reference(case) -> np.ndarray:
    values = []
    for plane in PLANES:
        exact = _exact_reference(case, N_FREQUENCIES, np.linspace(0.0, case.tether.length, 101))
        omega = None if exact is None else exact.omega
        if omega is None:
            omega = continuum_modes(case.tether, case.tension, plane, N_FREQUENCIES).omega
        values.append(omega)
    return np.concatenate(values)


def error_of(solution, ref) -> float:
    """Max relative error of the first (up to) 5 frequencies of both planes."""
    errors = []
    for i, plane in enumerate(PLANES):
        value = getattr(solution, plane).omega[:N_FREQUENCIES]
        r = ref[i * N_FREQUENCIES : (i + 1) * N_FREQUENCIES][: value.size]
        errors.append(np.abs(value - r) / np.where(r == 0.0, 1.0, np.abs(r)))
    return float(np.max(np.concatenate(errors)))


def best_time(function, repeat: int = 5) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def smallest_meshes(case, order: int, ref: np.ndarray, max_nodes: int) -> dict:
    """Smallest element count per tolerance (doubling, then bisection)."""
    cache: dict[int, float] = {}

    def err(elements: int) -> float:
        if elements not in cache:
            try:
                sol = solve_modal(
                    case, elements=elements, order=order, n_modes=N_FREQUENCIES, coriolis=False
                )
                cache[elements] = error_of(sol, ref)
            except SolveError:
                cache[elements] = np.inf
        return cache[elements]

    cap = (max_nodes - 1) // order
    first = max(1, int(np.ceil((N_FREQUENCIES + 2) / order)))
    found = {}
    for tol in TOLERANCES:
        low, high = first, first
        while err(high) > tol and high < cap:
            low, high = high, min(2 * high, cap)
        if err(high) > tol:
            found[tol] = None
            continue
        while high - low > 1:
            mid = (low + high) // 2
            if err(mid) <= tol:
                high = mid
            else:
                low = mid
        if err(low) <= tol:
            high = low
        found[tol] = high
    return found, cache


def extrapolate(cache: dict, tol: float, length: float) -> str:
    """Elements needed for ``tol`` from the measured rate on the largest meshes tried."""
    points = sorted((n, e) for n, e in cache.items() if np.isfinite(e) and e > 1e-12)
    if len(points) < 2:
        return "?"
    (n1, e1), (n2, e2) = points[-2], points[-1]
    rate = np.log(e1 / e2) / np.log(n2 / n1)
    if rate <= 0:
        return "?"
    return f"{n2 * (e2 / tol) ** (1.0 / rate):.0f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--quick", action="store_true", help="orders 4, 6, 8 only and p = 1 capped at 257 nodes"
    )
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results" / "modal.txt")
    args = parser.parse_args()
    orders = (4, 6, 8) if args.quick else ORDERS
    lines = [
        "fem-tether modal benchmark (benchmarks/bench_modal.py)",
        f"machine: {platform.machine()} {platform.processor() or ''} cores={os.cpu_count()} "
        f"load average at start {os.getloadavg()[0]:.2f}; python {platform.python_version()}, "
        f"numpy {np.__version__}, scipy {scipy.__version__}, OPENBLAS_NUM_THREADS="
        f"{os.environ['OPENBLAS_NUM_THREADS']}",
        f"error = max relative error of the first {N_FREQUENCIES} frequencies of both planes;"
        f" dofs = DOFs of one plane's transverse eigenproblem; times are best of 5 [ms]",
        "",
    ]
    header = f"{'case':30s} {'p':>3s} " + " ".join(
        f"{'elem':>5s} {'dofs':>5s} {'ms':>7s}" for _ in TOLERANCES
    )
    sub = " " * 35 + " ".join(f"{'tol ' + format(t, '.0e'):>19s}" for t in TOLERANCES)
    defaults = []
    for path in bundled_case_paths():
        case = load_case(path)
        if "modal" not in case.analyses:
            continue
        ref = reference(case)
        print(f"{case.name} ...", flush=True)
        rows = []
        for order in orders:
            max_nodes = (257 if args.quick else LOW_ORDER_NODES) if order <= 2 else MAX_DENSE_NODES
            found, cache = smallest_meshes(case, order, ref, max_nodes)
            cells = []
            for tol in TOLERANCES:
                elements = found[tol]
                if elements is None:
                    estimate = extrapolate(cache, tol, case.tether.length)
                    cells.append(f"{'~' + estimate:>13s} {'n/r':>7s}")
                    continue
                sol = solve_modal(
                    case, elements=elements, order=order, n_modes=N_FREQUENCIES, coriolis=False
                )
                ms = 1e3 * best_time(
                    lambda c=case, e=elements, o=order: solve_modal(
                        c, elements=e, order=o, n_modes=N_FREQUENCIES, coriolis=False
                    )
                )
                cells.append(f"{elements:5d} {sol.dofs:5d} {ms:7.2f}")
            rows.append(f"{case.name:30s} {order:3d} " + " ".join(cells))
        lines += [header, sub] + rows + [""]
        # default settings, as the modal analysis runs them
        solution = solve_modal(case)
        full_ms = 1e3 * best_time(lambda c=case: solve_modal(c))
        fem_ms = 1e3 * best_time(lambda c=case: solve_modal(c, coriolis=False))
        tracemalloc.start()
        solve_modal(case)
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        err = error_of(solution, ref)
        defaults.append(
            f"{case.name:30s} {solution.elements:4d} {solution.order:3d} "
            f"{solution.dofs:5d} {err:10.2e} {fem_ms:8.2f} {full_ms:8.2f} "
            f"{peak / 2**20:8.2f}"
        )
    lines += [
        "default settings (solver.modes = case value; error on the first 5):",
        f"{'case':30s} {'elem':>4s} {'p':>3s} {'dofs':>5s} {'error':>10s} "
        f"{'fem ms':>8s} {'full ms':>8s} {'peak MiB':>8s}",
    ] + defaults
    lines.append(
        f"'n/r': not reached with the meshes tried (orders 1-2: up to "
        f"{LOW_ORDER_NODES} nodes); '~N' is the element count extrapolated from "
        "the rate measured on the two largest meshes. 'fem ms': coriolis=False "
        "(statics, both planes' eigenproblems and, for the gravity gradient, the "
        "equilibrium orbit rate); 'full ms': + the Coriolis problem (what "
        "timing.modal reports)."
    )
    text = "\n".join(lines) + "\n"
    print(text)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text)


if __name__ == "__main__":
    main()
