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
median of the repeats after one untimed warm-up run (whose answer gives the error),
measured in this process with one BLAS thread (``_setup``): at least ``--repeat`` (7)
runs and, for a fast row, more until they total 0.5 s (at most 50: millisecond medians
on a shared machine need many); a row whose warm-up run takes over 1 s is the median
of 3 runs, the warm-up included. The machine may be
shared, so the load average is recorded. Peak memory: the growth of the resident set
(``ru_maxrss``) of a forked child that runs the method once (includes C/C++ allocations
of OpenSees and Exudyn) and its Python-heap peak (tracemalloc). ``split_ms``: the
median phases of a row where the method reports them (fem: statics and the two planes'
eigenproblems; OpenSees: model build through the Python API and ``ops.eigen``).

Budget (``--budget``, seconds, default 60): once one run of a row exceeds it, the
larger meshes of that method are not run but recorded as ``skipped`` rows with the
reason (never left out silently). bench.json and bench.md are rewritten after every
row (atomically), so a cut run leaves a valid JSON with what was measured and
``"complete": false``. The external codes' references (OpenSees's two finest meshes,
Exudyn's finest mesh) are computed once, before their rows.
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
    status : str
        ``"measured"``, or ``"skipped: <why>"`` (then error, times and memory are None).
    split_ms : dict of str to float [ms]
        Median phases (wall) of the repeats where the method reports them, else empty.
    cpu_ms : float [ms]
        Median CPU time of this process over the same runs (None when skipped).
    """

    case: str
    method: str
    mesh: str
    dofs: int
    error: float | None
    reference: str
    wall_ms: float | None
    repeats: int
    peak_rss_mib: float | None
    peak_heap_mib: float | None
    status: str = "measured"
    split_ms: dict = dataclasses.field(default_factory=dict)
    cpu_ms: float | None = None


SLOW_S = 1.0  # a row whose warm-up run takes longer is the median of 3 runs
MAX_RUNS = 50  # a fast row runs until `min_total_s` of runs, at most this many


class Recorder:
    """The rows measured so far, rewritten to bench.json and bench.md after each one.

    Parameters
    ----------
    out : Path
        Folder of bench.json and bench.md.
    header : dict
        Machine, versions, load and date (``load_end`` is refreshed on every write).
    budget_s : float [s]
        A method's larger meshes are skipped once one run of a row exceeds it.
    min_total_s : float [s]
        A fast row repeats (beyond ``repeats``, up to ``MAX_RUNS``) until its runs total
        this much (:func:`timed`).
    """

    def __init__(self, out: Path, header: dict, budget_s: float, min_total_s: float = 0.0):
        self.out, self.header, self.budget_s = out, header, budget_s
        self.min_total_s = min_total_s  # fast rows: repeats until this much run time [s]
        self.rows: list[Row] = []
        self.notes: list[str] = []
        self._over: dict = {}  # (case, method) -> the row that exceeded the budget
        out.mkdir(parents=True, exist_ok=True)

    def over_budget(self, case: str, method: str) -> Row | None:
        return self._over.get((case, method))

    def add(self, row: Row, single_run_s: float | None = None) -> None:
        self.rows.append(row)
        if single_run_s is not None and single_run_s > self.budget_s:
            self._over[(row.case, row.method)] = row
        self.write(complete=False)

    def skip(self, case: str, method: str, mesh: str, dofs: int) -> None:
        slow = self._over[(case, method)]
        self.add(
            Row(
                case,
                method,
                mesh,
                int(dofs),
                None,
                "",
                None,
                0,
                None,
                None,
                f"skipped: {slow.mesh} took {slow.split_ms.get('run', math.nan) / 1e3:.0f} s "
                f"per run > budget {self.budget_s:.0f} s",
            )
        )
        print(f"  {case:14s} {method:14s} {mesh:>10s} skipped (over budget)", flush=True)

    def write(self, complete: bool) -> None:
        self.header["load_end"] = os.getloadavg()[0]
        self.header["load_max"] = max(self.header.get("load_max", 0.0), self.header["load_end"])
        self.header["complete"] = complete
        record = {
            "header": self.header,
            "rows": [asdict(r) for r in self.rows],
            "notes": self.notes,
        }
        _replace(self.out / "bench.json", json.dumps(record, indent=1) + "\n")
        _replace(self.out / "bench.md", markdown(self.rows, self.header, self.notes))


def _replace(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` atomically (a reader never sees half a file)."""
    partial = path.with_name(path.name + ".part")
    partial.write_text(text, encoding="utf-8")
    os.replace(partial, path)


def max_relative_error(values: dict, reference: dict) -> float:
    """Max |v/r - 1| over the planes' first ``N_FREQUENCIES`` (zero reference: |v|)."""
    errors = []
    for plane in reference:
        v = np.asarray(values[plane])[:N_FREQUENCIES]
        r = np.asarray(reference[plane])[: v.size]
        errors.append(np.abs(v - r) / np.where(r == 0.0, 1.0, np.abs(r)))
    return float(np.max(np.concatenate(errors)))


@dataclass(frozen=True)
class Timed:
    """A method's answer and its timing (:func:`timed`).

    Parameters
    ----------
    value : object
        The warm-up run's answer (what the error is computed from).
    first_s : float [s]
        Wall time of the warm-up run.
    wall_ms : float [ms]
        Median wall time of the timed runs.
    cpu_ms : float [ms]
        Median CPU time of this process over the same runs (``time.process_time``: what
        the other jobs on a shared machine do not inflate, one BLAS thread).
    repeats : int
        Number of runs in the median.
    split_ms : dict of str to float [ms]
        Median of each phase ``phases(answer)`` reports [s], plus ``run`` (the warm-up).
    """

    value: object
    first_s: float
    wall_ms: float
    cpu_ms: float
    repeats: int
    split_ms: dict


def timed(function, repeats: int, phases=None, min_total_s: float = 0.0) -> Timed:
    """One warm-up run (its answer is kept), then the median of ``repeats`` runs, more
    (up to ``MAX_RUNS``) while the runs total less than ``min_total_s`` [s]: a
    millisecond row's median on a shared machine needs many; a warm-up over ``SLOW_S``
    seconds counts as one of only 3 runs."""
    start, cpu = time.perf_counter(), time.process_time()
    value = function()
    first, first_cpu = time.perf_counter() - start, time.process_time() - cpu
    slow = first > SLOW_S
    times, cpus, answers = ([first], [first_cpu], [value]) if slow else ([], [], [])
    runs = min(repeats, 3) if slow else repeats
    while len(times) < runs or (not slow and len(times) < MAX_RUNS and sum(times) < min_total_s):
        start, cpu = time.perf_counter(), time.process_time()
        answers.append(function())
        times.append(time.perf_counter() - start)
        cpus.append(time.process_time() - cpu)
    split = {}
    if phases is not None:
        split = {k: 1e3 * float(np.median([phases(a)[k] for a in answers])) for k in phases(value)}
    split["run"] = 1e3 * first
    return Timed(
        value,
        first,
        1e3 * float(np.median(times)),
        1e3 * float(np.median(cpus)),
        len(times),
        split,
    )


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
    recorder: Recorder,
    case: str,
    method: str,
    function,
    repeats: int,
    describe,
    phases=None,
) -> object:
    """Time ``function`` (:func:`timed`), record its row, return its answer.

    ``describe(answer) -> (mesh, dofs, error, reference)``; ``phases(answer) -> dict``
    of phase seconds (optional). The row is skipped (recorded as such) when an earlier
    mesh of the same case and method went over the recorder's budget; then None.
    """
    if recorder.over_budget(case, method) is not None:
        mesh, dofs = describe(None)[:2]
        recorder.skip(case, method, mesh, dofs)
        return None
    run = timed(function, repeats, phases, recorder.min_total_s)
    mesh, dofs, error, reference = describe(run.value)
    rss, heap = peak_memory(function)
    recorder.add(
        Row(
            case,
            method,
            mesh,
            int(dofs),
            float(error),
            reference,
            run.wall_ms,
            run.repeats,
            rss,
            heap,
            split_ms=run.split_ms,
            cpu_ms=run.cpu_ms,
        ),
        single_run_s=run.first_s,
    )
    print(
        f"  {case:14s} {method:14s} {mesh:>10s} dofs {dofs:6d} err {error:9.2e} "
        f"{run.wall_ms:9.3f} ms (CPU {run.cpu_ms:9.3f}) x{run.repeats}",
        flush=True,
    )
    return run.value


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


def _fem_phases(solution) -> dict:
    return {k: v for k, v in solution.timing.items() if k != "total"}


def fem_rows(recorder: Recorder, name: str, case, quick: bool, repeats: int) -> None:
    reference, label = fem_reference(case)
    meshes = (
        [(5, 8)] if quick else [(2, 8), (3, 8), (4, 8), (5, 8), (8, 8), (16, 4), (64, 2), (256, 1)]
    )

    def describe(sol, ref=reference, how=label, mesh=None):
        if sol is None:
            return mesh, 0, None, how
        return f"{sol.elements}x{sol.order}", sol.dofs, max_relative_error(_planes(sol), ref), how

    for elements, order in meshes:

        def run(e=elements, p=order):
            return solve_modal(case, elements=e, order=p, n_modes=N_FREQUENCIES, coriolis=False)

        measure(
            recorder,
            name,
            "fem",
            run,
            repeats,
            lambda sol, m=f"{elements}x{order}": describe(sol, mesh=m),
            _fem_phases,
        )
    for tolerance in [1e-8] if quick else [1e-6, 1e-8, 1e-10]:
        # solver.tolerance: the a-priori mesh (``fem tol``: statics + both planes, what
        # the 1e-8 target times) and the checked solve the modal analysis runs
        # (``fem+check tol``: + Coriolis + the a-posteriori mesh)
        solver = dataclasses.replace(case.solver, modes=N_FREQUENCIES, tolerance=tolerance)
        targeted = dataclasses.replace(case, solver=solver)

        def run(c=targeted):
            return solve_modal(c, coriolis=False)

        def checked(c=targeted):
            return solve_to_tolerance(c)

        def describe_checked(sol):
            mesh, dofs, error, how = describe(sol, mesh="a-priori")
            if sol is not None:
                how = f"{how}; estimate {max(sol.error_estimate.values()):.1e}"
            return mesh, dofs, error, how

        measure(
            recorder,
            name,
            f"fem tol {tolerance:.0e}",
            run,
            repeats,
            lambda sol: describe(sol, mesh="a-priori"),
            _fem_phases,
        )
        measure(
            recorder, name, f"fem+check tol {tolerance:.0e}", checked, repeats, describe_checked
        )
    if case.tension.model == "uniform":
        return
    for elements, order in [(5, 8)] if quick else [(4, 8), (5, 8), (8, 8)]:
        fine = solve_modal(case, elements=4 * elements, order=order, n_modes=N_FREQUENCIES)

        def run(e=elements, p=order):
            return solve_modal(case, elements=e, order=p, n_modes=N_FREQUENCIES)

        def describe_coriolis(sol, fine=fine, mesh=f"{elements}x{order}", e=elements, p=order):
            how = f"self ({4 * e}x{p})"
            if sol is None:
                return mesh, 0, None, how
            error = max_relative_error(
                {"in_plane": sol.in_plane_coriolis}, {"in_plane": fine.in_plane_coriolis}
            )
            return mesh, sol.dofs, error, how

        measure(recorder, name, "fem_coriolis", run, repeats, describe_coriolis, _fem_phases)


def large_rows(recorder: Recorder, string, bar, quick: bool, repeats: int, out: Path) -> None:
    """The sparse path (order 1, exact / continuum references), time and memory vs DOFs."""
    sizes = [2500] if quick else [1000, 4000, 16000, 64000, 100000]
    for name, case in (("taut-string", string), ("rotating-bar", bar)):
        reference, label = fem_reference(case)
        for elements in sizes if name == "taut-string" else (sizes[:-1] or sizes):

            def run(e=elements, c=case):
                return solve_modal(c, elements=e, order=1, n_modes=N_FREQUENCIES, sparse=True)

            def describe(sol, e=elements, ref=reference, how=label):
                if sol is None:
                    return f"{e}x1", e - 1, None, how
                return f"{e}x1", sol.dofs, max_relative_error(_planes(sol), ref), how

            measure(recorder, name, "fem-sparse", run, repeats, describe, _fem_phases)
    if not quick:
        plot_large(recorder.rows, out / "large.png")


def plot_large(rows: list, path: Path) -> None:
    """Wall time and peak memory of the sparse path vs DOFs (log-log), Figure API."""
    from matplotlib.figure import Figure

    figure = Figure(figsize=(9.0, 3.6), layout="constrained")
    time_axes, memory_axes = figure.subplots(1, 2)
    for case, marker in (("taut-string", "o"), ("rotating-bar", "s")):
        chosen = [
            r for r in rows if r.method == "fem-sparse" and r.case == case and r.wall_ms is not None
        ]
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


def _opensees_phases(modes: dict) -> dict:
    return {
        "build": sum(m.build_s for m in modes.values()),
        "eigen": sum(m.eigen_s for m in modes.values()),
    }


def opensees_rows(recorder: Recorder, case, quick: bool, repeats: int) -> str | None:
    from opensees_bar import load_opensees, rotating_bar_modes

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
    # its 1e-8 point is 32768 elements; the reference is Richardson h^2 of 32768/65536
    sizes = [32, 64] if quick else [256, 1024, 4096, 16384, 32768, 65536]

    def solve(n):
        return {p: rotating_bar_modes(ops, n, p, **params) for p in PLANES}

    # the reference, once (its two solves are not timed rows)
    fine, coarse = solve(sizes[-1]), solve(sizes[-2])
    ratio = sizes[-1] / sizes[-2]
    reference = {
        p: fine[p].omega + (fine[p].omega - coarse[p].omega) / (ratio**2 - 1.0) for p in PLANES
    }
    label = f"self (Richardson h^2, {sizes[-2]}/{sizes[-1]})"

    def describe(modes, n):
        if modes is None:
            return str(n), n - 1, None, label
        omega = {p: modes[p].omega for p in PLANES}
        return str(n), n - 1, max_relative_error(omega, reference), label

    for n in sizes:
        measure(
            recorder,
            "rotating-bar",
            "opensees",
            lambda n=n: solve(n),
            repeats,
            lambda modes, n=n: describe(modes, n),
            _opensees_phases,
        )
    return None


def exudyn_rows(recorder: Recorder, string, bar, quick: bool, repeats: int) -> str | None:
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

        def describe(omega, n=n):
            error = None if omega is None else max_relative_error(omega, exact)
            return str(n), 2 * (n - 1) + 2, error, "exact (its model's)"

        measure(recorder, "taut-string", "exudyn", run, repeats, describe)
    sizes = [8, 16] if quick else [16, 32, 64, 128]

    def bar_run(n):
        m = rotating_frame_modes(bar, elements=n, n_modes=N_FREQUENCIES)
        return {"in_plane": m.in_plane, "out_of_plane": m.out_of_plane}

    finest = bar_run(sizes[-1])  # the reference, once

    def describe_bar(omega, n):
        error = None if omega is None else max_relative_error(omega, finest)
        return str(n), 2 * n, error, f"self ({sizes[-1]} elements)"

    for n in sizes[:-1]:
        measure(
            recorder,
            "rotating-bar",
            "exudyn",
            lambda n=n: bar_run(n),
            repeats,
            lambda omega, n=n: describe_bar(omega, n),
        )
    return None


def ratio_notes(rows: list, target: float = 1e-8) -> list[str]:
    """Side by side on the rotating bar at ``target``: the fastest row of each external
    method that reaches it against ``fem tol`` and ``fem+check tol`` at it, error and
    time, with what each time contains."""
    bar = [r for r in rows if r.case == "rotating-bar" and r.wall_ms is not None]
    ours = [r for r in bar if r.method in (f"fem tol {target:.0e}", f"fem+check tol {target:.0e}")]
    contents = {
        f"fem tol {target:.0e}": "the whole `solve_modal` call from a loaded Case: "
        "a-priori mesh, Newton statics, assembly, both planes' eigenproblems",
        f"fem+check tol {target:.0e}": "the modal analysis's solve: the same + the "
        "Coriolis-coupled problem + the a-posteriori mesh",
    }
    notes = []
    for peer in ("opensees", "exudyn"):
        measured = [r for r in bar if r.method == peer]
        reached = [r for r in measured if r.error <= target]
        if not reached:
            if measured:
                best = min(measured, key=lambda r: r.error)
                notes.append(
                    f"{peer} does not reach {target:.0e} on the rotating bar in this run "
                    f"(best {best.error:.1e} at {best.mesh} elements, {best.wall_ms:.1f} ms)"
                )
            continue
        fastest = min(reached, key=lambda r: r.wall_ms)
        what = (
            f"{peer} {fastest.mesh} elements: error {fastest.error:.1e} in "
            f"{fastest.wall_ms:.0f} ms wall, {fastest.cpu_ms:.0f} ms CPU"
        )
        build, eigen = fastest.split_ms.get("build"), fastest.split_ms.get("eigen")
        if build is not None and eigen is not None:
            what += (
                f" (both planes, wall: model build through the Python API {build:.0f} ms + "
                f"`ops.eigen` {eigen:.0f} ms)"
            )
        notes.append(f"side by side at {target:.0e} on the rotating bar: {what}")
        for row in ours:
            line = (
                f"{row.method} ({row.mesh}, {row.dofs} DOFs per plane): error "
                f"{row.error:.1e} in {row.wall_ms:.2f} ms wall, {row.cpu_ms:.2f} ms CPU "
                f"({contents[row.method]}): {fastest.wall_ms / row.wall_ms:.0f}x faster in "
                f"wall time, {fastest.cpu_ms / row.cpu_ms:.0f}x in CPU time, model build + "
                "solve on both sides"
            )
            if eigen is not None:
                line += (
                    f"; {eigen / row.wall_ms:.0f}x (wall) against `ops.eigen` alone "
                    "(OpenSees's solve without its model build, against our whole call: "
                    "a lower bound of the solve-only ratio)"
                )
            notes.append(line)
    return notes


def order_notes(rows: list) -> list[str]:
    """Observed convergence order of each external method's mesh sequence on each case,
    log(e_coarse / e_fine) / log(n_fine / n_coarse) between consecutive measured meshes.

    The finest row of a self-referenced sequence is left out when its error is fixed by
    the reference's construction (OpenSees: the finest mesh is in its Richardson pair).
    """
    notes = []
    for case in ("taut-string", "rotating-bar"):
        for peer in ("opensees", "exudyn"):
            chosen = [
                r
                for r in rows
                if r.case == case and r.method == peer and r.error is not None and r.error > 0
            ]
            if peer == "opensees" and chosen and "Richardson" in chosen[-1].reference:
                chosen = chosen[:-1]
            if len(chosen) < 2:
                continue
            orders = [
                math.log(a.error / b.error) / math.log(int(b.mesh) / int(a.mesh))
                for a, b in zip(chosen[:-1], chosen[1:], strict=True)
            ]
            steps = ", ".join(
                f"{a.mesh}->{b.mesh}: {q:.2f}"
                for a, b, q in zip(chosen[:-1], chosen[1:], orders, strict=True)
            )
            notes.append(f"{peer} on the {case}, observed order ({chosen[0].reference}): {steps}")
    return notes


def _cell(value, fmt: str) -> str:
    return "—" if value is None else format(value, fmt)


def markdown(rows: list, header: dict, notes: list) -> str:
    complete = header.get("complete", True)
    lines = [
        "# fem-tether benchmark (`python -m benchmarks`)"
        + ("" if complete else " — PARTIAL (run not finished)"),
        "",
        f"- {header['date']}, machine: {header['machine']}, {header['cpus']} cores, load "
        f"average {header['load_start']:.2f} at start, {header.get('load_end', math.nan):.2f} "
        f"at end, {header.get('load_max', math.nan):.2f} at most between rows (shared "
        "machine: times are medians, other jobs ran alongside)"
        + (f"; the run took {header['wall_s']:.0f} s" if "wall_s" in header else ""),
        f"- `{header.get('command', 'python -m benchmarks')}`, python {header['python']}, "
        f"numpy {header['numpy']}, scipy "
        f"{header['scipy']}, one BLAS thread; budget {header['budget_s']:.0f} s per run "
        "(larger meshes of a method skipped after a run over it)",
        "- error: max relative error of the first 5 frequencies of both planes "
        "against `reference`; wall and CPU (this process's `process_time`, not inflated by "
        "other jobs): medians of `repeats` runs after a warm-up (at least 7, fast rows until "
        "0.5 s of runs, at most 50; rows over 1 s: median of 3 with it); split: median "
        "phases [ms] (fem: statics / fem = both "
        "planes' eigenproblems / fem_coriolis; opensees: build / eigen, both planes; "
        "run = the warm-up run); memory: resident-set growth / Python-heap peak of one run",
        "",
    ]
    if header.get("note"):
        lines[3:3] = [f"- {header['note']}"]
    lines.append(
        "| case | method | mesh | DOFs | error | reference | wall [ms] | CPU [ms] | "
        "repeats | split [ms] | peak RSS [MiB] | heap [MiB] |"
    )
    lines.append("|---|---|---|---:|---:|---|---:|---:|---:|---|---:|---:|")
    for r in rows:
        split = ", ".join(f"{k} {v:.3g}" for k, v in r.split_ms.items() if k != "run")
        reference = r.reference if r.status == "measured" else r.status
        lines.append(
            f"| {r.case} | {r.method} | {r.mesh} | {r.dofs} | {_cell(r.error, '.2e')} | "
            f"{reference} | {_cell(r.wall_ms, '.3f')} | {_cell(r.cpu_ms, '.3f')} | "
            f"{r.repeats} | {split} | "
            f"{_cell(r.peak_rss_mib, '.1f')} | {_cell(r.peak_heap_mib, '.2f')} |"
        )
    if notes:
        lines += [""] + [f"- {n}" for n in notes]
    return "\n".join(lines) + "\n"


def run_header(*, quick: bool, repeats: int, budget_s: float, skip=(), note: str = "") -> dict:
    """bench.json's header: machine, versions, the load at the start, the run's options."""
    return {
        "machine": f"{platform.machine()} {platform.processor() or ''}".strip(),
        "cpus": os.cpu_count(),
        "load_start": os.getloadavg()[0],
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "quick": quick,
        "repeats": repeats,
        "budget_s": budget_s,
        "skip": sorted(skip),
        "note": note,
        "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
        "command": " ".join(["python -m benchmarks", *sys.argv[1:]]),
    }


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
        "--budget",
        type=float,
        default=60.0,
        help="seconds per run: a method's larger meshes are skipped after a run over it",
    )
    parser.add_argument(
        "--note", default="", help="a line for bench.md's header (e.g. the machine's load)"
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
    start = time.perf_counter()
    header = run_header(
        quick=args.quick, repeats=repeats, budget_s=args.budget, skip=args.skip, note=args.note
    )
    string = load_case(cases_dir() / "taut-string.toml")
    bar = load_case(cases_dir() / "rotating-mass-ratio-1p0.toml")
    recorder = Recorder(args.out, header, args.budget, 0.0 if args.quick else 0.5)
    fem_rows(recorder, "taut-string", string, args.quick, repeats)
    fem_rows(recorder, "rotating-bar", bar, args.quick, repeats)
    if "large" not in args.skip:
        large_rows(recorder, string, bar, args.quick, repeats, args.out)
    if "opensees" not in args.skip:
        note = opensees_rows(recorder, bar, args.quick, repeats)
        recorder.notes += [note] if note else []
    if "exudyn" not in args.skip:
        note = exudyn_rows(recorder, string, bar, args.quick, repeats)
        recorder.notes += [note] if note else []
    recorder.notes += order_notes(recorder.rows) + ratio_notes(recorder.rows)
    header["wall_s"] = time.perf_counter() - start
    recorder.write(complete=True)
    print(f"wrote {args.out / 'bench.json'} and bench.md in {header['wall_s']:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
