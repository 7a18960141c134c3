"""Smoke test of the benchmark entry point (``python -m benchmarks --quick``)."""

from __future__ import annotations

import importlib.util
import json
import math
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FIELDS = {
    "case",
    "method",
    "mesh",
    "dofs",
    "error",
    "reference",
    "wall_ms",
    "repeats",
    "peak_rss_mib",
    "peak_heap_mib",
    "status",
    "split_ms",
    "cpu_ms",
}
sys.path.insert(0, str(ROOT / "benchmarks"))


def test_quick_benchmark_writes_the_table(tmp_path):
    done = subprocess.run(
        [sys.executable, "-m", "benchmarks", "--quick", "--out", str(tmp_path)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr
    record = json.loads((tmp_path / "bench.json").read_text(encoding="utf-8"))
    rows = record["rows"]
    assert record["header"]["complete"] is True
    assert rows and all(set(row) == FIELDS for row in rows)
    assert all(row["status"] == "measured" for row in rows), rows  # nothing over budget
    methods = {(row["case"], row["method"]) for row in rows}
    expected = {
        ("taut-string", "fem"),
        ("rotating-bar", "fem"),
        ("rotating-bar", "fem_coriolis"),
        ("taut-string", "fem-sparse"),
        ("rotating-bar", "fem-sparse"),
        ("taut-string", "fem tol 1e-08"),
        ("rotating-bar", "fem tol 1e-08"),
        ("rotating-bar", "fem+check tol 1e-08"),
    }
    if importlib.util.find_spec("openseespy") is not None:
        expected.add(("rotating-bar", "opensees"))
    if importlib.util.find_spec("exudyn") is not None:
        expected |= {("taut-string", "exudyn"), ("rotating-bar", "exudyn")}
    assert expected <= methods, methods
    for row in rows:
        assert math.isfinite(row["error"]) and row["error"] >= 0.0, row
        assert row["wall_ms"] > 0.0 and row["cpu_ms"] > 0.0 and row["dofs"] > 0, row
    # the default mesh is sized for 1e-8 (fem/solve.py default_mesh); the taut string's
    # reference is exact
    string = [r for r in rows if r["case"] == "taut-string" and r["method"] == "fem"]
    assert all(r["error"] < 1e-8 for r in string), string
    # solver.tolerance = 1e-8 meets 1e-8 against the exact string frequencies
    targeted = [r for r in rows if r["case"] == "taut-string" and "tol" in r["method"]]
    assert targeted and all(r["error"] <= 1e-8 for r in targeted), targeted
    table = (tmp_path / "bench.md").read_text(encoding="utf-8")
    assert table.count("\n| ") == len(rows) + 1  # header + one line per row


def test_rows_over_the_budget_skip_the_larger_meshes_and_say_so(tmp_path):
    """A method's larger meshes are recorded as skipped once a run exceeds the budget,
    without being run, and bench.json is valid after every row (a cut run keeps them)."""
    import run

    calls = []

    def method():
        calls.append(1)
        return 2.0

    def describe(value, mesh):
        return mesh, 3, None if value is None else abs(value - 2.0), "exact"

    header = run.run_header(quick=True, repeats=1, budget_s=0.0)
    recorder = run.Recorder(tmp_path, header, budget_s=0.0)  # any run exceeds 0 s
    # (min_total_s 0: exactly the repeats asked for)
    first = run.measure(recorder, "c", "m", method, 2, lambda v: describe(v, "small"))
    partial = json.loads((tmp_path / "bench.json").read_text(encoding="utf-8"))
    assert partial["header"]["complete"] is False and len(partial["rows"]) == 1
    runs = len(calls)  # warm-up + 2 timed + 1 for memory (in a forked child: not seen)
    second = run.measure(recorder, "c", "m", method, 2, lambda v: describe(v, "large"))
    other = run.measure(recorder, "c", "other", method, 1, lambda v: describe(v, "small"))
    assert first == 2.0 and second is None and other == 2.0
    assert runs == 3 and len(calls) == 5  # the skipped mesh never ran
    record = json.loads((tmp_path / "bench.json").read_text(encoding="utf-8"))
    measured, skipped, kept = record["rows"]
    assert measured["status"] == "measured" and measured["repeats"] == 2
    assert skipped["mesh"] == "large" and skipped["status"].startswith("skipped: small took")
    assert skipped["error"] is None and skipped["wall_ms"] is None and skipped["repeats"] == 0
    assert skipped["cpu_ms"] is None
    assert kept["status"] == "measured"  # the budget is per method
    table = (tmp_path / "bench.md").read_text(encoding="utf-8")
    assert "PARTIAL" in table and "skipped: small took" in table
    assert table.count("\n| ") == 4  # header + one line per row, the skipped one too


def test_observed_order_of_a_second_order_sequence():
    """Errors falling 4x per mesh doubling read as order 2; the finest OpenSees row,
    whose error its Richardson reference fixes, is left out."""
    import run

    def row(mesh, error, method="opensees", reference="self (Richardson h^2, 400/800)"):
        return run.Row("rotating-bar", method, str(mesh), mesh - 1, error, reference, 1.0, 1, 0, 0)

    rows = [row(100, 1.6e-3), row(200, 4.0e-4), row(400, 1.0e-4), row(800, 7.0e-9)]
    rows += [row(8, 1.0e-3, "exudyn", "self"), row(16, 1.0e-3 / 32, "exudyn", "self")]
    opensees, exudyn = run.order_notes(rows)
    assert opensees.endswith("100->200: 2.00, 200->400: 2.00") and "->800" not in opensees
    assert exudyn.endswith("8->16: 5.00")


def test_fast_rows_repeat_until_their_runs_total_the_minimum():
    """A microsecond method asked for 3 repeats with 1 s minimum runs MAX_RUNS times; a
    >= 0.02 s method stops once its runs total 0.1 s: by the 5th run, never before the
    3 asked for."""
    import time

    import run

    quick = run.timed(lambda: None, 3, min_total_s=1.0)
    assert quick.repeats == run.MAX_RUNS

    def sleeper():
        time.sleep(0.02)

    slow = run.timed(sleeper, 3, min_total_s=0.1)
    assert 3 <= slow.repeats <= 5
