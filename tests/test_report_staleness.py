"""The committed report (validation/report/) is not stale in its numbers.

Regenerate it with ``fem-tether report --out validation/report``. The fast tests
recompute a few cases and the verification section and compare them with the
committed ``summary.json``, and check that ``report.md`` shows the same numbers; the
slow test rebuilds the whole report. Provenance (dates, versions, SHA) is not compared.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from fem_tether.report import format as fmt

REPORT = Path(__file__).resolve().parent.parent / "validation" / "report"
STALE = "committed report is stale; regenerate: fem-tether report --out validation/report\n"
#: Bundled cases recomputed by the fast test (cheap: modal analyses only).
FAST_CASES = ("taut-string", "rotating-free-tip")


def _committed() -> list[dict]:
    path = REPORT / "summary.json"
    if not path.is_file():
        pytest.fail(f"{path} is missing: run `fem-tether report --out validation/report`")
    return json.loads(path.read_text(encoding="utf-8"))["checks"]


def _allowed(old: dict) -> float:
    """How far a value may move: round-off size, or 1% of the check's tolerance band."""
    scale = max(abs(old["value"]), abs(old["reference"]))
    band = old["tolerance"] * (abs(old["reference"]) if old["reference"] != 0 else 1.0)
    return max(1e-6 * scale, 0.01 * band, 1e-300)


def _compare(committed: list[dict], fresh: list[dict], label: str) -> list[str]:
    old = {c["name"]: c for c in committed}
    new = {c["name"]: c for c in fresh}
    problems = []
    if set(old) != set(new):
        problems.append(f"{label}: check names differ: only committed "
                        f"{sorted(set(old) - set(new))}, only fresh {sorted(set(new) - set(old))}")
    for name in sorted(set(old) & set(new)):
        o, n = old[name], new[name]
        if o["kind"] != n["kind"] or o["passed"] != n["passed"]:
            problems.append(f"{label}/{name}: kind/passed {o['kind']}/{o['passed']} committed, "
                            f"{n['kind']}/{n['passed']} now")
        for key in ("value", "reference"):
            if abs(o[key] - n[key]) > _allowed(o):
                problems.append(f"{label}/{name}: {key} {o[key]!r} committed, {n[key]!r} now")
        if o["tolerance"] != n["tolerance"]:
            problems.append(f"{label}/{name}: tolerance {o['tolerance']} committed, "
                            f"{n['tolerance']} now")
    return problems


def test_committed_report_md_shows_the_committed_summary():
    md = (REPORT / "report.md").read_text(encoding="utf-8")
    missing = []
    for c in _committed():
        row = (f"| {c['case']} | `{c['name']}` | {c['kind']} | {fmt.number(c['value'])} | "
               f"{fmt.number(c['reference'])} | {fmt.check_error(c)} |")
        if row not in md:
            missing.append(row)
    assert not missing, f"{len(missing)} checks of summary.json not in report.md: {missing[:3]}"


@pytest.mark.parametrize("name", FAST_CASES)
def test_committed_case_checks_match_a_fresh_run(name):
    from fem_tether.cases import load_case
    from fem_tether.pipeline import run_case
    from fem_tether.resources import bundled_case_paths

    path = next(p for p in bundled_case_paths() if p.stem == name)
    result = run_case(load_case(path), figures=False)
    committed = [c for c in _committed() if c["case"] == result.case.name]
    assert committed, f"case {result.case.name} is not in the committed report"
    problems = _compare(committed, result.results["checks"], result.case.name)
    assert not problems, STALE + "\n".join(problems)


def test_committed_verification_section_matches_a_fresh_run(tmp_path):
    from fem_tether.report.sections import verification

    section = verification.build([], tmp_path)
    committed = [c for c in _committed() if c["case"] == "verification"]
    problems = _compare(committed, [c.to_dict() for c in section.checks], "verification")
    assert not problems, STALE + "\n".join(problems)


@pytest.mark.slow
def test_whole_committed_report_matches_a_fresh_build(tmp_path):
    from fem_tether.report import build_report

    outcome = build_report(None, tmp_path / "report", progress=False)
    committed = _committed()
    problems = []
    for label in sorted({c["case"] for c in committed} | {c["case"] for c in outcome.checks}):
        problems += _compare([c for c in committed if c["case"] == label],
                             [c for c in outcome.checks if c["case"] == label], label)
    assert not problems, STALE + "\n".join(problems)


def test_compare_flags_drift_beyond_the_allowed_band_only():
    base = {"name": "modal.x", "kind": "verification", "value": 1.0, "reference": 1.0,
            "rel_error": 0.0, "tolerance": 1e-6, "passed": True}
    assert _compare([base], [dict(base, value=1.0 + 5e-7)], "c") == []  # round-off size
    assert _compare([base], [dict(base, value=1.0 + 5e-6)], "c")  # moved beyond 1e-6
    assert _compare([base], [dict(base, passed=False)], "c")
    assert _compare([base], [dict(base, name="modal.y")], "c")
    zero = dict(base, reference=0.0, value=1e-12, tolerance=1e-9)
    assert _compare([zero], [dict(zero, value=5e-12)], "c") == []  # 1 % of abs band = 1e-11
    assert _compare([zero], [dict(zero, value=5e-11)], "c")
