"""Run one case (file or TOML text) the way ``fem-tether check`` + ``run`` do; judge it.

Shared by ``tests/test_envelope.py`` (the mission-envelope case files in
``tests/envelope/``) and ``tests/test_envelope_properties.py`` (the hypothesis sweep).

An :class:`Outcome` carries the contract's exit code of one case (2 refused at
validation, 3 no solution, 0/1 solved with every / not every verification check
passing, 4 an exception escaped: a crash), the message a user would see, the
results.json written to disk, and the warnings raised while solving. The judging
functions return a list of human-readable problems (empty: as expected), so that a
failing test names every failing check with its value, reference, error and tolerance.

Run as a script to print the table of every envelope case (used to write
``tests/envelope/FINDINGS.md``)::

    .venv/bin/python tests/envelope_harness.py [--json OUT.json] [NAME ...]
"""

from __future__ import annotations

import json
import math
import tempfile
import time
import tomllib
import traceback
import warnings
from dataclasses import dataclass, field
from pathlib import Path

from fem_tether.blas import default_to_one_blas_thread

default_to_one_blas_thread()  # as the CLI does, before numpy is imported

from fem_tether.cases import load_case, parse_case  # noqa: E402
from fem_tether.errors import CaseError  # noqa: E402
from fem_tether.pipeline import run_case  # noqa: E402

ENVELOPE = Path(__file__).parent / "envelope"
EXPECTED_FILE = ENVELOPE / "expected.toml"
#: The contract's exit codes (4: an exception escaped, "internal error").
EXIT_OK, EXIT_CHECK_FAILED, EXIT_BAD_INPUT, EXIT_NO_SOLUTION, EXIT_CRASH = 0, 1, 2, 3, 4


def case_files() -> list[Path]:
    """Every envelope case file, sorted by name."""
    return sorted(p for p in ENVELOPE.glob("*.toml") if p.name != EXPECTED_FILE.name)


def expected_outcomes() -> dict[str, dict]:
    """``expected.toml``: case name -> {"exit": 0|2|3, "reason": substring}."""
    return tomllib.loads(EXPECTED_FILE.read_text(encoding="utf-8"))


def analyses_of(path: Path) -> list[str]:
    """``case.analyses`` as written in the file (empty when left to the default)."""
    data = tomllib.loads(path.read_text(encoding="utf-8"))
    return list(data.get("case", {}).get("analyses", []))


@dataclass
class Outcome:
    """What one case produced.

    Parameters
    ----------
    exit_code : int
        0, 1, 2 (bad input), 3 (no solution) or 4 (internal error, or an exception
        escaped).
    message : str
        The validation messages (2), the no-solution reason (3) or the traceback (4).
    results : dict or None
        results.json as written to disk (None when nothing was written).
    raw_json : str or None
        Its text, for the NaN test.
    warnings : list of str
        Warnings raised while solving (category: message).
    wall : float [s]
        Load + solve + write.
    stage : str
        ``"validation"`` when the case was refused by ``load_case`` (what
        ``fem-tether check`` runs), else ``"solve"``.
    """

    exit_code: int
    message: str = ""
    results: dict | None = None
    raw_json: str | None = None
    warnings: list[str] = field(default_factory=list)
    wall: float = 0.0
    stage: str = "solve"

    @property
    def checks(self) -> list[dict]:
        return list((self.results or {}).get("checks", []))

    @property
    def failed_verifications(self) -> list[dict]:
        return [c for c in self.checks if c["kind"] == "verification" and not c["passed"]]


def _solve(load, out_dir: Path) -> Outcome:
    start = time.perf_counter()
    try:
        case = load()
    except CaseError as exc:
        return Outcome(
            EXIT_BAD_INPUT,
            "\n".join(exc.messages),
            wall=time.perf_counter() - start,
            stage="validation",
        )
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            result = run_case(case, out_dir=out_dir, figures=False)
        except Exception:  # noqa: BLE001 - a crash is an outcome to report, not to hide
            return Outcome(
                EXIT_CRASH,
                traceback.format_exc(),
                warnings=[f"{w.category.__name__}: {w.message}" for w in caught],
                wall=time.perf_counter() - start,
            )
    seen = [f"{w.category.__name__}: {w.message}" for w in caught]
    path = out_dir / case.name / "results.json"
    raw = path.read_text(encoding="utf-8") if path.exists() else None
    results = None
    if raw is not None:
        results = json.loads(raw, parse_constant=lambda c: float(c))  # NaN kept, judged below
    return Outcome(
        int(result.exit_code), result.error or "", results, raw, seen, time.perf_counter() - start
    )


def run_file(path: Path, out_dir: Path) -> Outcome:
    """``fem-tether check`` then ``fem-tether run --no-figures`` of one case file."""
    return _solve(lambda: load_case(path), Path(out_dir))


def run_text(text: str, out_dir: Path, source: str = "<hypothesis>") -> Outcome:
    """The same for a case given as TOML text."""
    return _solve(lambda: parse_case(tomllib.loads(text), source=source), Path(out_dir))


# --------------------------------------------------------------------------- judging
def _g(x) -> str:
    return "null" if x is None else f"{x:.3g}"


def describe_check(c: dict) -> str:
    return (
        f"{c['name']}: value {c['value']!r}, reference {c['reference']!r}, "
        f"error {_g(c['rel_error'])} > tolerance {_g(c['tolerance'])}"
    )


def _walk(node, path=""):
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _walk(v, f"{path}.{k}" if path else str(k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _walk(v, f"{path}[{i}]")
    else:
        yield path, node


def omega_lists(results: dict) -> dict[str, list]:
    """Every ``modal.<plane>.<method>.omega`` list, by dotted path."""
    out = {}
    for plane, methods in (results.get("modal") or {}).items():
        if not isinstance(methods, dict):
            continue
        for method, entry in methods.items():
            if isinstance(entry, dict) and isinstance(entry.get("omega"), list):
                out[f"modal.{plane}.{method}.omega"] = entry["omega"]
    return out


def results_problems(outcome: Outcome) -> list[str]:
    """Contract properties of a written results.json: no NaN/inf; omega ascending, >= 0."""
    problems = []
    if outcome.raw_json is None:
        return ["no results.json was written"]
    for token in ("NaN", "Infinity"):
        if token in outcome.raw_json:
            problems.append(f"results.json contains {token}")
    for where, value in _walk(outcome.results):
        if isinstance(value, float) and not math.isfinite(value):
            problems.append(f"results.json: {where} = {value!r}")
    for where, omega in omega_lists(outcome.results).items():
        if any(not isinstance(w, (int, float)) for w in omega):
            problems.append(f"{where}: not a list of numbers: {omega}")
            continue
        values = [float(w) for w in omega]
        negative = [w for w in values if w < 0.0]
        if negative:
            problems.append(f"{where}: negative frequencies {negative}")
        if any(b < a for a, b in zip(values, values[1:], strict=False)):
            problems.append(f"{where}: not ascending: {values}")
    return problems


def judge(outcome: Outcome, expect: int, reason: str = "") -> list[str]:
    """Problems of ``outcome`` against the expected exit code and reason (empty: fine)."""
    problems = []
    if outcome.exit_code == EXIT_CRASH:
        return [f"crash (an exception escaped; expected exit {expect}):\n{outcome.message}"]
    if outcome.exit_code != expect:
        problems.append(
            f"exit {outcome.exit_code}, expected {expect}"
            + (f": {outcome.message}" if outcome.message else "")
        )
    if expect in (EXIT_BAD_INPUT, EXIT_NO_SOLUTION):
        if (
            expect == EXIT_BAD_INPUT
            and outcome.exit_code == expect
            and outcome.stage != "validation"
        ):
            problems.append(
                "exit 2 only after solving began; expected at validation "
                f"(`fem-tether check`): {outcome.message}"
            )
        if outcome.exit_code == expect and reason.lower() not in outcome.message.lower():
            problems.append(
                f"exit {expect} but the message does not say {reason!r}: {outcome.message}"
            )
        if expect == EXIT_NO_SOLUTION and outcome.raw_json is not None:
            problems.append("exit 3 but a results.json was written")
        return problems
    if outcome.exit_code in (EXIT_OK, EXIT_CHECK_FAILED):
        problems += [
            f"failing verification check {describe_check(c)}" for c in outcome.failed_verifications
        ]
        problems += results_problems(outcome)
    if outcome.warnings:
        problems += [f"warning while solving: {w}" for w in outcome.warnings]
    return problems


# --------------------------------------------------------------------------- script
def _main(argv: list[str] | None = None) -> int:
    import argparse

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args(argv)
    expected = expected_outcomes()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for path in case_files():
            if args.names and path.stem not in args.names:
                continue
            exp = expected[path.stem]
            outcome = run_file(path, Path(tmp))
            problems = judge(outcome, exp["exit"], exp.get("reason", ""))
            rows.append(
                {
                    "case": path.stem,
                    "expected": exp["exit"],
                    "exit": outcome.exit_code,
                    "wall": round(outcome.wall, 2),
                    "message": outcome.message,
                    "warnings": outcome.warnings,
                    "failed": outcome.failed_verifications,
                    "checks": len(outcome.checks),
                    "verifications": sum(c["kind"] == "verification" for c in outcome.checks),
                    "all_checks": outcome.checks,
                    "stage": outcome.stage,
                    "problems": problems,
                }
            )
            print(
                f"{path.stem:40s} exit {outcome.exit_code} (expected {exp['exit']}) "
                f"{outcome.wall:7.2f} s  {len(problems)} problem(s)",
                flush=True,
            )
            for p in problems:
                print("    " + p.replace("\n", "\n    "))
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(_main())
