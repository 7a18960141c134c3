"""Apply each physics mutant of ``mutants.toml`` to a copy of the project and run its kill-suite.

Usage::

    python -m mutation.run [--jobs N] [--only ID ...] [--json OUT] [--list PATH]

For every mutant: the tracked files (``git ls-files``) are copied to a temporary
directory, the mutant's ``find`` snippet is replaced by ``replace`` (exactly one
occurrence, located by :func:`locate`), and the mutant's kill-suite runs there with the
copy first on PYTHONPATH:

- a few fast test files or test ids (``pytest -x -q -p no:cacheprovider``): killed when
  pytest fails (the first failing test is recorded);
- bundled cases solved by :mod:`mutation.driver` (``fem_tether.solve_case``): killed when
  solving raises, the exit code is not 0, a verification or consistency check fails, or a
  check of the un-mutated run is missing (the killing checks are recorded).

A suite that runs past its timeout kills the mutant too ("timeout": a hang is a bug).
The un-mutated baseline runs first on the union of all suites and must be all green,
else the run stops with the reason (exit 2). A ``find`` snippet that is not found
exactly once is STALE: a failure of the list, reported, never skipped.

Exit code: 0 when every mutant is killed (or survives and is documented ``equivalent``)
and none is stale; 1 otherwise; 2 when the baseline is not green or the list is invalid.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import tomllib
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path

#: The project root (the directory holding ``fem_tether/`` and ``mutation/``).
ROOT = Path(__file__).resolve().parent.parent
#: The curated list.
DEFAULT_LIST = Path(__file__).resolve().parent / "mutants.toml"
#: Run as a script (its folder, not the project, is sys.path[0]): the copy is imported.
DRIVER = Path(__file__).resolve().parent / "driver.py"
#: Where a snippet is searched when the hinted file does not hold it once.
SEARCH_TREE = "fem_tether"
#: Check kinds whose failure kills a mutant (comparisons never fail a run).
KILLING_KINDS = ("verification", "consistency")
#: Timeout of one suite part: this many times its baseline duration, at least MIN_TIMEOUT.
TIMEOUT_FACTOR = 4.0
MIN_TIMEOUT = 90.0

REQUIRED_KEYS = ("id", "file", "find", "replace", "category", "why")


class ListError(ValueError):
    """The mutation list itself is invalid (missing keys, duplicate ids, unknown suite)."""


@dataclass(frozen=True)
class Suite:
    """What runs against one mutant.

    Parameters
    ----------
    cases : tuple of str
        Case files, relative to the project root (``cases/taut-string.toml``).
    tests : tuple of str
        pytest file paths or node ids, relative to the project root.
    """

    cases: tuple[str, ...] = ()
    tests: tuple[str, ...] = ()


@dataclass(frozen=True)
class Mutant:
    """One deliberate bug (see ``mutants.toml`` for the meaning of each key)."""

    id: str
    file: str
    find: str
    replace: str
    category: str
    why: str
    suite: Suite
    equivalent: str | None = None


@dataclass(frozen=True)
class Location:
    """Where a mutant's snippet was found: ``path`` (relative) or ``stale`` (why not)."""

    path: str | None
    stale: str | None = None
    moved: bool = False


@dataclass
class Outcome:
    """The result of one mutant.

    status : {"killed", "survived", "equivalent", "stale"}
    killer : what killed it ("tests/test_x.py::test_y", "cases/x.toml: check a.b failed",
        "timeout: ...") or, for a stale mutant, why its snippet was not found once.
    """

    id: str
    category: str
    status: str
    killer: str = ""
    path: str = ""
    seconds: float = 0.0
    why: str = ""
    equivalent: str | None = None
    details: list[str] = field(default_factory=list)


# --------------------------------------------------------------------------- the list
def load_list(path: Path = DEFAULT_LIST) -> tuple[list[Mutant], dict[str, Suite]]:
    """Read and validate ``mutants.toml``: (mutants, suites by category).

    Raises
    ------
    ListError
        A mutant lacks a key, an id repeats, or its category has no suite.
    """
    data = tomllib.loads(Path(path).read_text(encoding="utf-8"))
    suites = {
        name: Suite(tuple(s.get("cases", ())), tuple(s.get("tests", ())))
        for name, s in data.get("suites", {}).items()
    }
    mutants, seen = [], set()
    for entry in data.get("mutant", []):
        missing = [k for k in REQUIRED_KEYS if not entry.get(k)]
        if missing:
            raise ListError(f"{path}: mutant {entry.get('id', '?')!r} lacks {missing}")
        if entry["id"] in seen:
            raise ListError(f"{path}: mutant id {entry['id']!r} appears twice")
        seen.add(entry["id"])
        if entry["find"] == entry["replace"]:
            raise ListError(f"{path}: mutant {entry['id']!r}: replace equals find")
        base = suites.get(entry["category"])
        if base is None and not ("cases" in entry or "tests" in entry):
            raise ListError(
                f"{path}: mutant {entry['id']!r}: no suite for category "
                f"{entry['category']!r} and none of its own"
            )
        base = base or Suite()
        suite = Suite(tuple(entry.get("cases", base.cases)), tuple(entry.get("tests", base.tests)))
        mutants.append(
            Mutant(
                entry["id"],
                entry["file"],
                entry["find"],
                entry["replace"],
                entry["category"],
                " ".join(entry["why"].split()),
                suite,
                entry.get("equivalent"),
            )
        )
    return mutants, suites


def locate(mutant: Mutant, root: Path) -> Location:
    """Find the file holding ``mutant.find`` exactly once under ``root``.

    The hinted ``file`` first; when it is gone or does not hold the snippet exactly once,
    every ``*.py`` file of ``fem_tether/`` (code moves: a snippet in a physics kernel
    survives a module split). Not found exactly once in the whole tree: stale.
    """
    hint = root / mutant.file
    if hint.is_file() and hint.read_text(encoding="utf-8").count(mutant.find) == 1:
        return Location(mutant.file)
    hits = []
    for path in sorted((root / SEARCH_TREE).rglob("*.py")):
        count = path.read_text(encoding="utf-8").count(mutant.find)
        if count:
            hits.append((path.relative_to(root).as_posix(), count))
    total = sum(count for _, count in hits)
    if total == 1:
        return Location(hits[0][0], moved=True)
    where = (
        "not found anywhere in " + SEARCH_TREE + "/"
        if not hits
        else "found " + str(total) + " times: " + ", ".join(f"{p} x{c}" for p, c in hits)
    )
    return Location(
        None,
        stale=f"STALE: snippet of {mutant.id!r} (hint {mutant.file}) "
        f"{where}; update its 'find' in mutants.toml",
    )


def apply(mutant: Mutant, root: Path, location: Location) -> None:
    """Replace the snippet in the copy at ``root`` (the located file holds it once)."""
    path = root / location.path
    text = path.read_text(encoding="utf-8")
    assert text.count(mutant.find) == 1, (mutant.id, location)
    path.write_text(text.replace(mutant.find, mutant.replace, 1), encoding="utf-8")


def tracked_files(root: Path = ROOT) -> list[str]:
    """The project's tracked files (``git ls-files``), the content of every copy."""
    out = subprocess.run(
        ["git", "ls-files", "-z"], cwd=root, check=True, capture_output=True
    ).stdout.decode()
    return [f for f in out.split("\0") if f and (root / f).is_file()]


def copy_project(destination: Path, files: list[str], root: Path = ROOT) -> Path:
    """Copy ``files`` (relative to ``root``) to ``destination``; return it."""
    for name in files:
        target = destination / name
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(root / name, target)
    return destination


# --------------------------------------------------------------------------- running suites
def _environment(copy: Path) -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(copy) + (
        os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else ""
    )
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    env["MPLBACKEND"] = "Agg"
    for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        env[name] = "1"
    return env


def _stop(process: subprocess.Popen) -> None:
    """End the process group we started (the stability chart starts workers)."""
    if process.poll() is None:
        try:
            os.killpg(process.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    process.wait()


@dataclass(frozen=True)
class CaseBaseline:
    """Check names of the un-mutated run of one case and its duration [s]."""

    checks: frozenset[str]
    seconds: float


def _case_verdict(line: dict, baseline: CaseBaseline | None) -> list[str]:
    """Why this case's result kills the mutant (empty: it does not)."""
    case = line["case"]
    if "exception" in line:
        return [f"{case}: raised {line['exception']}"]
    failed = [
        f"{c['kind']} {c['name']}"
        for c in line["checks"]
        if c["kind"] in KILLING_KINDS and not c["passed"]
    ]
    reasons = [f"{case}: {name} failed" for name in failed]  # the checks first: the killer
    if line["exit_code"] != 0:
        reasons.append(
            f"{case}: exit code {line['exit_code']}"
            + (f" ({line['message'][:200]})" if line["message"] else "")
        )
    if baseline is not None:
        missing = sorted(baseline.checks - {c["name"] for c in line["checks"]})
        reasons += [f"{case}: check {name} missing" for name in missing]
    return reasons


def run_cases(
    copy: Path, cases: tuple[str, ...], baseline: dict[str, CaseBaseline] | None, timeout: float
) -> tuple[list[str], dict[str, CaseBaseline], list[dict]]:
    """Solve ``cases`` in ``copy``; stop at the first killing case.

    Returns (kill reasons, per-case baseline of this run, raw lines).
    """
    if not cases:
        return [], {}, []
    command = [sys.executable, str(DRIVER), *[str(copy / c) for c in cases]]
    process = subprocess.Popen(
        command,
        cwd=copy,
        env=_environment(copy),
        text=True,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )
    reasons: list[str] = []
    seen: dict[str, CaseBaseline] = {}
    lines: list[dict] = []
    start = last = time.monotonic()
    # a watchdog ends a hung driver; reading stdout then sees EOF
    timer = _Watchdog(process, timeout)
    try:
        for raw in process.stdout:
            line = json.loads(raw)
            if "module" in line:
                if not Path(line["module"]).resolve().is_relative_to(copy.resolve()):
                    reasons.append(
                        f"driver imported {line['module']}, not the copy "
                        f"{copy}: the mutant was not under test"
                    )
                    break
                continue
            now = time.monotonic()
            rel = Path(line["case"]).relative_to(copy).as_posix()
            line["case"] = rel
            lines.append(line)
            seen[rel] = CaseBaseline(
                frozenset(c["name"] for c in line.get("checks", ())), now - last
            )
            last = now
            reasons += _case_verdict(line, None if baseline is None else baseline.get(rel))
            if reasons:
                break
    finally:
        timer.cancel()
        _stop(process)
        stderr = process.stderr.read()[-400:]
        process.stdout.close()
        process.stderr.close()
    if timer.fired and not reasons:
        reasons.append(
            f"timeout: cases did not finish in {timeout:.0f} s "
            f"(after {time.monotonic() - start:.0f} s, {len(lines)} of "
            f"{len(cases)} solved)"
        )
    elif not reasons and len(lines) < len(cases):
        reasons.append(
            f"driver stopped after {len(lines)} of {len(cases)} cases "
            f"(exit {process.returncode}): {stderr.strip()}"
        )
    return reasons, seen, lines


class _Watchdog:
    """Kill a process group after ``timeout`` seconds unless cancelled."""

    def __init__(self, process: subprocess.Popen, timeout: float):
        import threading

        self.fired = False
        self._process = process
        self._timer = threading.Timer(timeout, self._fire)
        self._timer.daemon = True
        self._timer.start()

    def _fire(self) -> None:
        self.fired = True
        try:
            os.killpg(self._process.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass

    def cancel(self) -> None:
        self._timer.cancel()


def run_tests(copy: Path, tests: tuple[str, ...], timeout: float) -> list[str]:
    """pytest ``tests`` in ``copy`` (stop at the first failure); kill reasons."""
    if not tests:
        return []
    command = [
        sys.executable,
        "-m",
        "pytest",
        "-x",
        "-q",
        "-p",
        "no:cacheprovider",
        "-m",
        "not slow",
        "-W",
        "error",
        *tests,
    ]
    process = subprocess.Popen(
        command,
        cwd=copy,
        env=_environment(copy),
        text=True,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        start_new_session=True,
    )
    try:
        output, _ = process.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        _stop(process)
        return [f"timeout: tests {' '.join(tests)} did not finish in {timeout:.0f} s"]
    finally:
        _stop(process)
    if process.returncode == 0:
        return []
    failed = [
        ln.split(" ", 1)[1].split(" - ")[0]
        for ln in output.splitlines()
        if ln.startswith(("FAILED ", "ERROR "))
    ]
    if process.returncode == 5:  # nothing collected: the list names tests that are gone
        return [f"pytest collected nothing from {' '.join(tests)} (exit 5)"]
    tail = output.strip().splitlines()[-1] if output.strip() else ""
    return [f"test {name}" for name in failed] or [f"pytest exit {process.returncode}: {tail}"]


# --------------------------------------------------------------------------- baseline
@dataclass(frozen=True)
class Baseline:
    """The un-mutated run: per-case check names and durations, the test duration."""

    cases: dict[str, CaseBaseline]
    test_seconds: float
    seconds: float


def run_baseline(files: list[str], mutants: list[Mutant], workdir: Path) -> Baseline:
    """Run the union of all kill-suites on an un-mutated copy.

    Raises
    ------
    RuntimeError
        The baseline is not green (a case fails a check or a test fails): the kills would
        mean nothing. The message says what failed.
    """
    start = time.monotonic()
    copy = copy_project(workdir / "baseline", files)
    cases = tuple(dict.fromkeys(c for m in mutants for c in m.suite.cases))
    tests = tuple(dict.fromkeys(t for m in mutants for t in m.suite.tests))
    missing = [p for p in cases + tests if not (copy / p.split("::")[0]).exists()]
    if missing:
        raise RuntimeError(f"baseline: the suites name files that do not exist: {missing}")
    reasons, seen, _ = run_cases(copy, cases, None, timeout=1800.0)
    if reasons:
        raise RuntimeError("baseline not green: " + "; ".join(reasons))
    t0 = time.monotonic()
    reasons = run_tests(copy, tests, timeout=1800.0)
    if reasons:
        raise RuntimeError("baseline not green: " + "; ".join(reasons))
    test_seconds = time.monotonic() - t0
    shutil.rmtree(copy, ignore_errors=True)
    return Baseline(seen, test_seconds, time.monotonic() - start)


# --------------------------------------------------------------------------- one mutant
def run_mutant(mutant: Mutant, files: list[str], baseline: Baseline, workdir: Path) -> Outcome:
    """Copy, locate, apply and run the kill-suite of one mutant (cases first, then tests)."""
    start = time.monotonic()
    outcome = Outcome(
        mutant.id, mutant.category, "stale", why=mutant.why, equivalent=mutant.equivalent
    )
    copy = Path(tempfile.mkdtemp(prefix=f"{mutant.id}-", dir=workdir))
    try:
        copy_project(copy, files)
        location = locate(mutant, copy)
        if location.stale:
            outcome.killer = location.stale
            return outcome
        outcome.path = location.path + (" (moved)" if location.moved else "")
        apply(mutant, copy, location)
        case_time = sum(
            baseline.cases[c].seconds for c in mutant.suite.cases if c in baseline.cases
        )
        reasons, _, _ = run_cases(
            copy, mutant.suite.cases, baseline.cases, max(MIN_TIMEOUT, TIMEOUT_FACTOR * case_time)
        )
        if not reasons:
            reasons = run_tests(
                copy, mutant.suite.tests, max(MIN_TIMEOUT, TIMEOUT_FACTOR * baseline.test_seconds)
            )
        if reasons:
            outcome.status = "killed"
            outcome.killer = reasons[0]
            outcome.details = reasons[:20]
        else:
            outcome.status = "equivalent" if mutant.equivalent else "survived"
        return outcome
    finally:
        outcome.seconds = time.monotonic() - start
        shutil.rmtree(copy, ignore_errors=True)


# --------------------------------------------------------------------------- summary
def summary(outcomes: list[Outcome]) -> dict:
    """Kill rate overall and per category (equivalent mutants count as not killable)."""

    def rate(group: list[Outcome]) -> dict:
        killable = [o for o in group if o.status != "equivalent"]
        killed = sum(o.status == "killed" for o in killable)
        return {
            "mutants": len(group),
            "killed": killed,
            "survived": sum(o.status == "survived" for o in group),
            "equivalent": sum(o.status == "equivalent" for o in group),
            "stale": sum(o.status == "stale" for o in group),
            "kill_rate": killed / len(killable) if killable else 1.0,
        }

    categories = sorted({o.category for o in outcomes})
    return {
        "total": rate(outcomes),
        "by_category": {c: rate([o for o in outcomes if o.category == c]) for c in categories},
    }


def _print_table(outcomes: list[Outcome], stats: dict, seconds: float) -> None:
    width = max(len(o.id) for o in outcomes)
    for o in outcomes:
        said = o.killer or " ".join((o.equivalent or "").split())[:90]
        print(f"{o.status.upper():10s} {o.id:{width}s} {o.seconds:6.1f}s  {said}")
    print()
    for name, r in stats["by_category"].items():
        print(
            f"  {name:28s} {r['killed']:3d}/{r['mutants'] - r['equivalent']:<3d} killed"
            + (f", {r['equivalent']} equivalent" if r["equivalent"] else "")
            + (f", {r['stale']} STALE" if r["stale"] else "")
        )
    t = stats["total"]
    print(
        f"kill rate {t['killed']}/{t['mutants'] - t['equivalent']} = {t['kill_rate']:.1%}"
        f" ({t['survived']} survived, {t['equivalent']} equivalent, {t['stale']} stale)"
        f" in {seconds:.0f} s wall"
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m mutation.run", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("--jobs", type=int, default=1, help="mutants run at once (<= 2 here)")
    parser.add_argument("--only", nargs="+", metavar="ID", help="run only these mutant ids")
    parser.add_argument("--json", type=Path, metavar="OUT", help="write the outcomes as JSON")
    parser.add_argument("--list", type=Path, default=DEFAULT_LIST, help="the mutation list")
    args = parser.parse_args(argv)
    start = time.monotonic()
    try:
        mutants, _ = load_list(args.list)
    except (ListError, tomllib.TOMLDecodeError) as error:
        print(f"invalid mutation list: {error}", file=sys.stderr)
        return 2
    if args.only:
        unknown = sorted(set(args.only) - {m.id for m in mutants})
        if unknown:
            print(f"unknown mutant ids: {unknown}", file=sys.stderr)
            return 2
        mutants = [m for m in mutants if m.id in set(args.only)]
    files = tracked_files()
    with tempfile.TemporaryDirectory(prefix="fem-tether-mutation-") as tmp:
        workdir = Path(tmp)
        try:
            baseline = run_baseline(files, mutants, workdir)
        except RuntimeError as error:
            print(f"mutation run aborted: {error}", file=sys.stderr)
            return 2
        print(
            f"baseline green in {baseline.seconds:.0f} s "
            f"({len(baseline.cases)} cases, tests {baseline.test_seconds:.0f} s)",
            flush=True,
        )
        with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
            futures = [pool.submit(run_mutant, m, files, baseline, workdir) for m in mutants]
            outcomes = []
            for future in futures:
                outcome = future.result()
                outcomes.append(outcome)
                print(f"  {outcome.status:10s} {outcome.id} ({outcome.seconds:.0f} s)", flush=True)
    seconds = time.monotonic() - start
    stats = summary(outcomes)
    _print_table(outcomes, stats, seconds)
    if args.json:
        args.json.write_text(
            json.dumps(
                {
                    "seconds": seconds,
                    "jobs": args.jobs,
                    "baseline_seconds": baseline.seconds,
                    "summary": stats,
                    "mutants": [asdict(o) for o in outcomes],
                },
                indent=2,
            )
            + "\n",
            encoding="utf-8",
        )
    ok = all(o.status in ("killed", "equivalent") for o in outcomes)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
