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
}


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
    assert rows and all(set(row) == FIELDS for row in rows)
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
        assert row["wall_ms"] > 0.0 and row["dofs"] > 0, row
    # the default mesh is sized for 1e-8 (fem/solve.py default_mesh); the taut string's
    # reference is exact
    string = [r for r in rows if r["case"] == "taut-string" and r["method"] == "fem"]
    assert all(r["error"] < 1e-8 for r in string), string
    # solver.tolerance = 1e-8 meets 1e-8 against the exact string frequencies
    targeted = [r for r in rows if r["case"] == "taut-string" and "tol" in r["method"]]
    assert targeted and all(r["error"] <= 1e-8 for r in targeted), targeted
    table = (tmp_path / "bench.md").read_text(encoding="utf-8")
    assert table.count("\n| ") == len(rows) + 1  # header + one line per row
