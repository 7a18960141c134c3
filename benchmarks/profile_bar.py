"""Per-phase profile of the bar case's modal solve (issue 14's rotating tether).

Run:  python benchmarks/profile_bar.py [--label NAME] [--repeat 50] [--cprofile]

Median (of ``--repeat`` runs) of ``ModalSolution.timing`` per phase (statics, fem,
fem_coriolis, total; wall time) and the max relative error of the first 5 frequencies of
both planes against the independent continuum solver, at the default mesh and at each
``--tolerance`` (``solver.tolerance``, 5 modes); one BLAS thread (``_setup``). On a
shared machine wall time includes waiting for a core, so the row also has the median
CPU time (``time.process_time``) of the whole solve with Coriolis (``cpu_ms``) and of the
``fem`` frequencies alone (statics + both planes, ``coriolis=False``: ``cpu_fem_ms``),
and the number of Python-level calls of one solve (``calls``, cProfile: independent of
the load). Appends a JSON line per mesh to benchmarks/results/profile_bar.jsonl (or
``--out``). For a before/after table run it alternately from two checkouts (each
script imports the package of its own tree) with different ``--label``.
"""

from __future__ import annotations

import argparse
import cProfile
import dataclasses
import json
import os
import pstats
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _setup  # noqa: F401,E402
import numpy as np  # noqa: E402

from fem_tether.cases import load_case  # noqa: E402
from fem_tether.continuum import continuum_modes  # noqa: E402
from fem_tether.fem import solve_modal  # noqa: E402
from fem_tether.resources import cases_dir  # noqa: E402

PLANES = ("in_plane", "out_of_plane")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--label", default="")
    parser.add_argument("--repeat", type=int, default=50)
    parser.add_argument("--cprofile", action="store_true")
    parser.add_argument("--tolerance", type=float, nargs="*", default=[])
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    case = load_case(cases_dir() / "rotating-mass-ratio-1p0.toml")
    ref = {p: continuum_modes(case.tether, case.tension, p, 5).omega for p in PLANES}
    settings = [("default", case)] + [
        (
            f"tol {t:g}",
            dataclasses.replace(
                case, solver=dataclasses.replace(case.solver, tolerance=t, modes=5)
            ),
        )
        for t in args.tolerance
    ]
    for name, chosen in settings:

        def run(c=chosen):
            return solve_modal(c)

        sol = run()
        err = max(float(np.max(np.abs(getattr(sol, p).omega[:5] / ref[p] - 1.0))) for p in PLANES)
        timings, cpu, cpu_fem = [], [], []
        for _ in range(args.repeat):
            start = time.process_time()
            timings.append(run().timing)
            cpu.append(time.process_time() - start)
            start = time.process_time()
            solve_modal(chosen, coriolis=False)
            cpu_fem.append(time.process_time() - start)
        median = {k: 1e3 * float(np.median([t[k] for t in timings])) for k in timings[0]}
        counter = cProfile.Profile()
        counter.enable()
        run()
        counter.disable()
        calls = pstats.Stats(counter).total_calls
        row = {
            "label": args.label,
            "mesh": name,
            "elements": sol.elements,
            "order": sol.order,
            "dofs": sol.dofs,
            "newton": sol.newton_iterations,
            "error": err,
            "median_ms": median,
            "cpu_ms": 1e3 * float(np.median(cpu)),
            "cpu_fem_ms": 1e3 * float(np.median(cpu_fem)),
            "calls": int(calls),
            "load": os.getloadavg()[0],
        }
        print(json.dumps(row))
        out = args.out or Path(__file__).parent / "results" / "profile_bar.jsonl"
        with out.open("a") as handle:
            handle.write(json.dumps(row) + "\n")
        if args.cprofile:
            profile = cProfile.Profile()
            profile.enable()
            for _ in range(20):
                run()
            profile.disable()
            pstats.Stats(profile).sort_stats("cumulative").print_stats(35)


if __name__ == "__main__":
    main()
