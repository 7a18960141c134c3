"""One benchmark entry point: accuracy, wall time and memory of every method, one table.

Run:  python -m benchmarks [--quick] [--out DIR] [--repeat N]
      (or python benchmarks/run.py ...)

Writes DIR/bench.json and DIR/bench.md (default benchmarks/results/): a row per
(case, method, mesh) with the DOFs, the error against the exact or independent
reference, the median wall time of the repeats and the peak memory. Cases:

* ``taut-string`` (bundled): the exact string frequencies (contract formula);
* ``rotating-bar``: the issue's bar (100 m, rho 0.5 kg/m, EA 1e6 N, Omega 0.2 rad/s, tip
  mass 50 kg, tip held; the bundled ``rotating-mass-ratio-1p0``), reference the
  independent spectral continuum solver (``fem_tether.continuum``).

Methods: ``fem`` (statics + both planes, Coriolis left out), ``fem_coriolis`` (the full
solve, what ``timing.modal`` reports; its error against the same solve on a 4x finer
mesh, a self-convergence reference), the large-mesh sparse path (``fem-sparse``, order
1 meshes, when it exists), OpenSees (``openseespy``, optional) and Exudyn (optional):
the external codes are each judged against their own converged reference (OpenSees:
Richardson extrapolation of its two finest meshes, h^2; Exudyn taut string: the exact
frequencies of its model; Exudyn rotating frame: its finest mesh).

error = max relative error of the first 5 frequencies of both planes. Times are the
median of the repeats, measured in this process with one BLAS thread (``_setup``);
the machine may be shared, so the load average is recorded. Peak memory: the growth of
the resident set (``ru_maxrss``) of a forked child that runs the method once (includes
C/C++ allocations of OpenSees and Exudyn) and its Python-heap peak (tracemalloc).
``--quick``: the smallest size of each method and one repeat (the smoke test).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import multiprocessing
import os
import platform
import resource
import sys
import time
import tracemalloc
from dataclasses import asdict, dataclass
from pathlib import Path

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

import _setup  # noqa: E402,F401  (repository on sys.path, one BLAS thread: before numpy)
import numpy as np  # noqa: E402
import scipy  # noqa: E402

from fem_tether.analyses.modal import _exact_reference  # noqa: E402
from fem_tether.cases import load_case  # noqa: E402
from fem_tether.continuum import continuum_modes  # noqa: E402
from fem_tether.fem import solve_modal, solve_to_tolerance  # noqa: E402
from fem_tether.resources import cases_dir  # noqa: E402

N_FREQUENCIES = 5
PLANES = ("in_plane", "out_of_plane")


@dataclass(frozen=True)
class Row:
    """One measured configuration.

    Parameters
    ----------
    case, method : str
    mesh : str
        Elements x order (or elements for OpenSees/Exudyn).
    dofs : int
        DOFs of one plane's transverse eigenproblem (FEM), free transverse DOFs of one
        plane (OpenSees, Exudyn).
    error : float [-]
        Max relative error of the first 5 frequencies of both planes.
    reference : str
        What ``error`` is measured against.
    wall_ms : float [ms]
        Median wall time of ``repeats`` runs.
    repeats : int
    peak_rss_mib, peak_heap_mib : float [MiB]
        Resident-set growth and Python-heap peak of one run in a forked child.
    """

    case: str
    method: str
    mesh: str
    dofs: int
    error: float
    reference: str
    wall_ms: float
    repeats: int
    peak_rss_mib: float
    peak_heap_mib: float


def max_relative_error(values: dict, reference: dict) -> float:
    """Max |v/r - 1| over the planes' first ``N_FREQUENCIES`` (zero reference: |v|)."""
    errors = []
    for plane in reference:
        v = np.asarray(values[plane])[:N_FREQUENCIES]
        r = np.asarray(reference[plane])[: v.size]
        errors.append(np.abs(v - r) / np.where(r == 0.0, 1.0, np.abs(r)))
    return float(np.max(np.concatenate(errors)))


def median_ms(function, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return 1e3 * float(np.median(times))


def _rss_bytes() -> int:
    with open("/proc/self/statm") as handle:
        return int(handle.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def _memory_child(function, queue) -> None:
    base = _rss_bytes()
    tracemalloc.start()
    function()
    _, heap = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024  # Linux: KiB
    queue.put((max(peak - base, 0) / 2**20, heap / 2**20))


def peak_memory(function) -> tuple[float, float]:
    """(resident-set growth, Python-heap peak) [MiB] of one call in a forked child."""
    if sys.platform != "linux":
        return math.nan, math.nan
    context = multiprocessing.get_context("fork")
    queue = context.Queue()
    child = context.Process(target=_memory_child, args=(function, queue))
    child.start()
    result = queue.get()
    child.join()
    return result


def measure(
    rows: list,
    case: str,
    method: str,
    mesh: str,
    dofs: int,
    error: float,
    reference: str,
    function,
    repeats: int,
) -> None:
    wall = median_ms(function, repeats)
    rss, heap = peak_memory(function)
    rows.append(
        Row(case, method, mesh, int(dofs), float(error), reference, wall, repeats, rss, heap)
    )
    print(
        f"  {case:14s} {method:14s} {mesh:>10s} dofs {dofs:6d} err {error:9.2e} {wall:9.3f} ms",
        flush=True,
    )


def fem_reference(case) -> tuple[dict, str]:
    """Exact frequencies where a closed form applies, else the continuum solver."""
    out, label = {}, "exact"
    for plane in PLANES:
        exact = _exact_reference(case, N_FREQUENCIES, np.linspace(0.0, case.tether.length, 101))
        omega = None if exact is None else exact.omega
        if omega is None:
            omega = continuum_modes(case.tether, case.tension, plane, N_FREQUENCIES).omega
            label = "continuum (independent)"
        out[plane] = np.asarray(omega)
    return out, label


def _planes(solution) -> dict:
    return {p: getattr(solution, p).omega for p in PLANES}


def fem_rows(rows: list, name: str, case, quick: bool, repeats: int) -> None:
    reference, label = fem_reference(case)
    meshes = (
        [(5, 8)] if quick else [(2, 8), (3, 8), (4, 8), (5, 8), (8, 8), (16, 4), (64, 2), (256, 1)]
    )
    for elements, order in meshes:

        def run(e=elements, p=order):
            return solve_modal(case, elements=e, order=p, n_modes=N_FREQUENCIES, coriolis=False)

        sol = run()
        measure(
            rows,
            name,
            "fem",
            f"{elements}x{order}",
            sol.dofs,
            max_relative_error(_planes(sol), reference),
            label,
            run,
            repeats,
        )
    for tolerance in [1e-8] if quick else [1e-6, 1e-8, 1e-10]:
        # solver.tolerance: the a-priori mesh (``fem tol``: statics + both planes, what
        # the 1e-8 target times) and the checked solve the modal analysis runs
        # (``fem+check``: + Coriolis + the a-posteriori mesh)
        solver = dataclasses.replace(case.solver, modes=N_FREQUENCIES, tolerance=tolerance)
        targeted = dataclasses.replace(case, solver=solver)

        def run(c=targeted):
            return solve_modal(c, coriolis=False)

        def checked(c=targeted):
            return solve_to_tolerance(c)

        sol = run()
        measure(
            rows,
            name,
            f"fem tol {tolerance:.0e}",
            f"{sol.elements}x{sol.order}",
            sol.dofs,
            max_relative_error(_planes(sol), reference),
            label,
            run,
            repeats,
        )
        sol = checked()
        measure(
            rows,
            name,
            f"fem+check tol {tolerance:.0e}",
            f"{sol.elements}x{sol.order}",
            sol.dofs,
            max_relative_error(_planes(sol), reference),
            f"{label}; estimate {max(sol.error_estimate.values()):.1e}",
            checked,
            repeats,
        )
    if case.tension.model == "uniform":
        return
    for elements, order in [(5, 8)] if quick else [(4, 8), (5, 8), (8, 8)]:
        fine = solve_modal(case, elements=4 * elements, order=order, n_modes=N_FREQUENCIES)

        def run(e=elements, p=order):
            return solve_modal(case, elements=e, order=p, n_modes=N_FREQUENCIES)

        sol = run()
        error = max_relative_error(
            {"in_plane": sol.in_plane_coriolis}, {"in_plane": fine.in_plane_coriolis}
        )
        measure(
            rows,
            name,
            "fem_coriolis",
            f"{elements}x{order}",
            sol.dofs,
            error,
            f"self ({4 * elements}x{order})",
            run,
            repeats,
        )


def large_rows(rows: list, string, bar, quick: bool, repeats: int, out: Path) -> None:
    """The sparse path (order 1, exact / continuum references), time and memory vs DOFs."""
    sizes = [2500] if quick else [1000, 4000, 16000, 64000, 100000]
    for name, case in (("taut-string", string), ("rotating-bar", bar)):
        reference, label = fem_reference(case)
        for elements in sizes if name == "taut-string" else (sizes[:-1] or sizes):

            def run(e=elements, c=case):
                return solve_modal(c, elements=e, order=1, n_modes=N_FREQUENCIES, sparse=True)

            sol = run()
            measure(
                rows,
                name,
                "fem-sparse",
                f"{elements}x1",
                sol.dofs,
                max_relative_error(_planes(sol), reference),
                label,
                run,
                1 if elements > 4000 else repeats,
            )
    if not quick:
        plot_large(rows, out / "large.png")


def plot_large(rows: list, path: Path) -> None:
    """Wall time and peak memory of the sparse path vs DOFs (log-log), Figure API."""
    from matplotlib.figure import Figure

    figure = Figure(figsize=(9.0, 3.6), layout="constrained")
    time_axes, memory_axes = figure.subplots(1, 2)
    for case, marker in (("taut-string", "o"), ("rotating-bar", "s")):
        chosen = [r for r in rows if r.method == "fem-sparse" and r.case == case]
        dofs = np.array([r.dofs for r in chosen], dtype=float)
        label = case + (" (+ Coriolis)" if case == "rotating-bar" else "")
        time_axes.loglog(dofs, [r.wall_ms / 1e3 for r in chosen], marker=marker, label=label)
        memory_axes.loglog(dofs, [r.peak_rss_mib for r in chosen], marker=marker, label=label)
    for axes in (time_axes, memory_axes):
        line = np.array([1e3, 1e5])
        axes.set_xlabel("transverse DOFs per plane [-]")
        axes.grid(True, which="both", alpha=0.3)
        axes.loglog(line, line / line[0] * axes.get_ylim()[0] * 2, "k:", label="linear")
        axes.legend()
    time_axes.set_ylabel("wall time, full modal solve [s]")
    memory_axes.set_ylabel("peak resident-set growth [MiB]")
    figure.suptitle("sparse path (fem_tether.fem.large), order 1, 5 modes per plane")
    figure.savefig(path, dpi=110)


def opensees_rows(rows: list, case, quick: bool, repeats: int) -> str | None:
    from opensees_bar import load_opensees, rotating_bar_omega

    ops = load_opensees()
    if ops is None:
        return "OpenSees: openseespy not installed (pip install openseespy)"
    t, m = case.tether, case.tension
    params = dict(
        length=t.length,
        mass_per_length=t.mass_per_length,
        axial_stiffness=t.axial_stiffness,
        spin_rate=m.spin_rate,
        end_mass=m.end_mass,
        n_modes=N_FREQUENCIES,
    )
    sizes = [32, 64] if quick else [256, 1024, 4096, 16384, 32768]

    def solve(n):
        return {p: rotating_bar_omega(ops, n, p, **params) for p in PLANES}

    results = {n: solve(n) for n in sizes}
    fine, coarse = results[sizes[-1]], results[sizes[-2]]
    ratio = sizes[-1] / sizes[-2]
    reference = {p: fine[p] + (fine[p] - coarse[p]) / (ratio**2 - 1.0) for p in PLANES}
    label = f"self (Richardson h^2, {sizes[-2]}/{sizes[-1]})"
    for n in sizes:
        measure(
            rows,
            "rotating-bar",
            "opensees",
            str(n),
            n - 1,
            max_relative_error(results[n], reference),
            label,
            lambda n=n: solve(n),
            1 if n > 4096 else repeats,
        )
    return None


def exudyn_rows(rows: list, string, bar, quick: bool, repeats: int) -> str | None:
    try:
        import exudyn  # noqa: F401
    except ImportError:
        return "Exudyn: not installed (pip install exudyn)"
    from fem_tether.exudyn_models import linearized_modes, rotating_frame_modes

    exact, _ = fem_reference(string)
    for n in [8] if quick else [8, 16, 32, 64]:

        def run(n=n):
            return {
                p: linearized_modes(string, p, elements=n, n_modes=N_FREQUENCIES).omega
                for p in PLANES
            }

        measure(
            rows,
            "taut-string",
            "exudyn",
            str(n),
            2 * (n - 1) + 2,
            max_relative_error(run(), exact),
            "exact (its model's)",
            run,
            repeats,
        )
    sizes = [8, 16] if quick else [16, 32, 64, 128]

    def bar_run(n):
        m = rotating_frame_modes(bar, elements=n, n_modes=N_FREQUENCIES)
        return {"in_plane": m.in_plane, "out_of_plane": m.out_of_plane}

    results = {n: bar_run(n) for n in sizes}
    for n in sizes[:-1]:
        measure(
            rows,
            "rotating-bar",
            "exudyn",
            str(n),
            2 * n,
            max_relative_error(results[n], results[sizes[-1]]),
            f"self ({sizes[-1]} elements)",
            lambda n=n: bar_run(n),
            repeats,
        )
    return None


def ratio_notes(rows: list, target: float = 1e-8) -> list[str]:
    """Side-by-side ratio at ``target``: the fastest row of each external method on the
    rotating bar that reaches it, against ``fem tol`` and ``fem+check tol`` at it."""
    bar = [r for r in rows if r.case == "rotating-bar"]
    ours = {
        r.method: r
        for r in bar
        if r.method in (f"fem tol {target:.0e}", f"fem+check tol {target:.0e}")
    }
    notes = []
    for peer in ("opensees", "exudyn"):
        reached = [r for r in bar if r.method == peer and r.error <= target]
        if not reached:
            if any(r.method == peer for r in bar):
                best = min((r for r in bar if r.method == peer), key=lambda r: r.error)
                notes.append(
                    f"{peer} does not reach {target:.0e} on the rotating bar "
                    f"(best {best.error:.1e} at {best.mesh}, {best.wall_ms:.1f} ms)"
                )
            continue
        fastest = min(reached, key=lambda r: r.wall_ms)
        for method, row in ours.items():
            notes.append(
                f"rotating bar at {target:.0e}: {peer} {fastest.mesh} "
                f"{fastest.wall_ms:.1f} ms (error {fastest.error:.1e}) / {method} "
                f"{row.mesh} {row.wall_ms:.3f} ms (error {row.error:.1e}) = "
                f"{fastest.wall_ms / row.wall_ms:.0f}x"
            )
    return notes


def markdown(rows: list, header: dict, notes: list) -> str:
    lines = [
        "# fem-tether benchmark (`python -m benchmarks`)",
        "",
        f"- machine: {header['machine']}, {header['cpus']} cores, load average "
        f"{header['load_start']:.2f} at start, {header['load_end']:.2f} at end "
        "(shared machine: times are medians, other jobs ran alongside)",
        f"- python {header['python']}, numpy {header['numpy']}, scipy "
        f"{header['scipy']}, one BLAS thread",
        "- error: max relative error of the first 5 frequencies of both planes "
        "against `reference`; memory: resident-set growth / Python-heap peak of one "
        "run",
        "",
    ]
    lines.append(
        "| case | method | mesh | DOFs | error | reference | wall [ms] | "
        "repeats | peak RSS [MiB] | heap [MiB] |"
    )
    lines.append("|---|---|---|---:|---:|---|---:|---:|---:|---:|")
    for r in rows:
        lines.append(
            f"| {r.case} | {r.method} | {r.mesh} | {r.dofs} | {r.error:.2e} | "
            f"{r.reference} | {r.wall_ms:.3f} | {r.repeats} | "
            f"{r.peak_rss_mib:.1f} | {r.peak_heap_mib:.2f} |"
        )
    if notes:
        lines += [""] + [f"- {n}" for n in notes]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m benchmarks", description=__doc__.splitlines()[0]
    )
    parser.add_argument(
        "--quick", action="store_true", help="smallest size of each method, one repeat (smoke test)"
    )
    parser.add_argument(
        "--out", type=Path, default=HERE / "results", help="folder for bench.json and bench.md"
    )
    parser.add_argument(
        "--repeat", type=int, default=None, help="repeats per row (default 7, --quick 1)"
    )
    parser.add_argument(
        "--skip",
        action="append",
        default=[],
        choices=["opensees", "exudyn", "large"],
        help="leave a method out (repeatable)",
    )
    args = parser.parse_args(argv)
    repeats = args.repeat or (1 if args.quick else 7)
    header = {
        "machine": f"{platform.machine()} {platform.processor() or ''}".strip(),
        "cpus": os.cpu_count(),
        "load_start": os.getloadavg()[0],
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "quick": args.quick,
        "repeats": repeats,
        "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
    }
    string = load_case(cases_dir() / "taut-string.toml")
    bar = load_case(cases_dir() / "rotating-mass-ratio-1p0.toml")
    rows: list[Row] = []
    notes: list[str] = []
    fem_rows(rows, "taut-string", string, args.quick, repeats)
    fem_rows(rows, "rotating-bar", bar, args.quick, repeats)
    if "large" not in args.skip:
        large_rows(rows, string, bar, args.quick, repeats, args.out)
    if "opensees" not in args.skip:
        note = opensees_rows(rows, bar, args.quick, repeats)
        notes += [note] if note else []
    if "exudyn" not in args.skip:
        note = exudyn_rows(rows, string, bar, args.quick, repeats)
        notes += [note] if note else []
    notes += ratio_notes(rows)
    header["load_end"] = os.getloadavg()[0]
    args.out.mkdir(parents=True, exist_ok=True)
    record = {"header": header, "rows": [asdict(r) for r in rows], "notes": notes}
    (args.out / "bench.json").write_text(json.dumps(record, indent=1) + "\n", encoding="utf-8")
    (args.out / "bench.md").write_text(markdown(rows, header, notes), encoding="utf-8")
    print(f"wrote {args.out / 'bench.json'} and bench.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
