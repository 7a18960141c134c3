"""The summary at the top of the report: the verdict, every check by kind, the worst error,
the tolerance overrides and the numbers no check verifies.

Only verification checks decide the verdict (exit 1); consistency failures are shown
and counted; comparisons are counted as within or outside their expected size.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from fem_tether.checks import OVERRIDE_FACTOR
from fem_tether.report import format as fmt
from fem_tether.report.blocks import Paragraph, Section, Table

EXIT_MEANING = {
    0: "all verification checks passed",
    1: "a verification check failed",
    2: "bad case file",
    3: "no solution",
    4: "internal error (a bug)",
}
#: What the case table says after "FAIL" for each exit code of a case.
_CASE_RESULT = {1: "", 2: ": bad input", 3: ": no solution", 4: ": internal error"}


@dataclass(frozen=True)
class CaseLine:
    """What the summary needs to know about one case file.

    Parameters
    ----------
    name : str
        Case name (or the file name when it could not be read).
    exit_code : int
        The case's exit code (contract).
    error : str or None
        Why there was no result.
    seconds : float [s]
        Wall time of the case (solve, figures, writing).
    """

    name: str
    exit_code: int
    error: str | None
    seconds: float


def _ratio(check: dict) -> float:
    if check["rel_error"] is None:  # a non-finite value: the worst there is
        return math.inf
    tol = float(check["tolerance"])
    err = float(check["rel_error"])
    return err / tol if tol > 0 else (0.0 if err == 0 else math.inf)


def _worst(checks: Sequence[dict]) -> dict | None:
    return max(checks, key=_ratio) if checks else None


def _check_row(c: dict) -> tuple[str, ...]:
    return (
        c["case"],
        f"`{c['name']}`",
        c["kind"],
        fmt.number(c["value"]),
        fmt.number(c["reference"]),
        fmt.check_error(c),
        fmt.error(c["tolerance"]),
        fmt.status(c),
    )


CHECK_HEADER = (
    "case",
    "check",
    "kind",
    "value",
    "reference",
    "error",
    "tolerance (comparison: expected size)",
    "result",
)


@dataclass(frozen=True)
class Counts:
    """Checks of one group (a case, a section, or all), by kind."""

    verification: int
    verification_passed: int
    consistency: int
    consistency_passed: int
    comparison: int
    comparison_within: int
    not_verified: int

    @classmethod
    def of(cls, checks: Sequence[dict], not_verified: Sequence[dict]) -> Counts:
        def kind(k):
            own = [c for c in checks if c["kind"] == k]
            return len(own), sum(bool(c["passed"]) for c in own)

        v, c, k = kind("verification"), kind("consistency"), kind("comparison")
        return cls(v[0], v[1], c[0], c[1], k[0], k[1], len(not_verified))

    def cells(self) -> tuple[str, str, str, str]:
        return (
            f"{self.verification_passed}/{self.verification}",
            f"{self.consistency_passed}/{self.consistency}",
            f"{self.comparison_within}/{self.comparison}",
            str(self.not_verified),
        )


def overrides(checks: Sequence[dict]) -> list[dict]:
    """The checks whose tolerance a case's ``[tolerances]`` replaced."""
    return [c for c in checks if c.get("default_tolerance") is not None]


def _override_row(c: dict) -> tuple[str, ...]:
    reason = c.get("override_reason")
    capped = (
        not reason
        and c["default_tolerance"] > 0
        and math.isclose(c["tolerance"], OVERRIDE_FACTOR * c["default_tolerance"], rel_tol=1e-12)
    )
    if reason:
        why = reason
    elif capped:
        why = (
            f"none given: capped at {OVERRIDE_FACTOR:g}x the default "
            "(case.tolerances_reason lifts the cap)"
        )
    else:
        why = f"none given (within {OVERRIDE_FACTOR:g}x the default)"
    return (
        c["case"],
        f"`{c['name']}`",
        c["kind"],
        fmt.error(c["default_tolerance"]),
        fmt.error(c["tolerance"]),
        why,
        fmt.status(c),
    )


def build_summary(
    checks: Sequence[dict],
    cases: Sequence[CaseLine],
    problems: Sequence[str],
    exit_code: int,
    total_seconds: float,
    not_verified: Sequence[dict] = (),
    raised_sections: int = 0,
) -> Section:
    """The summary section.

    Parameters
    ----------
    checks : sequence of dict
        Every check of every case and section, each with its ``"case"``.
    cases : sequence of CaseLine
    problems : sequence of str
        Report-level problems (a section that raised, a bad case file ...).
    exit_code : int
        The report's exit code.
    total_seconds : float [s]
    not_verified : sequence of dict
        Every ``not_verified`` entry of every case and section (``name``, ``reason``),
        each with its ``"case"``.
    raised_sections : int
        How many report sections raised (an internal error, exit 4); their messages are
        among ``problems``.
    """
    total = Counts.of(checks, not_verified)
    failed = [c for c in checks if c["kind"] == "verification" and not c["passed"]]
    inconsistent = [c for c in checks if c["kind"] == "consistency" and not c["passed"]]
    outside = [c for c in checks if c["kind"] == "comparison" and not c["passed"]]
    changed = overrides(checks)
    blocks = []
    n_bad = sum(line.exit_code == 2 for line in cases)
    n_unsolved = sum(line.exit_code == 3 for line in cases)
    n_crashed = sum(line.exit_code == 4 for line in cases)
    reasons = []
    if failed:
        reasons.append(f"{len(failed)} verification check(s) failed")
    if n_bad:
        reasons.append(f"{n_bad} bad case file(s)")
    if n_crashed:
        reasons.append(f"{n_crashed} case(s) ended in an internal error (a bug)")
    if n_unsolved:
        reasons.append(f"{n_unsolved} case(s) without solution")
    if raised_sections:
        reasons.append(f"{raised_sections} report section(s) raised: an internal error (a bug)")
    verdict = (("; ".join(reasons) + ". ") if reasons else "") + (
        f"{total.verification_passed} of {total.verification} verification checks passed; "
        f"{total.consistency_passed} of {total.consistency} consistency checks agree "
        f"({total.consistency - total.consistency_passed} disagree: shown, not deciding); "
        f"{total.comparison_within} of {total.comparison} comparison checks are within their "
        f"expected size; {total.not_verified} number(s) not verified; {len(changed)} "
        f"tolerance override(s); {len(cases)} case(s); exit code {exit_code} "
        f"({EXIT_MEANING.get(exit_code, '?')}); built in {fmt.seconds(total_seconds)}."
    )
    blocks.append(
        Paragraph(
            "[[PASS]] **PASS**: " + verdict if exit_code == 0 else "[[FAIL]] **FAIL**: " + verdict
        )
    )
    worst = _worst([c for c in checks if c["kind"] == "verification"])
    if worst is not None:
        blocks.append(
            Paragraph(
                f"Worst verification error, relative to its tolerance: `{worst['name']}` of "
                f"case `{worst['case']}`, error {fmt.check_error(worst)} against tolerance "
                f"{fmt.error(worst['tolerance'])} ({fmt.status(worst)})."
            )
        )
    blocks.append(
        Paragraph(
            "*Verification* checks compare with an exact or independent result and decide the "
            "exit code; *consistency* checks compare the same model computed another way, or "
            "one of its invariants: a disagreement is shown and counted, it does not decide; "
            "*comparison* checks compare with the paper or an approximate theory, their "
            "tolerance is the expected size of the difference, and they are reported, never "
            "failing. Every tolerance comes from a stated error model (the `error_model` of "
            "each check in results.json). The error is relative, or absolute `(abs)` when the "
            "reference is 0. A number no check can verify is listed as *not verified* with "
            "the reason."
        )
    )
    for problem in problems:
        blocks.append(Paragraph("[[ERROR]] " + problem))
    if failed:
        blocks.append(
            Table(
                CHECK_HEADER,
                tuple(_check_row(c) for c in failed),
                caption="Failed verification checks",
            )
        )
    if inconsistent:
        blocks.append(
            Table(
                CHECK_HEADER,
                tuple(_check_row(c) for c in inconsistent),
                caption="Consistency checks that disagree (shown and counted, "
                "not deciding the exit code)",
            )
        )
    if outside:
        blocks.append(
            Table(
                CHECK_HEADER,
                tuple(_check_row(c) for c in outside),
                caption="Comparison checks outside their expected size (reported, not failing)",
            )
        )
    if changed:
        blocks.append(
            Table(
                (
                    "case",
                    "check",
                    "kind",
                    "default tolerance",
                    "applied tolerance",
                    "reason",
                    "result",
                ),
                tuple(_override_row(c) for c in changed),
                caption=f"Tolerance overrides ({len(changed)}): a case's [tolerances] replaced "
                "the error model's default",
            )
        )
    else:
        blocks.append(
            Paragraph(
                "No tolerance overrides: every check uses its error model's default tolerance."
            )
        )
    if not_verified:
        blocks.append(
            Table(
                ("case", "number", "why it is not verified"),
                tuple((n["case"], f"`{n['name']}`", n["reason"]) for n in not_verified),
                caption=f"Not verified ({len(not_verified)}): reported numbers "
                "that no check verifies here",
            )
        )
    header = ("verification passed", "consistency agree", "comparison within", "not verified")
    rows = []
    for line in cases:
        own = [c for c in checks if c["case"] == line.name]
        counts = Counts.of(own, [n for n in not_verified if n["case"] == line.name])
        w = _worst([c for c in own if c["kind"] == "verification"])
        worst_text = (
            f"{fmt.check_error(w)} / {fmt.error(w['tolerance'])} `{w['name']}`" if w else "-"
        )
        note = line.error or ("" if line.exit_code == 0 else EXIT_MEANING.get(line.exit_code, ""))
        result = (
            "PASS"
            if line.exit_code == 0
            else ("FAIL" + _CASE_RESULT.get(line.exit_code, "") + f" (exit {line.exit_code})")
        )
        rows.append(
            (f"`{line.name}`", result, *counts.cells(), worst_text, fmt.seconds(line.seconds), note)
        )
    blocks.append(
        Table(
            ("case", "result", *header, "worst verification error / tolerance", "time", "note"),
            tuple(rows),
            caption="Cases",
        )
    )
    sections = sorted(
        ({c["case"] for c in checks} | {n["case"] for n in not_verified})
        - {line.name for line in cases}
    )
    if sections:
        srows = []
        for name in sections:
            own = [c for c in checks if c["case"] == name]
            counts = Counts.of(own, [n for n in not_verified if n["case"] == name])
            ok = all(c["passed"] for c in own if c["kind"] == "verification")
            srows.append((f"`{name}`", "PASS" if ok else "FAIL", *counts.cells()))
        blocks.append(
            Table(
                ("validation-wide checks of", "result", *header),
                tuple(srows),
                caption="Checks made by the report sections across cases",
            )
        )
    blocks.append(
        Section(
            f"All checks ({len(checks)})",
            (Table(CHECK_HEADER, tuple(_check_row(c) for c in checks)),),
            collapsed=True,
        )
    )
    return Section("Summary", tuple(blocks))
