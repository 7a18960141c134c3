"""Benchmark of ``fem-tether sweep``: points per second by executor, overhead per point.

A modal sweep of the bundled taut string over its tension (``--points`` values, default
400; modal only, 6 modes per plane), run four ways into fresh folders:

- a plain loop over ``fem_tether.solve_case`` (the baseline: no table, no records);
- ``run_sweep`` with 1 worker (in this process), 2 workers (a spawn process pool) and a
  Dask ``LocalCluster`` of 2 single-threaded worker processes.

Reported: wall time, points per second, the overhead per point of the 1-worker sweep
against the plain loop (expansion and validation of the points, the records, the table,
branch tracking), and that the three tables are identical. Figures are off.

Run:  python benchmarks/bench_sweep.py [--points N]   (writes benchmarks/results/sweep.txt)
"""

from __future__ import annotations

import argparse
import os
import platform
import tempfile
import time
from pathlib import Path

import _setup  # noqa: F401  (repository on sys.path, one BLAS thread)
import numpy as np

import fem_tether as ft
from fem_tether.cases import parse_case
from fem_tether.sweep.expand import load_sweep
from fem_tether.sweep.run import run_sweep


def plan_tables(points: int) -> dict:
    return {
        "case": {"name": "bench-sweep", "analyses": ["modal"]},
        "tether": {"length": 100.0, "mass_per_length": 0.5, "axial_stiffness": 1.0e6},
        "tension": {"model": "uniform", "value": 100.0},
        "sweep": {"tension.value": {"linspace": [50.0, 500.0, points]}},
    }


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--points", type=int, default=400)
    args = parser.parse_args()
    lines = [
        f"fem-tether sweep benchmark (benchmarks/bench_sweep.py), {args.points} points",
        f"machine: {platform.machine()} cores={os.cpu_count()} load average at start "
        f"{os.getloadavg()[0]:.2f}; python {platform.python_version()}, "
        f"numpy {np.__version__}",
    ]
    start = time.perf_counter()
    plan = load_sweep(plan_tables(args.points))
    expand = time.perf_counter() - start
    lines.append(f"expand + validate {args.points} points: {expand:.3f} s")
    start = time.perf_counter()
    for point in plan.points:
        result = ft.solve_case(parse_case(point.tables, source=point.source))
        assert result.passed
    loop = time.perf_counter() - start
    lines.append(
        f"{'plain loop over solve_case':36s} {loop:8.2f} s {args.points / loop:8.1f} points/s"
    )
    tables = {}
    with tempfile.TemporaryDirectory() as tmp:
        for label, kwargs in (
            ("run_sweep, 1 worker (in process)", {"workers": 1}),
            ("run_sweep, 2 workers (process pool)", {"workers": 2}),
        ):
            start = time.perf_counter()
            result = run_sweep(
                plan, Path(tmp) / label.split(",")[1].strip(), figures=False, **kwargs
            )
            wall = time.perf_counter() - start
            tables[label] = result.table.read_text()
            lines.append(f"{label:36s} {wall:8.2f} s {args.points / wall:8.1f} points/s")
            if kwargs["workers"] == 1:
                lines.append(
                    f"  overhead per point against the loop: "
                    f"{1e3 * (wall - loop) / args.points:.2f} ms"
                )
        try:
            from dask.distributed import LocalCluster
        except ImportError:
            lines.append("Dask: not installed")
        else:
            with LocalCluster(
                n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
            ) as cluster:
                start = time.perf_counter()
                result = run_sweep(
                    plan, Path(tmp) / "dask", figures=False, scheduler=cluster.scheduler_address
                )
                wall = time.perf_counter() - start
            tables["dask"] = result.table.read_text()
            lines.append(
                f"{'run_sweep, Dask LocalCluster 2x1':36s} {wall:8.2f} s "
                f"{args.points / wall:8.1f} points/s (cluster start not included)"
            )
    same = len(set(tables.values())) == 1
    lines.append(f"tables identical across executors: {same}")
    text = "\n".join(lines) + "\n"
    print(text, end="")
    out = Path(__file__).parent / "results" / "sweep.txt"
    out.write_text(text, encoding="utf-8")


if __name__ == "__main__":
    main()
