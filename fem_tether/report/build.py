"""Build the validation report: run every case, collect checks, render HTML/Markdown/JSON.

``build_report`` writes into ``out_dir``:

- ``index.html``: one self-contained file (figures as data URIs, inline style);
- ``report.md`` with its PNGs in ``figures/`` (relative links, renders on a git host);
- ``summary.json``: ``{"checks": [...], "not_verified": [...]}``, every check of every
  case (contract fields plus ``"case"``) and the validation-wide checks of the sections
  (``"case"`` = the section's name), and every ``not_verified`` entry alike;
- ``cases/<name>/``: each case's results.json and figures.

Everything is built in a hidden staging folder inside ``out_dir`` and moved into place
at the end (Ctrl-C held back while it moves): an interrupted or failed build leaves the
earlier report as it was, and no partial file.
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import importlib
import json
import multiprocessing
import os
import shutil
import sys
import tempfile
import time
import traceback
from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

from fem_tether.batch import expected_seconds, single_threaded_blas_for_children, stop_workers
from fem_tether.pipeline import (
    EXIT_BAD_INPUT,
    EXIT_CHECK_FAILED,
    EXIT_INTERNAL,
    EXIT_NO_SOLUTION,
    EXIT_OK,
    internal_error_message,
    worst_exit_code,
)
from fem_tether.report.blocks import Figure, Paragraph, Section
from fem_tether.report.render_html import render_html
from fem_tether.report.render_md import render_markdown
from fem_tether.report.sections._study import Prefetched
from fem_tether.report.sections.summary import CaseLine, build_summary
from fem_tether.results import interrupts_deferred, remove_tree, replace_dir

#: The validation-wide sections, in report order: (name, as ``build_report(sections=...)``
#: chooses them; title). Each is ``fem_tether.report.sections.<name>.build``, which
#: renders the study of the same name in ``fem_tether.studies``.
STUDY_SECTIONS = (
    ("verification", "Verification against exact solutions"),
    ("perturbation", "Section II of the paper: tension gradients (perturbation theory)"),
    ("flow", "Section III of the paper: flow-induced vibrations"),
    ("exudyn", "Exudyn cross-checks"),
    ("forced", "Forced response by modal procedures"),
    ("nonuniform", "Non-uniform tethers and free orbiting bodies"),
)

#: Sections ``build_report(sections=...)`` can leave out.
OPTIONAL_SECTIONS = tuple(name for name, _ in STUDY_SECTIONS)

#: File marking a folder as a report folder (only then are old figures removed).
MARKER = ".fem-tether-report"
#: Prefix of the hidden staging folder a report is built in before it is moved in place.
STAGING_PREFIX = ".fem-tether-report-staging."

CHECK_FIELDS = ("name", "kind", "value", "reference", "rel_error", "tolerance", "passed")
REPORT_TITLE = "fem-tether validation report"


@dataclass(frozen=True)
class ReportOutcome:
    """What ``build_report`` produced.

    Parameters
    ----------
    exit_code : int
        0: all verification checks passed; 1: one failed; 2: a bad case file; 3: a case
        without solution; 4: an internal error (a case or a section that raised). Worst
        wins: 2 > 4 > 3 > 1 > 0.
    summary_path, html_path, md_path : Path
    checks : tuple of dict
        The content of summary.json's ``"checks"``.
    seconds : float [s]
        Total wall time.
    not_verified : tuple of dict
        The content of summary.json's ``"not_verified"``.
    profile : dict or None
        Where the time went (plain data): ``"phases"`` (part, wall and CPU seconds),
        ``"cases"`` (per case: wall, CPU, solve, figures and results.json, start-up,
        per-analysis timing, worker), ``"workers"`` (jobs, busy and CPU seconds),
        ``"order"`` (the jobs as submitted) and ``"pool_span"`` [s].
        ``benchmarks/bench_report.py`` tabulates it. It does not go into the report.
    """

    exit_code: int
    summary_path: Path
    html_path: Path
    md_path: Path
    checks: tuple[dict, ...]
    seconds: float = 0.0
    not_verified: tuple[dict, ...] = ()
    profile: dict | None = None


@dataclass(frozen=True)
class CaseRun:
    """One case file's run: the result (None when the file was bad), its time and code.

    Parameters
    ----------
    path : Path
    name : str
    result : CaseResult or None
    exit_code : int
    error : str or None
    seconds : float [s]
        Wall time of the whole run (load, solve, write).
    cpu_seconds : float [s]
        CPU time of the process that ran it, over the same span (a loaded machine
        stretches the wall time, not this).
    solve_seconds, write_seconds : float [s]
        Wall time of :func:`~fem_tether.pipeline.solve_case` and of writing the
        figures and results.json.
    solve_cpu_seconds, write_cpu_seconds : float [s]
        Their CPU time.
    import_seconds : float [s]
        Modules the worker loaded for this case (the first case of each worker pays the
        start-up of numpy, scipy, the analyses and matplotlib).
    worker : int
        Process id of the worker that ran it.
    started : float [s]
        ``time.time()`` at its start (a timeline of the worker pool).
    """

    path: Path
    name: str
    result: object | None
    exit_code: int
    error: str | None
    seconds: float
    cpu_seconds: float = 0.0
    solve_seconds: float = 0.0
    write_seconds: float = 0.0
    import_seconds: float = 0.0
    solve_cpu_seconds: float = 0.0
    write_cpu_seconds: float = 0.0
    worker: int = 0
    started: float = 0.0


class _Progress:
    """Progress on stderr: a bar on a terminal, one line per case otherwise."""

    def __init__(self, total: int, mode: bool | None, stream: TextIO | None = None):
        self.stream = stream or sys.stderr
        self.total = total
        if mode is None:
            isatty = getattr(self.stream, "isatty", None)
            mode = bool(isatty and isatty())
            self.style = "bar" if mode else "lines"
        else:
            self.style = "bar" if mode else "quiet"
        self.start = time.perf_counter()

    def _write(self, text: str) -> None:
        self.stream.write(text)
        self.stream.flush()

    def case_started(self, index: int, name: str) -> None:
        if self.style == "bar":
            width = 30
            filled = int(width * index / max(self.total, 1))
            bar = "#" * filled + "." * (width - filled)
            elapsed = time.perf_counter() - self.start
            self._write(f"\r[{bar}] {index}/{self.total} {elapsed:6.1f} s  {name[:40]:<40}")

    def case_done(self, index: int, run: CaseRun) -> None:
        if self.style == "lines":
            tail = f" ({run.error.splitlines()[0]})" if run.error else ""
            self._write(
                f"[{index}/{self.total}] {run.name}: exit {run.exit_code} in "
                f"{run.seconds:.2f} s{tail}\n"
            )

    def message(self, text: str) -> None:
        if self.style == "lines":
            self._write(text + "\n")
        elif self.style == "bar":
            elapsed = time.perf_counter() - self.start
            self._write(
                f"\r[{'#' * 30}] {self.total}/{self.total} {elapsed:6.1f} s  {text[:40]:<40}"
            )

    def finish(self, text: str) -> None:
        if self.style == "bar":
            self._write(f"\r[{'#' * 30}] {self.total}/{self.total}".ljust(90) + "\n")
        if self.style != "quiet":
            self._write(text + "\n")


def _run_one(path: Path, cases_dir: Path) -> CaseRun:
    started, t0, c0 = time.time(), time.perf_counter(), time.process_time()
    from fem_tether.cases import load_case
    from fem_tether.errors import CaseError, SolveError
    from fem_tether.pipeline import solve_case, write_solved

    clock = {"import_seconds": time.perf_counter() - t0}

    def run(result, exit_code: int, error: str | None, name: str) -> CaseRun:
        return CaseRun(
            path,
            name,
            result,
            exit_code,
            error,
            time.perf_counter() - t0,
            cpu_seconds=time.process_time() - c0,
            worker=os.getpid(),
            started=started,
            **clock,
        )

    try:
        case = load_case(path)
    except CaseError as exc:
        return run(None, EXIT_BAD_INPUT, str(exc), path.stem)
    try:
        t, c = time.perf_counter(), time.process_time()
        result = solve_case(case)
        clock["solve_seconds"] = time.perf_counter() - t
        clock["solve_cpu_seconds"] = time.process_time() - c
        t, c = time.perf_counter(), time.process_time()
        result = write_solved(result, cases_dir, figures=True)
        clock["write_seconds"] = time.perf_counter() - t
        clock["write_cpu_seconds"] = time.process_time() - c
    except SolveError as exc:  # solve_case normally returns exit_code 3 itself
        return run(None, EXIT_NO_SOLUTION, f"no solution: {exc}", case.name)
    except Exception as exc:  # a bug: shown in the report, never hidden (exit 4)
        tb = traceback.format_exc(limit=6)
        return run(
            None, EXIT_INTERNAL, f"{internal_error_message(exc, case.name)}\n{tb}", case.name
        )
    return run(result, int(result.exit_code), result.error, case.name)


def _jobs(jobs: int | None, n_cases: int) -> int:
    if jobs is None:
        jobs = min(2, os.cpu_count() or 1)
    if int(jobs) < 1:
        raise ValueError(f"jobs = {jobs}: expected an integer >= 1 (1: no worker processes)")
    return max(1, min(int(jobs), n_cases))


@dataclass(frozen=True)
class StudyRun:
    """A section's study computed in a worker process (see ``sections/_study.py``).

    Parameters
    ----------
    section : str
    prefetched : Prefetched or None
        None when it raised (the section then computes it again and shows the error).
    seconds, cpu_seconds : float [s]
    worker : int
        Process id.
    started : float [s]
        ``time.time()`` at its start.
    """

    section: str
    prefetched: Prefetched | None
    seconds: float
    cpu_seconds: float
    worker: int = 0
    started: float = 0.0


def _run_study(section: str, inputs: tuple) -> StudyRun:
    started, t0, c0 = time.time(), time.perf_counter(), time.process_time()
    module = importlib.import_module(f"fem_tether.report.sections.{section}")
    key = module.study_key(inputs) if hasattr(module, "study_key") else inputs
    try:
        prefetched = Prefetched(key, module.run_study(inputs))
    except Exception:  # noqa: BLE001 - the section computes it again and reports the error
        prefetched = None
    return StudyRun(
        section,
        prefetched,
        time.perf_counter() - t0,
        time.process_time() - c0,
        os.getpid(),
        started,
    )


#: Expected cost of each section's study [s] (flow: the Floquet convergence and the
#: stability chart sweep).
_STUDY_COST = {"perturbation": 6.0, "verification": 1.5, "exudyn": 1.5, "flow": 10.0}


def _study_jobs(cases: Sequence, chosen: Collection[str]) -> list[tuple[str, tuple]]:
    """(section, inputs) of each chosen section whose study can be computed ahead."""
    from fem_tether.report import sections as _sections  # noqa: F401 - the package

    jobs = []
    for name, _ in STUDY_SECTIONS:
        if name not in chosen:
            continue
        module = importlib.import_module(f"fem_tether.report.sections.{name}")
        if not hasattr(module, "study_inputs"):
            continue
        try:
            jobs.append((name, module.study_inputs(cases)))
        except Exception:  # noqa: BLE001 - then the section computes (and reports) it
            continue
    return jobs


def _run_all(
    paths: Sequence[Path],
    cases_dir: Path,
    bar: _Progress,
    jobs: int,
    chosen: Collection[str] = (),
    previous: Path | None = None,
) -> tuple[list[CaseRun], dict[str, StudyRun], list[str], float]:
    """Run the cases (and the sections' studies), in worker processes when ``jobs > 1``.

    Returns the case runs in input order, the studies computed ahead by section (none
    with ``jobs == 1``: the sections compute them), the order the jobs were
    submitted in and the ``time.time()`` the pool was started at (0 without one). The
    pool takes the jobs longest expected first (:func:`fem_tether.batch.expected_seconds`),
    so that two workers finish together rather than one waiting for the longest case
    that started last.

    Every result pickles (the analyses keep plain data), so each comes back from its
    worker; a case whose worker died is run again in this process (a study is then
    left to its section), so the report is the same whatever ``jobs`` is. On Ctrl-C
    (or any exception) the workers are terminated before it propagates.
    """
    runs: list[CaseRun] = []
    if jobs == 1:
        for i, path in enumerate(paths, 1):
            bar.case_started(i - 1, path.stem)
            runs.append(_run_one(path, cases_dir))
            bar.case_done(i, runs[-1])
        return runs, {}, [p.stem for p in paths], 0.0
    from fem_tether.cases import load_case
    from fem_tether.errors import CaseError

    costs: dict[tuple[str, object], float] = {}
    loaded = []
    for path in paths:
        try:
            case = load_case(path)
        except CaseError:  # the worker reports it
            costs[("case", path)] = 0.0
            continue
        loaded.append(case)
        costs[("case", path)] = expected_seconds(case, previous)
    study_inputs = dict(_study_jobs(loaded, chosen))
    for name in study_inputs:
        costs[("study", name)] = _STUDY_COST.get(name, 1.0)
    # longest first; ties in input order (sorted is stable)
    order = sorted(costs, key=lambda job: -costs[job])
    context = multiprocessing.get_context("spawn")  # no fork of a threaded parent
    done: dict[Path, CaseRun] = {}
    studies: dict[str, StudyRun] = {}

    def finished(path: Path, run: CaseRun) -> None:
        done[path] = run
        bar.case_done(len(done), run)
        bar.case_started(len(done), "")

    # workers are started by submit(): the BLAS setting must hold then
    with single_threaded_blas_for_children():
        pool_start = time.time()
        pool = concurrent.futures.ProcessPoolExecutor(max_workers=jobs, mp_context=context)
        try:
            futures = {}
            for kind, item in order:
                if kind == "case":
                    futures[pool.submit(_run_one, item, cases_dir)] = (kind, item)
                else:
                    futures[pool.submit(_run_study, item, study_inputs[item])] = (kind, item)
            bar.case_started(0, "")
            for future in concurrent.futures.as_completed(futures):
                kind, item = futures[future]
                if kind == "study":
                    with contextlib.suppress(Exception):  # else its section computes it
                        studies[item] = future.result()
                    continue
                path = item
                try:
                    run = future.result()
                except concurrent.futures.process.BrokenProcessPool:  # a worker died
                    run = _run_one(path, cases_dir)
                except Exception as exc:  # e.g. a result that does not pickle: a bug
                    run = CaseRun(
                        path,
                        path.stem,
                        None,
                        EXIT_INTERNAL,
                        f"{internal_error_message(exc, path.stem)} (returning the "
                        "result from its worker process)",
                        0.0,
                    )
                finished(path, run)
        except BaseException:  # Ctrl-C or a bug: no worker may write after we clean up
            stop_workers(pool)
            raise
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
    labels = [item.stem if kind == "case" else f"study {item}" for kind, item in order]
    return [done[p] for p in paths], studies, labels, pool_start


def _entry(check: dict, case: str) -> dict:
    entry = {"case": case}
    entry.update({k: check[k] for k in CHECK_FIELDS})
    for k, v in check.items():  # keep extensions, after the contract's fields
        entry.setdefault(k, v)
    return entry


def _raised(title: str, label: str, exc: Exception) -> tuple[Section, str]:
    """Error section for a section builder that raised ``exc`` (call in its except block)."""
    tb = traceback.format_exc(limit=8)
    problem = f"section `{label}` raised {type(exc).__name__}: {exc}"
    return Section(
        title,
        (
            Paragraph("[[ERROR]] " + problem),
            Paragraph(f"`{' | '.join(tb.strip().splitlines()[-6:])}`"),
        ),
    ), problem


def _section_checks(section: Section) -> list:
    """The section's checks and those of its nested sections."""
    out = list(section.checks)
    for block in section.blocks:
        if isinstance(block, Section):
            out += _section_checks(block)
    return out


def _section_not_verified(section: Section) -> list:
    """The section's not-verified entries and those of its nested sections."""
    out = list(section.not_verified)
    for block in section.blocks:
        if isinstance(block, Section):
            out += _section_not_verified(block)
    return out


def _checked_section(section: object) -> Section:
    """``section``, refused unless it is a Section (a builder's bug, shown as one)."""
    if not isinstance(section, Section):
        raise TypeError(f"build() returned {type(section).__name__}, not Section")
    return section


def _own_section(
    builder: Callable[[], Section], title: str, label: str | None = None
) -> tuple[Section, str | None]:
    """Build a section; on an exception an error section naming ``label`` (or the title)."""
    try:
        return builder(), None
    except Exception as exc:
        return _raised(title, label or title, exc)


def _copy_figures(section: Section, figure_dir: Path, prefix: str = "") -> Section:
    """Rewrite figure paths outside ``figure_dir`` to copies inside it."""
    blocks = []
    for block in section.blocks:
        if isinstance(block, Figure):
            path = Path(block.path)
            if path.is_file() and path.resolve().parent != figure_dir.resolve():
                target = figure_dir / (prefix + path.name)
                shutil.copyfile(path, target)
                block = Figure(target, block.caption)
        elif isinstance(block, Section):
            block = _copy_figures(block, figure_dir, prefix)
        blocks.append(block)
    return Section(
        section.title, tuple(blocks), section.checks, section.collapsed, section.not_verified
    )


def build_report(
    case_paths: Sequence[Path] | None,
    out_dir: Path,
    *,
    progress: bool | None = None,
    sections: Collection[str] | None = None,
    jobs: int | None = None,
) -> ReportOutcome:
    """Run every case and write the validation report into ``out_dir``.

    Parameters
    ----------
    case_paths : sequence of Path or None
        Case files; None: every bundled case.
    out_dir : Path
        Report folder (created). Per-case output goes to ``out_dir/cases/<name>/``.
    progress : bool or None
        None: a progress bar on a terminal, per-case lines otherwise (stderr);
        True: the bar; False: quiet.
    sections : collection of str, optional
        Which optional sections to build, of ``OPTIONAL_SECTIONS`` (``verification``
        and the topic sections); None: all. A section left out is shown as skipped,
        never silently missing (its checks are then absent from summary.json).
    jobs : int, optional
        Worker processes for the cases (None: up to 2, the cores of the target
        machine; 1: everything in this process). The report does not depend on it.
        Workers are started with ``spawn``: a script calling this needs the usual
        ``if __name__ == "__main__":`` guard (without it the workers fail and every case
        is run again in this process: correct, but noisy and slower).

    Returns
    -------
    ReportOutcome
    """
    from fem_tether.resources import bundled_case_paths

    _jobs(jobs, 1)  # refuse a bad value before any work
    chosen = set(OPTIONAL_SECTIONS if sections is None else sections)
    unknown = sorted(chosen - set(OPTIONAL_SECTIONS))
    if unknown:
        raise ValueError(
            f"unknown report sections {unknown}; choose from {list(OPTIONAL_SECTIONS)}"
        )
    t0 = time.perf_counter()
    out_dir = Path(out_dir)
    paths = [Path(p) for p in (bundled_case_paths() if case_paths is None else case_paths)]
    out_dir.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(dir=out_dir, prefix=STAGING_PREFIX))
    try:
        bar = _Progress(len(paths), progress)
        built = _build_into(staging, paths, bar, jobs, chosen, t0)
        _commit(staging, out_dir)
    finally:
        remove_tree(staging)
    elapsed = time.perf_counter() - t0
    html_path = out_dir / "index.html"
    n_failed = sum(e["kind"] == "verification" and not e["passed"] for e in built.checks)
    bar.finish(
        f"report: {len(paths)} case(s), {len(built.checks)} checks, {n_failed} "
        f"verification failure(s), {len(built.not_verified)} not verified, exit code "
        f"{built.exit_code}; total time {elapsed:.1f} s -> {html_path}"
    )
    return ReportOutcome(
        built.exit_code,
        out_dir / "summary.json",
        html_path,
        out_dir / "report.md",
        built.checks,
        elapsed,
        built.not_verified,
        built.profile,
    )


def _commit(staging: Path, out_dir: Path) -> None:
    """Move a finished report from ``staging`` into ``out_dir`` (Ctrl-C held back).

    Each case folder replaces its earlier one; figures are moved in and, in a folder an
    earlier report wrote (``MARKER``), the figures this report did not write are
    removed (a user's own files in a folder that was not a report folder are kept);
    summary.json, index.html and report.md are replaced last.
    """
    with interrupts_deferred():
        cases_dir = out_dir / "cases"
        cases_dir.mkdir(exist_ok=True)
        for folder in sorted((staging / "cases").iterdir()):
            if folder.is_dir() and not folder.name.startswith("."):
                replace_dir(folder, cases_dir / folder.name)
        figure_dir = out_dir / "figures"
        figure_dir.mkdir(exist_ok=True)
        ours_before = (out_dir / MARKER).is_file()
        new = set()
        for figure in sorted((staging / "figures").glob("*.png")):
            os.replace(figure, figure_dir / figure.name)
            new.add(figure.name)
        if ours_before:
            for old in figure_dir.glob("*.png"):  # no stale figures from our earlier report
                if old.name not in new:
                    old.unlink()
        (staging / MARKER).write_text(
            "written by fem-tether report; its figures/*.png are replaced on each run\n",
            encoding="utf-8",
        )
        for name in (MARKER, "summary.json", "report.md", "index.html"):
            os.replace(staging / name, out_dir / name)


@dataclass(frozen=True)
class _Built:
    exit_code: int
    checks: tuple[dict, ...]
    not_verified: tuple[dict, ...]
    profile: dict | None = None


def _build_into(
    out_dir: Path,
    paths: Sequence[Path],
    bar: _Progress,
    jobs: int | None,
    chosen: Collection[str],
    t0: float,
) -> _Built:
    """Run the cases and write the whole report into ``out_dir`` (the staging folder)."""
    from fem_tether.report.sections import (
        assumptions,
        cases,
        errata,
        exudyn,
        flow,
        forced,
        nonuniform,
        perturbation,
        provenance,
        verification,
    )

    builders = {
        "verification": verification,
        "perturbation": perturbation,
        "flow": flow,
        "exudyn": exudyn,
        "forced": forced,
        "nonuniform": nonuniform,
    }

    cases_dir = out_dir / "cases"
    figure_dir = out_dir / "figures"
    cases_dir.mkdir()
    figure_dir.mkdir()

    previous = out_dir.parent / "cases"  # an earlier report's cases: their timing
    runs, studies, order, pool_start = _run_all(
        paths,
        cases_dir,
        bar,
        _jobs(jobs, len(paths)),
        chosen,
        previous if previous.is_dir() else None,
    )
    pool_end = time.time()
    names = [r.name for r in runs]
    problems: list[str] = []
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        problems.append(f"duplicate case names {dup}: their output folders overwrite each other")
    for run in runs:
        if run.exit_code in (EXIT_BAD_INPUT, EXIT_NO_SOLUTION, EXIT_INTERNAL) and run.error:
            problems.append(f"`{run.path.name}`: {run.error.splitlines()[0]}")
    solved = [
        r.result
        for r in runs
        if r.result is not None and r.exit_code in (EXIT_OK, EXIT_CHECK_FAILED)
    ]

    body: list[Section] = []
    section_problems: list[str] = []
    timings: list[tuple[str, float]] = [
        ("cases (solve, figures, results.json)", sum(r.seconds for r in runs))
    ]
    phases: list[dict] = []

    def add(label: str, make: Callable[[], tuple[Section, str | None]]) -> None:
        bar.message(f"section {label} ...")
        t, c = time.perf_counter(), time.process_time()
        section, problem = make()
        timings.append((f"section {label}", time.perf_counter() - t))
        phases.append(
            {
                "part": f"section {label} (this process)",
                "wall": timings[-1][1],
                "cpu": time.process_time() - c,
            }
        )
        bar.message(
            f"section {label}: done in {timings[-1][1]:.2f} s" + (" (FAILED)" if problem else "")
        )
        body.append(section)
        if problem:
            section_problems.append(problem)

    def skipped(title: str) -> tuple[Section, None]:
        return Section(
            title,
            (
                Paragraph(
                    "Skipped in this run (not among the sections asked for); the full report "
                    "builds it."
                ),
            ),
        ), None

    def _prefetched(name: str) -> dict:
        study = studies.get(name)
        return {} if study is None or study.prefetched is None else {"prefetched": study.prefetched}

    for name, title in STUDY_SECTIONS:
        module = builders[name]
        add(
            name,
            (
                lambda m=module, t=title, n=name: _own_section(
                    lambda: _checked_section(m.build(solved, figure_dir, **_prefetched(n))), t, n
                )
            )
            if name in chosen
            else (lambda t=title: skipped(t)),
        )
    add("errata", lambda: _own_section(errata.build, "Errata of the paper"))
    add(
        "assumptions",
        lambda: _own_section(assumptions.build, "Assumptions and limits of each model"),
    )
    add("appendix", lambda: _own_section(lambda: cases.build(runs, figure_dir), "Appendix: cases"))
    add("provenance", lambda: _own_section(lambda: provenance.build(runs, timings), "Provenance"))
    body.insert(-1, body.pop())  # provenance before the appendix
    body = [_copy_figures(s, figure_dir) for s in body]

    entries: list[dict] = []
    unverified: list[dict] = []
    for run in runs:
        if run.result is not None:
            entries += [_entry(c, run.name) for c in run.result.results.get("checks", [])]
            unverified += [
                {"case": run.name, **n} for n in run.result.results.get("not_verified", [])
            ]
    labelled = [
        (name, s) for (name, _), s in zip(STUDY_SECTIONS, body[: len(STUDY_SECTIONS)], strict=True)
    ]
    for label, section in labelled:
        entries += [_entry(c.to_dict(), label) for c in _section_checks(section)]
        unverified += [{"case": label, **n.to_dict()} for n in _section_not_verified(section)]

    codes = [r.exit_code for r in runs]
    failed = any(e["kind"] == "verification" and not e["passed"] for e in entries)
    if failed:
        codes.append(EXIT_CHECK_FAILED)
    if section_problems:  # a section that raised is a bug, not a failed check
        codes.append(EXIT_INTERNAL)
    exit_code = worst_exit_code(codes)

    t_render, c_render = time.perf_counter(), time.process_time()
    (out_dir / "summary.json").write_text(
        json.dumps({"checks": entries, "not_verified": unverified}, indent=1, allow_nan=False)
        + "\n",
        encoding="utf-8",
    )
    lines = [
        CaseLine(r.name, r.exit_code, r.error.splitlines()[0] if r.error else None, r.seconds)
        for r in runs
    ]
    summary = build_summary(
        entries,
        lines,
        problems + section_problems,
        exit_code,
        time.perf_counter() - t0,
        unverified,
        raised_sections=len(section_problems),
    )
    sections = [summary, *body]
    (out_dir / "index.html").write_text(render_html(REPORT_TITLE, sections), encoding="utf-8")
    (out_dir / "report.md").write_text(
        render_markdown(REPORT_TITLE, sections, out_dir), encoding="utf-8"
    )
    phases.append(
        {
            "part": "summary.json, index.html, report.md (this process)",
            "wall": time.perf_counter() - t_render,
            "cpu": time.process_time() - c_render,
        }
    )
    profile = _profile(runs, studies, order, phases, pool_start, pool_end)
    return _Built(exit_code, tuple(entries), tuple(unverified), profile)


def _profile(
    runs: Sequence[CaseRun],
    studies: Mapping[str, StudyRun],
    order: Sequence[str],
    phases: Sequence[dict],
    pool_start: float,
    pool_end: float,
) -> dict:
    """Where the time went: phases, cases, workers (plain data, ``ReportOutcome.profile``)."""
    rows = [
        {
            "part": "cases: solve (sum over workers)",
            "wall": sum(r.solve_seconds for r in runs),
            "cpu": sum(r.solve_cpu_seconds for r in runs),
        },
        {
            "part": "cases: figures and results.json (sum over workers)",
            "wall": sum(r.write_seconds for r in runs),
            "cpu": sum(r.write_cpu_seconds for r in runs),
        },
        {
            "part": "cases: total (sum over workers)",
            "wall": sum(r.seconds for r in runs),
            "cpu": sum(r.cpu_seconds for r in runs),
        },
    ]
    rows += [
        {"part": f"study {name} (worker)", "wall": st.seconds, "cpu": st.cpu_seconds}
        for name, st in studies.items()
    ]
    jobs = [(r.worker, r.started, r.seconds, r.cpu_seconds) for r in runs]
    jobs += [(st.worker, st.started, st.seconds, st.cpu_seconds) for st in studies.values()]
    workers: dict[int, dict] = {}
    for pid, start, wall, cpu in jobs:
        w = workers.setdefault(
            pid, {"worker": pid, "jobs": 0, "busy": 0.0, "cpu": 0.0, "first": start}
        )
        w["jobs"] += 1
        w["busy"] += wall
        w["cpu"] += cpu
        w["first"] = min(w["first"], start)
    for w in workers.values():  # spawn and imports until its first job began
        w["startup"] = max(0.0, w.pop("first") - pool_start) if pool_start else 0.0
    rows.append(
        {
            "part": "worker start-up: spawn and imports before the first job (sum)",
            "wall": sum(w["startup"] for w in workers.values()),
            "cpu": None,
        }
    )
    first = min((start for _, start, _, _ in jobs if start), default=pool_end)
    rows.append(
        {
            "part": "worker pool span (first start to last end)",
            "wall": pool_end - first,
            "cpu": None,
        }
    )
    cases = []
    for r in runs:
        analyses = (r.result.results.get("timing", {}) if r.result is not None else {}) or {}
        figures = len(getattr(r.result, "figures", ()) or ()) if r.result is not None else 0
        cases.append(
            {
                "name": r.name,
                "wall": r.seconds,
                "cpu": r.cpu_seconds,
                "solve": r.solve_seconds,
                "write": r.write_seconds,
                "import": r.import_seconds,
                "analyses": {k: float(v) for k, v in analyses.items()},
                "figures": figures,
                "worker": r.worker,
            }
        )
    return {
        "phases": rows + list(phases),
        "cases": cases,
        "workers": sorted(workers.values(), key=lambda w: -w["busy"]),
        "order": list(order),
        "pool_span": pool_end - first,
    }
