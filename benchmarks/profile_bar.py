"""Per-phase profile of the bar case's modal solve (issue 14's rotating tether).

Run:  python benchmarks/profile_bar.py [--label NAME] [--repeat 50] [--cprofile]

Median (of ``--repeat`` runs) of ``ModalSolution.timing`` per phase (statics, fem,
fem_coriolis, total) and the max relative error of the first 5 frequencies of both
planes against the independent continuum solver, at the default mesh and at each
``--tolerance`` (``solver.tolerance``, 5 modes); one BLAS thread (``_setup``).
Appends a JSON line per mesh to benchmarks/results/profile_bar.jsonl.
"""

from __future__ import annotations

import argparse
import cProfile
import dataclasses
import json
import os
import pstats
import sys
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
        timings = [run().timing for _ in range(args.repeat)]
        median = {k: 1e3 * float(np.median([t[k] for t in timings])) for k in timings[0]}
        row = {
            "label": args.label,
            "mesh": name,
            "elements": sol.elements,
            "order": sol.order,
            "dofs": sol.dofs,
            "newton": sol.newton_iterations,
            "error": err,
            "median_ms": median,
            "load": os.getloadavg()[0],
        }
        print(json.dumps(row))
        out = Path(__file__).parent / "results" / "profile_bar.jsonl"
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
