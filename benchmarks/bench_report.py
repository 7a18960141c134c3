"""Benchmark: the whole validation report over the bundled cases (target <= 30 s, 2 cores).

Usage::

    python benchmarks/bench_report.py [--out DIR] [--jobs N] [--label TEXT] [--no-record]

(after ``pip install .``, or from the repository root: the root is put on sys.path).

Prints the total wall time, the CPU time of this process and of its worker processes
(the machine is shared: the CPU seconds say what the report costs, the wall time what a
user waits at the load of the moment, printed from ``os.getloadavg``), the per-case
times and, with a fem-tether that records them, the phases (cases: solve, figures and
results.json, worker start-up; the studies of each section; rendering). Appends a record
to ``benchmarks/results/bench_report.json`` and writes the profile table
``benchmarks/results/report_profile.md`` of this run.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import platform
import resource
import sys
import tempfile
import time
from pathlib import Path

import _setup  # noqa: F401  (repository on sys.path, one BLAS thread)

TARGET_SECONDS = 30.0
RESULTS = Path(__file__).resolve().parent / "results"


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _table(rows: list[tuple], header: tuple[str, ...]) -> list[str]:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return lines


def profile_markdown(record: dict, profile: dict | None) -> str:
    """The profile table of one run (``report_profile.md``)."""
    lines = [
        "# Profile of `fem-tether report` (all bundled cases)",
        "",
        f"Run {record['date']}, {record['label']}: wall {record['total_seconds']:.1f} s, "
        f"CPU {record['cpu_seconds']:.1f} s (this process {record['cpu_parent_seconds']:.1f} s, "
        f"workers {record['cpu_workers_seconds']:.1f} s), jobs {record['jobs']}, "
        f"{record['cpus']} cores, load average {record['load_before']} before and "
        f"{record['load_after']} after (other engineers share the cores: the wall time is "
        "stretched by the load, the CPU seconds are not).",
        "",
        "Regenerate: `python benchmarks/bench_report.py` (this file and a record in "
        "bench_report.json).",
        "",
    ]
    if not profile:
        lines.append("(this fem-tether does not record phases: totals only)")
        return "\n".join(lines) + "\n"
    lines += ["## Phases", ""]
    rows = [
        (p["part"], f"{p['wall']:.2f}", f"{p['cpu']:.2f}" if p["cpu"] is not None else "-")
        for p in profile["phases"]
    ]
    lines += _table(rows, ("phase", "wall [s]", "CPU [s]"))
    lines += [
        "",
        "Case rows are summed over the worker processes (wall: each case's own wall time, so "
        "with 2 workers the sum exceeds the elapsed time); section rows are the studies "
        "computed in the workers (when prefetched) plus rendering in this process.",
        "",
        "## Cases, most expensive first",
        "",
    ]
    cases = sorted(profile["cases"], key=lambda c: -c["cpu"])
    rows = [
        (
            c["name"],
            f"{c['wall']:.2f}",
            f"{c['cpu']:.2f}",
            f"{c['solve']:.2f}",
            " ".join(f"{k}={v:.2f}" for k, v in c["analyses"].items()),
            f"{c['write']:.2f}",
            str(c["figures"]),
        )
        for c in cases
    ]
    lines += _table(
        rows,
        (
            "case",
            "wall [s]",
            "CPU [s]",
            "solve [s]",
            "per analysis [s]",
            "figures + json [s]",
            "figures",
        ),
    )
    lines += ["", "## Worker pool", ""]
    rows = [
        (
            str(w["worker"]),
            str(w["jobs"]),
            f"{w.get('startup', 0.0):.2f}",
            f"{w['busy']:.2f}",
            f"{w['cpu']:.2f}",
        )
        for w in profile["workers"]
    ]
    lines += _table(rows, ("worker (pid)", "jobs", "start-up wall [s]", "busy wall [s]", "CPU [s]"))
    lines += [
        "",
        f"Pool span (first start to last end): {profile['pool_span']:.2f} s; jobs in the order "
        "submitted (longest expected first): " + ", ".join(profile["order"]) + ".",
    ]
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=None, help="report folder (default: temp)")
    parser.add_argument(
        "--jobs", type=int, default=None, help="worker processes for the cases (default: up to 2)"
    )
    parser.add_argument("--label", default="", help="what this run measures (e.g. 'before')")
    parser.add_argument(
        "--no-record", action="store_true", help="print only (no bench_report.json record)"
    )
    args = parser.parse_args(argv)

    import fem_tether
    from fem_tether.report import build_report

    out = args.out or Path(tempfile.mkdtemp(prefix="bench-report-"))
    load_before = [round(x, 2) for x in os.getloadavg()]
    t0, c0, k0 = time.perf_counter(), time.process_time(), _children_cpu()
    outcome = build_report(None, out, progress=None, jobs=args.jobs)
    total = time.perf_counter() - t0
    cpu_parent, cpu_workers = time.process_time() - c0, _children_cpu() - k0
    load_after = [round(x, 2) for x in os.getloadavg()]
    per_case = {}
    for entry in sorted(out.glob("cases/*/results.json")):
        timing = json.loads(entry.read_text(encoding="utf-8")).get("timing", {})
        per_case[entry.parent.name] = {k: float(v) for k, v in timing.items()}
    print(
        f"report over bundled cases ({fem_tether.__file__}): {total:.1f} s wall "
        f"(target <= {TARGET_SECONDS:.0f} s), CPU {cpu_parent + cpu_workers:.1f} s "
        f"(this process {cpu_parent:.1f}, workers {cpu_workers:.1f}), load "
        f"{load_before} -> {load_after}, exit code {outcome.exit_code}, "
        f"{len(outcome.checks)} checks"
    )
    for name, timing in per_case.items():
        solve = sum(timing.values())
        print(
            f"  {name:40s} solve {solve:7.2f} s  "
            + " ".join(f"{k}={v:.2f}" for k, v in timing.items())
        )
    profile = getattr(outcome, "profile", None)
    record = {
        "date": dt.datetime.now(dt.UTC).isoformat(timespec="seconds"),
        "label": args.label,
        "total_seconds": round(total, 2),
        "cpu_seconds": round(cpu_parent + cpu_workers, 2),
        "cpu_parent_seconds": round(cpu_parent, 2),
        "cpu_workers_seconds": round(cpu_workers, 2),
        "load_before": load_before,
        "load_after": load_after,
        "target_seconds": TARGET_SECONDS,
        "jobs": args.jobs if args.jobs is not None else "default (up to 2)",
        "exit_code": outcome.exit_code,
        "checks": len(outcome.checks),
        "cases": len(per_case),
        "cpus": os.cpu_count(),
        "machine": platform.platform(),
        "python": platform.python_version(),
        "per_case_solve_seconds": {k: round(sum(v.values()), 3) for k, v in per_case.items()},
    }
    if profile:
        record["phases"] = {p["part"]: [round(p["wall"], 2), p["cpu"]] for p in profile["phases"]}
    if args.no_record:
        return 0
    RESULTS.mkdir(parents=True, exist_ok=True)
    results = RESULTS / "bench_report.json"
    history = json.loads(results.read_text(encoding="utf-8")) if results.is_file() else []
    history.append(record)
    results.write_text(json.dumps(history, indent=1) + "\n", encoding="utf-8")
    (RESULTS / "report_profile.md").write_text(profile_markdown(record, profile), encoding="utf-8")
    print(f"recorded in {results} and {RESULTS / 'report_profile.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
