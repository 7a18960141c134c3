"""The committed report (validation/report/) is not stale in its numbers.

Regenerate it with ``fem-tether report --out validation/report``. The fast tests
recompute a few cases and the verification section and compare them with the
committed ``summary.json``, and check that ``report.md`` shows the same numbers; the
slow test rebuilds the whole report. Provenance (dates, versions, SHA) is not compared.

Round-off band (reproducible on any machine, bitwise only within one run): another
CPU, BLAS or libm rounds differently, and a difference of rounding is amplified by the
conditioning of each computation. Each number x of a check (value, reference) may move
by ``SAFETY * kappa * eps * M``, with eps the double precision unit round-off, M the
magnitude of the terms (max of |value|, |reference| and the stated scale; 1 for a zero
reference, as in ``make_check``) and kappa the round-off amplification of its kind of
computation, measured here by a 1-ulp change of every input of each bundled case
(``measure``; run this file to print the table) and rounded up:

=====================  ==========  =============================================
kind (by check name)   kappa       largest measured (check)
=====================  ==========  =============================================
default                1e6         3.7e5 (``modal.in_plane.exudyn_coriolis.omega_1
                                   .vs_fem_coriolis``, exudyn-rotating); 1.3e5
                                   (``perturbation.beta_1.eq20_vs_exact_tension``:
                                   the 1 - c cancellation)
fits of Exudyn         1e8         1.7e7 (``transient.exudyn.omega.vs_galerkin``,
time histories                     exudyn-steady-flow)
log-log fitted orders  1e11        9.2e9 (``verification.rotating_free_tip.p3
and slopes                         .observed_order``: the finest error is 8e-9)
tolerances             1e6         7.8e4 (``perturbation.out_of_plane.omega_3
                                   .fem_vs_second_order``), relative to the tolerance
=====================  ==========  =============================================

``SAFETY`` = 10 covers that another machine's rounding is not the same sample as a
1-ulp input change. The default band, 2.2e-9 relative, is 45x below the tightest
tolerance of a check (1e-7, the FEM frequencies): any change of a number that a check
could notice is caught (the earlier rule, 1e-6 of the value or 1 % of the tolerance
band, let a FEM frequency move 10x its own tolerance unseen).
"""

from __future__ import annotations

import dataclasses
import json
import re
from pathlib import Path

import numpy as np
import pytest

from fem_tether.report import format as fmt

REPORT = Path(__file__).resolve().parent.parent / "validation" / "report"
STALE = "committed report is stale; regenerate: fem-tether report --out validation/report\n"
#: Bundled cases recomputed by the fast test (cheap: modal analyses only).
FAST_CASES = ("taut-string", "rotating-free-tip")

EPS = float(np.finfo(float).eps)
SAFETY = 10.0
KAPPA = 1e6
KAPPA_HISTORY = 1e8
KAPPA_FIT = 1e11
KAPPA_TOLERANCE = 1e6
#: Round-off amplification of the error estimates inside a tolerance, in units of eps
#: (absolute, as the tolerance is relative): the measured largest is 38
#: (rotating-free-tip ``modal.in_plane.fem.omega_2.vs_continuum``, the continuum's own
#: change between degrees).
KAPPA_TOLERANCE_ABS = 1e6
_FIT = re.compile(r"(observed_order|_slope|order_in_modes|eigen_order)$")
_HISTORY = re.compile(r"(^transient\.exudyn\.|\.exudyn_transient\.)")


def kappa(name: str) -> float:
    """Round-off amplification of the computation behind a check's value and reference."""
    if _FIT.search(name):
        return KAPPA_FIT
    if _HISTORY.search(name):
        return KAPPA_HISTORY
    return KAPPA


def magnitude(check: dict) -> float:
    """Size of the terms a check's numbers are made of [unit of the value]."""
    scale = check.get("scale")
    if scale is None:
        scale = 1.0 if check["reference"] == 0.0 else 0.0
    return max(abs(check["value"]), abs(check["reference"]), float(scale))


def allowed(check: dict) -> tuple[float, float]:
    """(band of value and reference [their unit], band of the tolerance [-]).

    A tolerance is relative (to the reference or the stated scale) and may contain an
    error estimate that is itself round-off: a reference's own convergence change (the
    continuum solver's change between degrees at convergence is a few eps), so it may
    move by the relative round-off band of the numbers it bounds, SAFETY KAPPA eps
    (2.2e-9, 45x below the tightest tolerance, 1e-7), besides KAPPA_TOLERANCE eps of
    itself.
    """
    return (
        SAFETY * kappa(check["name"]) * EPS * magnitude(check),
        SAFETY * EPS * max(KAPPA_TOLERANCE * abs(check["tolerance"]), KAPPA_TOLERANCE_ABS),
    )


def _committed() -> list[dict]:
    path = REPORT / "summary.json"
    if not path.is_file():
        pytest.fail(f"{path} is missing: run `fem-tether report --out validation/report`")
    return json.loads(path.read_text(encoding="utf-8"))["checks"]


def _moved(old, new, band: float) -> bool:
    if old is None or new is None:  # a non-finite number (null): only null matches it
        return (old is None) != (new is None)
    return abs(old - new) > band


def _compare(committed: list[dict], fresh: list[dict], label: str) -> list[str]:
    old = {c["name"]: c for c in committed}
    new = {c["name"]: c for c in fresh}
    problems = []
    if set(old) != set(new):
        problems.append(
            f"{label}: check names differ: only committed "
            f"{sorted(set(old) - set(new))}, only fresh {sorted(set(new) - set(old))}"
        )
    for name in sorted(set(old) & set(new)):
        o, n = old[name], new[name]
        if o["kind"] != n["kind"] or o["passed"] != n["passed"]:
            problems.append(
                f"{label}/{name}: kind/passed {o['kind']}/{o['passed']} committed, "
                f"{n['kind']}/{n['passed']} now"
            )
        band, tolerance_band = allowed(o)
        for key in ("value", "reference"):
            if _moved(o[key], n[key], band):
                problems.append(
                    f"{label}/{name}: {key} {o[key]!r} committed, {n[key]!r} now "
                    f"(round-off band {band:.3g})"
                )
        if _moved(o["tolerance"], n["tolerance"], tolerance_band):
            problems.append(
                f"{label}/{name}: tolerance {o['tolerance']!r} committed, "
                f"{n['tolerance']!r} now (round-off band {tolerance_band:.3g})"
            )
    return problems


def test_committed_report_md_shows_the_committed_summary():
    md = (REPORT / "report.md").read_text(encoding="utf-8")
    missing = []
    for c in _committed():
        row = (
            f"| {c['case']} | `{c['name']}` | {c['kind']} | {fmt.number(c['value'])} | "
            f"{fmt.number(c['reference'])} | {fmt.check_error(c)} |"
        )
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
        problems += _compare(
            [c for c in committed if c["case"] == label],
            [c for c in outcome.checks if c["case"] == label],
            label,
        )
    assert not problems, STALE + "\n".join(problems)


def _perturbed(checks: list[dict], relative: float, seed: int = 0) -> list[dict]:
    rng = np.random.default_rng(seed)
    out = []
    for c in checks:
        c = dict(c)
        for key in ("value", "reference", "tolerance"):
            c[key] = c[key] * (1.0 + relative * rng.choice([-1.0, 1.0]))
        out.append(c)
    return out


def test_compare_passes_round_off_on_every_committed_number():
    committed = _committed()
    assert _compare(committed, _perturbed(committed, 1e-13), "c") == []
    assert _compare(committed, committed, "c") == []


def test_compare_flags_a_real_change_of_every_committed_number():
    committed = _committed()
    for c in committed:
        band, tolerance_band = allowed(c)
        # a tolerance moving by 1e-8 (1/10 of the tightest, 1e-7) or 1e-8 of itself is seen
        assert tolerance_band < 1e-8 * max(c["tolerance"], 1.0)
        if kappa(c["name"]) == KAPPA:  # 10x below the tightest tolerance (1e-7)
            assert band < 1e-8 * magnitude(c), c["name"]
        for key in ("value", "reference"):
            moved = dict(c, **{key: c[key] + 2.0 * band})
            assert _compare([c], [moved], "c"), (c["name"], key)
        step = 1e-8 * max(c["tolerance"], 1.0)
        assert _compare([c], [dict(c, tolerance=c["tolerance"] + step)], "c"), c["name"]
    base = {
        "name": "modal.x",
        "kind": "verification",
        "value": 1.0,
        "reference": 1.0,
        "rel_error": 0.0,
        "tolerance": 1e-7,
        "passed": True,
    }
    assert _compare([base], [dict(base, value=1.0 + 1e-8)], "c")  # 1/10 of its tolerance
    assert _compare([base], [dict(base, value=1.0 + 5e-10)], "c") == []
    assert _compare([base], [dict(base, passed=False)], "c")
    assert _compare([base], [dict(base, name="modal.y")], "c")
    assert _compare([base], [dict(base, value=None)], "c")  # NaN now: a change
    zero = dict(base, reference=0.0, value=1e-15, tolerance=1e-9)  # round-off of a 0
    assert _compare([zero], [dict(zero, value=3e-15)], "c") == []
    assert _compare([zero], [dict(zero, value=5e-9)], "c")


# --------------------------------------------------------------------------- the band's kappa
def _ulp_changed(obj, rng):
    """Every non-zero float input of a dataclass moved by one unit round-off, either way."""
    if obj is None or not dataclasses.is_dataclass(obj):
        return obj
    changes = {
        f.name: getattr(obj, f.name) * (1.0 + EPS * rng.choice([-1.0, 1.0]))
        for f in dataclasses.fields(obj)
        if isinstance(getattr(obj, f.name), float)
        and getattr(obj, f.name) != 0.0
        and f.name not in ("rtol", "atol")
    }
    return dataclasses.replace(obj, **changes)


def amplification(fresh: list[dict], changed: list[dict]) -> dict[str, tuple[float, float, float]]:
    """Per check: (|value or reference change| / (eps M), |tolerance change| / (eps tol),
    |tolerance change| / eps)."""
    other = {c["name"]: c for c in changed}
    out = {}
    for c in fresh:
        d = other[c["name"]]
        m = magnitude(c)
        value = max(abs(c[k] - d[k]) for k in ("value", "reference")) / (EPS * m) if m else 0.0
        change = abs(c["tolerance"] - d["tolerance"])
        tol = change / (EPS * c["tolerance"]) if c["tolerance"] else 0.0
        out[c["name"]] = (value, tol, change / EPS)
    return out


def measure(case, seed: int = 1) -> dict[str, tuple[float, float, float]]:
    """Round-off amplification of every check of ``case`` (a 1-ulp change of its inputs)."""
    from fem_tether.pipeline import solve_case

    rng = np.random.default_rng(seed)
    changed = dataclasses.replace(
        case,
        tether=_ulp_changed(case.tether, rng),
        tension=_ulp_changed(case.tension, rng),
        fluid=_ulp_changed(case.fluid, rng),
    )
    return amplification(solve_case(case).results["checks"], solve_case(changed).results["checks"])


def measure_verification(seed: int = 1) -> dict[str, tuple[float, float, float]]:
    """The same for the verification section's convergence checks."""
    from fem_tether.studies import verification

    rng = np.random.default_rng(seed)
    out = {}
    for problem in (verification.taut_string_problem(), verification.rotating_free_tip_problem()):
        changed = dataclasses.replace(
            problem,
            case=dataclasses.replace(problem.case, tether=_ulp_changed(problem.case.tether, rng)),
        )
        fresh, other = (
            [c.to_dict() for c in verification.study_problem(p).checks] for p in (problem, changed)
        )
        out.update(amplification(fresh, other))
    return out


def test_the_band_covers_the_measured_round_off_amplification():
    from fem_tether.cases import load_case
    from fem_tether.resources import bundled_case_paths

    measured = measure_verification()
    for path in bundled_case_paths():
        if path.stem in FAST_CASES:
            measured.update(measure(load_case(path)))
    assert any(_FIT.search(name) for name in measured)
    for name, (value, tol, tol_abs) in measured.items():
        assert value <= kappa(name), f"{name}: round-off amplified {value:.3g} > {kappa(name):g}"
        assert tol <= KAPPA_TOLERANCE or tol_abs <= KAPPA_TOLERANCE_ABS, (
            f"{name}: tolerance amplified {tol:.3g} (relative), {tol_abs:.3g} eps (absolute)"
        )


if __name__ == "__main__":  # the measurement behind the kappa table (about 10 minutes)
    from fem_tether.blas import default_to_one_blas_thread

    default_to_one_blas_thread()
    from fem_tether.cases import load_case
    from fem_tether.resources import bundled_case_paths

    tables = [("verification", measure_verification())]
    tables += [(p.stem, measure(load_case(p))) for p in bundled_case_paths()]
    for label, table in tables:
        name, (value, _, _) = max(table.items(), key=lambda item: item[1][0])
        tname, (_, tol, _) = max(table.items(), key=lambda item: item[1][1])
        print(f"{label:34s} value {value:9.3g} ({name})  tolerance {tol:9.3g} ({tname})")
