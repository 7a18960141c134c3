"""Benchmark: the whole validation report over the bundled cases (target < 3 min, 2 cores).

Usage::

    python benchmarks/bench_report.py [--out DIR] [--jobs N]

(after ``pip install .``, or from the repository root: the root is put on sys.path).

Prints the total and per-case wall times and appends a record to
``benchmarks/results/bench_report.json``.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

import _setup  # noqa: F401  (repository on sys.path, one BLAS thread)

TARGET_SECONDS = 180.0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=None, help="report folder (default: temp)")
    parser.add_argument(
        "--jobs", type=int, default=None, help="worker processes for the cases (default: up to 2)"
    )
    args = parser.parse_args(argv)

    from fem_tether.report import build_report

    out = args.out or Path(tempfile.mkdtemp(prefix="bench-report-"))
    t0 = time.perf_counter()
    outcome = build_report(None, out, progress=None, jobs=args.jobs)
    total = time.perf_counter() - t0
    per_case = {}
    for entry in sorted(out.glob("cases/*/results.json")):
        timing = json.loads(entry.read_text(encoding="utf-8")).get("timing", {})
        per_case[entry.parent.name] = {k: float(v) for k, v in timing.items()}
    print(
        f"report over bundled cases: {total:.1f} s (target < {TARGET_SECONDS:.0f} s), "
        f"exit code {outcome.exit_code}, {len(outcome.checks)} checks"
    )
    for name, timing in per_case.items():
        solve = sum(timing.values())
        print(
            f"  {name:40s} solve {solve:7.2f} s  "
            + " ".join(f"{k}={v:.2f}" for k, v in timing.items())
        )
    record = {
        "date": dt.datetime.now(dt.UTC).isoformat(timespec="seconds"),
        "total_seconds": round(total, 2),
        "target_seconds": TARGET_SECONDS,
        "jobs": args.jobs if args.jobs is not None else "default (up to 2)",
        "exit_code": outcome.exit_code,
        "checks": len(outcome.checks),
        "cpus": os.cpu_count(),
        "machine": platform.platform(),
        "python": platform.python_version(),
        "per_case_solve_seconds": {k: round(sum(v.values()), 3) for k, v in per_case.items()},
    }
    results = Path(__file__).resolve().parent / "results" / "bench_report.json"
    results.parent.mkdir(parents=True, exist_ok=True)
    history = json.loads(results.read_text(encoding="utf-8")) if results.is_file() else []
    history.append(record)
    results.write_text(json.dumps(history, indent=1) + "\n", encoding="utf-8")
    print(f"recorded in {results}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
