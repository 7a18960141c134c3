"""Command line: ``fem-tether run | sweep | check | report | list``. No physics here."""

from __future__ import annotations

from fem_tether.blas import default_to_one_blas_thread

default_to_one_blas_thread()  # before numpy loads (see fem_tether/blas.py)

import argparse  # noqa: E402
import math  # noqa: E402
import os  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
import tomllib  # noqa: E402
from pathlib import Path  # noqa: E402

from fem_tether._version import __version__  # noqa: E402
from fem_tether.cases import load_case, resolve_case_path  # noqa: E402
from fem_tether.errors import CaseError, internal_error_message, worst_exit_code  # noqa: E402
from fem_tether.resources import bundled_case_paths  # noqa: E402
from fem_tether.vocabulary import (  # noqa: E402
    ANALYSES,
    EXIT_BAD_INPUT,
    EXIT_INTERNAL,
    EXIT_INTERRUPTED,
    EXIT_MEANINGS,
    EXIT_OK,
    EXIT_PRECEDENCE,
)


def _detach(stream_name: str) -> None:
    """Point a closed pipe (the reader went away, e.g. ``| head``) at /dev/null.

    The run goes on: results are still written and the exit code stays the contract's.
    """
    stream = getattr(sys, stream_name)
    try:
        fd = stream.fileno()
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, fd)
        os.close(devnull)
    except (OSError, ValueError):
        setattr(sys, stream_name, open(os.devnull, "w", encoding="utf-8"))  # noqa: SIM115


def _write(stream_name: str, message: str) -> None:
    try:
        print(message, file=getattr(sys, stream_name), flush=True)
    except BrokenPipeError:
        _detach(stream_name)


def _out(message: str) -> None:
    _write("stdout", message)


def _err(message: str) -> None:
    _write("stderr", message)


def _number(x: float) -> str:
    """A check number as printed: a non-finite value (null in results.json) as NaN."""
    return f"{x:.10g}" if math.isfinite(x) else "NaN (not a finite number)"


def _out_dir_problem(spec: str) -> str | None:
    """Why ``--out`` cannot be the output folder (None: it can)."""
    path = Path(spec)
    if path.exists() and not path.is_dir():
        return f"--out {spec}: is an existing file; expected a folder (it is created if missing)"
    parent = path
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        return f"--out {spec}: {parent} is a file, so the folder cannot be created"
    if not os.access(parent, os.W_OK | os.X_OK):
        return f"--out {spec}: {parent} is not writable"
    return None


def _load_all(specs: list[str]):
    """Load every case; return (cases, exit code of the loading)."""
    cases, code = [], EXIT_OK
    for spec in specs:
        try:
            cases.append(load_case(spec))
        except CaseError as exc:
            for message in exc.problems:
                _err(f"error: {message}")
            code = EXIT_BAD_INPUT
    return cases, code


def _summary_line(results: dict) -> str:
    """Counts of one case's checks by kind: verification decides, the others are shown."""
    checks = results.get("checks", [])
    parts = []
    for kind, word in (
        ("verification", "passed"),
        ("consistency", "passed"),
        ("comparison", "within their expected size"),
    ):
        own = [c for c in checks if c["kind"] == kind]
        if own or kind == "verification":
            parts.append(f"{sum(c['passed'] for c in own)}/{len(own)} {kind} checks {word}")
    missing = len(results.get("not_verified", []))
    if missing:
        parts.append(f"{missing} not verified")
    return ", ".join(parts)


def _cmd_run(args) -> int:
    from fem_tether.batch import run_cases  # the analyses (numpy, scipy): only to solve

    cases, code = _load_all(args.cases)
    codes = [code] if code else []
    problem = _out_dir_problem(args.out)
    if problem:
        _err(f"error: {problem}")
        return EXIT_BAD_INPUT
    names = [c.name for c in cases]
    for c in {n for n in names if names.count(n) > 1}:
        _err(
            f"error: two case files have case.name = {c!r}; their outputs would overwrite "
            "each other in --out"
        )
        return EXIT_BAD_INPUT
    progress = _err if (args.verbose or sys.stderr.isatty()) else None
    for done in run_cases(
        cases,
        Path(args.out),
        figures=not args.no_figures,
        workers=args.workers,
        progress=progress,
    ):
        case, result, wall = done.case, done.result, done.seconds
        codes.append(result.exit_code)
        if not result.solved:
            _err(f"error: {result.message} (nothing written for this case)")
            continue
        for note in result.notes:
            _err(f"note: {case.name}: {note}")
        status = "FAILED" if result.failed_checks else "ok"
        _out(
            f"{case.name}: {status}: {_summary_line(result.results)} ({wall:.2f} s) -> "
            f"{Path(args.out) / case.name / 'results.json'}"
        )
        for c in result.checks:
            if c.passed or c.kind == "comparison":
                continue
            label = (
                "FAIL"
                if c.kind == "verification"
                else "FAIL (consistency: shown, does not decide the exit code)"
            )
            error = format(c.rel_error, ".3g") if math.isfinite(c.rel_error) else "NaN"
            _out(
                f"  {label} {c.name}: value {_number(c.value)}, reference "
                f"{_number(c.reference)}, error {error} > tolerance {c.tolerance:.3g}"
            )
    return worst_exit_code(codes)


def _check_sweeps(specs: list[str]) -> tuple[list[str], int]:
    """Validate the sweep files among ``specs``; return the others and the exit code."""
    from fem_tether.sweep.expand import is_sweep_file, load_sweep

    others, code = [], EXIT_OK
    for spec in specs:
        if not is_sweep_file(spec):
            others.append(spec)
            continue
        try:
            plan = load_sweep(spec)
        except CaseError as exc:
            for message in exc.problems:
                _err(f"error: {message}")
            code = EXIT_BAD_INPUT
            continue
        axes = " x ".join(str(n) for n in plan.shape)
        _out(
            f"{plan.source}: ok: sweep {plan.name!r} of {len(plan.points)} points "
            f"({plan.grid} {axes}) over {', '.join(plan.parameters)}; every point is a "
            "valid case"
        )
    return others, code


def _cmd_check(args) -> int:
    specs, sweep_code = _check_sweeps(args.cases)
    cases, code = _load_all(specs)
    code = worst_exit_code([code, sweep_code])
    for case in cases:
        _out(
            f"{case.source}: ok: case {case.name!r}, tension.model = "
            f"{case.tension.model!r}, analyses: {', '.join(case.analyses)}"
        )
        for note in case.notes:
            _err(f"note: {case.source}: {note}")
    return code


def _cmd_list(args) -> int:
    from fem_tether.resources import bundled_sweep_paths

    for path in (*bundled_case_paths(), *bundled_sweep_paths()):
        try:
            data = tomllib.loads(path.read_text(encoding="utf-8"))
            desc = data.get("case", {}).get("description", "")
        except tomllib.TOMLDecodeError:
            desc = "(unreadable)"
        if "sweep" in data:
            desc = f"[sweep: fem-tether sweep {path.stem} --out DIR] {desc}"
        _out(f"{path.stem:32s} {desc}")
    return EXIT_OK


class _ProgressBar:
    """A one-line progress bar on stderr (only on a terminal)."""

    def __init__(self, name: str, enabled: bool):
        self.name, self.enabled, self.start = name, enabled, time.monotonic()

    def __call__(self, done: int, total: int, failed: int) -> None:
        if not self.enabled or total == 0:
            return
        width = 30
        filled = int(width * done / total)
        rate = done / max(time.monotonic() - self.start, 1e-9)
        bad = f", {failed} not ok" if failed else ""
        try:
            sys.stderr.write(
                f"\r{self.name}: [{'#' * filled}{'.' * (width - filled)}] "
                f"{done}/{total} points{bad} ({rate:.2g}/s) "
            )
            if done == total:
                sys.stderr.write("\n")
            sys.stderr.flush()
        except (BrokenPipeError, OSError):
            self.enabled = False


def _cmd_sweep(args) -> int:
    from fem_tether.sweep.expand import load_sweep
    from fem_tether.sweep.run import run_sweep

    try:
        plan = load_sweep(args.case)
    except CaseError as exc:
        for message in exc.problems:
            _err(f"error: {message}")
        return EXIT_BAD_INPUT
    problem = _out_dir_problem(args.out)
    if problem:
        _err(f"error: {problem}")
        return EXIT_BAD_INPUT
    bar = _ProgressBar(plan.name, sys.stderr.isatty())
    start = time.perf_counter()
    try:
        result = run_sweep(
            plan,
            Path(args.out),
            workers=args.workers,
            scheduler=args.scheduler,
            figures=not args.no_figures,
            progress=bar,
        )
    except CaseError as exc:  # --scheduler without dask, or no scheduler there
        for message in exc.problems:
            _err(f"error: {message}")
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        _err(
            f"\ninterrupted (Ctrl-C): the table of the points finished is in "
            f"{Path(args.out) / plan.name / 'sweep.csv'}; rerun the same command to go on"
        )
        return EXIT_INTERRUPTED
    wall = time.perf_counter() - start
    counts: dict[str, int] = {}
    for outcome in result.outcomes:
        counts[outcome.status] = counts.get(outcome.status, 0) + 1
    summary = ", ".join(f"{n} {status}" for status, n in sorted(counts.items()))
    resumed = f", {result.resumed} resumed" if result.resumed else ""
    _out(
        f"{plan.name}: {len(result.outcomes)} points: {summary}{resumed} ({wall:.2f} s) -> "
        f"{result.table}"
    )
    for outcome in result.outcomes:
        if outcome.exit_code not in (EXIT_OK,):
            _out(
                f"  point {outcome.index}: {outcome.status} (exit {outcome.exit_code}): "
                f"{outcome.reason}"
            )
    return result.exit_code


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected an integer >= 1, got {value}")
    return value


def _cmd_report(args) -> int:
    from fem_tether.report import build_report

    problem = _out_dir_problem(args.out)
    if problem:
        _err(f"error: {problem}")
        return EXIT_BAD_INPUT
    paths = None
    if args.cases:
        paths = [resolve_case_path(s) for s in args.cases]
    outcome = build_report(paths, Path(args.out), jobs=args.workers)
    return outcome.exit_code


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="fem-tether",
        description="Tether vibration: nonlinear cable FEM, the Engelstad & Lovell (1987) "
        "perturbation and Galerkin models, and Exudyn cross-checks.",
        epilog=f"Analyses (case.analyses): {', '.join(ANALYSES)}. Exit codes: "
        + "; ".join(f"{code} {meaning}" for code, meaning in EXIT_MEANINGS.items())
        + ". Several cases: the worst wins, "
        + " > ".join(str(code) for code in EXIT_PRECEDENCE)
        + ".",
    )
    parser.add_argument("--version", action="version", version=f"fem-tether {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("run", help="solve cases; writes OUT/<case.name>/results.json (+ figures)")
    p.add_argument(
        "cases", nargs="+", metavar="CASE", help="case file (.toml) or bundled case name"
    )
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument("--no-figures", action="store_true", help="write results.json only")
    p.add_argument(
        "--workers",
        type=_positive_int,
        default=1,
        metavar="N",
        help="worker processes for the cases (default 1: all in this process, one "
        "start-up); the outputs are the same whatever N is",
    )
    p.add_argument(
        "-v",
        "--verbose",
        action="store_true",
        help="progress lines on stderr (default on a terminal; per analysis with one "
        "worker, per case otherwise)",
    )
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser(
        "sweep",
        help="parameter study of a case with a [sweep] table; writes "
        "OUT/<case.name>/sweep.csv (+ sweep.parquet, figures)",
        description="Expand the [sweep] table, run every point through the pipeline of "
        "'run' and write one table, a row per point. A rerun skips the points already "
        "done; Ctrl-C keeps the table of the finished points (exit 130). Exit code: the "
        "worst of the points', " + " > ".join(str(c) for c in EXIT_PRECEDENCE) + ".",
    )
    p.add_argument(
        "case",
        metavar="CASE",
        help="case file with a [sweep] table, or a bundled sweep's name (fem-tether list)",
    )
    p.add_argument("--out", required=True, metavar="DIR", help="output folder")
    p.add_argument(
        "--workers",
        type=_positive_int,
        default=None,
        metavar="N",
        help="local worker processes (default: all cores; 1: in this process)",
    )
    p.add_argument(
        "--scheduler",
        default=None,
        metavar="ADDRESS",
        help="run the points on the Dask cluster at ADDRESS (e.g. "
        'tcp://host:8786; needs pip install "fem-tether[dask]")',
    )
    p.add_argument("--no-figures", action="store_true", help="write the table only")
    p.set_defaults(func=_cmd_sweep)

    p = sub.add_parser("check", help="validate case files only, solve nothing")
    p.add_argument("cases", nargs="+", metavar="CASE")
    p.set_defaults(func=_cmd_check)

    p = sub.add_parser("report", help="validation report (no CASE: every bundled case)")
    p.add_argument("cases", nargs="*", metavar="CASE")
    p.add_argument("--out", required=True, metavar="DIR")
    p.add_argument(
        "--workers",
        type=_positive_int,
        default=None,
        metavar="N",
        help="worker processes for the cases and studies (default: up to 2; 1: all in "
        "this process); the report does not depend on it",
    )
    p.set_defaults(func=_cmd_report)

    p = sub.add_parser("list", help="bundled cases with one-line descriptions")
    p.set_defaults(func=_cmd_list)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit code (see ``fem-tether --help``)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        code = args.func(args)
    except KeyboardInterrupt:
        _err(
            "interrupted (Ctrl-C): results written before it are kept, nothing half written is left"
        )
        return EXIT_INTERRUPTED
    except Exception as exc:  # noqa: BLE001 - a bug: exit 4 saying where, never a traceback
        _err(f"error: {internal_error_message(exc, f'fem-tether {args.command}')}")
        return EXIT_INTERNAL
    try:
        sys.stdout.flush()
    except BrokenPipeError:  # the reader of our output went away; the code stands
        _detach("stdout")
    return code


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
