"""Many cases in one start-up: in this process, or in a pool of worker processes.

``fem-tether run A.toml B.toml ...`` and the report run their cases through here. One
process loads numpy, scipy, the analyses (and matplotlib for the figures) once for all
its cases; with ``workers > 1`` each worker process does so once and takes case after
case, longest expected first (:func:`expected_seconds`), so that the workers finish
together. Results come back in input order and are the same whatever ``workers`` is
(every result pickles; a case whose worker died is run again in this process).
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import json
import multiprocessing
import os
import time
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

from fem_tether.blas import BLAS_THREAD_VARIABLES
from fem_tether.model import Case

#: Expected cost of each analysis [s of one core] for the order a worker pool takes the
#: cases in (longest first: the last case to start is then a short one). Only the order
#: depends on it, never a result. Measured on the bundled cases (2 shared cores),
#: figures included.
ANALYSIS_COST = {
    "modal": 1.0,
    "perturbation": 1.5,
    "transient": 3.0,
    "stability": 5.0,
    "forced": 6.0,
    "exudyn": 5.0,
}


def expected_seconds(case: Case, previous: Path | None = None) -> float:
    """Expected cost of a case [s]: its earlier run in ``previous``, else an estimate.

    Parameters
    ----------
    case : Case
    previous : Path, optional
        A folder with an earlier run's ``<case.name>/results.json``: its ``timing``
        plus 0.5 s per figure there is the estimate.

    Returns
    -------
    float [s]
        The estimate adds the analyses' costs (:data:`ANALYSIS_COST`), with the Exudyn
        cross-check of a fluid line (Galerkin references of N and N/2 modes, four
        Exudyn runs) growing with the number of Galerkin modes and with pulsation, and
        that of a rotating tether (a long inertial-frame transient) fixed.
    """
    if previous is not None:
        folder = Path(previous) / case.name
        try:
            timing = json.loads((folder / "results.json").read_text(encoding="utf-8"))["timing"]
            return float(sum(timing.values())) + 0.5 * len(list(folder.glob("*.png")))
        except (OSError, ValueError, KeyError, AttributeError, TypeError):
            pass
    cost = sum(ANALYSIS_COST.get(name, 1.0) for name in case.analyses)
    if "exudyn" in case.analyses:
        if case.fluid is not None:
            modes = case.transient.modes if case.transient is not None else 8
            pulsating = case.fluid.pulsation_amplitude > 0.0
            cost += 10.0 + (modes / 64.0) * (60.0 if pulsating else 20.0)
        else:
            cost += {"rotating": 15.0, "gravity_gradient": 3.0}.get(case.tension.model, 0.0)
    return cost


def longest_first(costs: Sequence[float]) -> list[int]:
    """Indices by decreasing cost, ties in input order."""
    return sorted(range(len(costs)), key=lambda i: -costs[i])


@contextlib.contextmanager
def single_threaded_blas_for_children():
    """Workers inherit one BLAS thread each (parallelism is across cases; threaded BLAS
    on small matrices in several processes on 2 cores is many times slower, measured).
    A user's explicit setting wins; the parent's environment is restored afterwards."""
    saved = {k: os.environ.get(k) for k in BLAS_THREAD_VARIABLES}
    for k in BLAS_THREAD_VARIABLES:
        os.environ.setdefault(k, "1")
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def stop_workers(pool: concurrent.futures.ProcessPoolExecutor) -> None:
    """Terminate the pool's worker processes (none may write after a caller cleans up).
    ``_processes`` is the executor's own table of its workers."""
    for process in list((getattr(pool, "_processes", None) or {}).values()):
        with contextlib.suppress(Exception):
            process.terminate()
    for process in list((getattr(pool, "_processes", None) or {}).values()):
        with contextlib.suppress(Exception):
            process.join(timeout=10)


@dataclass(frozen=True)
class CaseDone:
    """One case of :func:`run_cases`: its result and wall time.

    Parameters
    ----------
    case : Case
    result : CaseResult
    seconds : float [s]
        Wall time of its run (in its worker).
    """

    case: Case
    result: object
    seconds: float


def _run(case: Case, out_dir: Path | None, figures: bool) -> CaseDone:
    from fem_tether.pipeline import run_case

    t0 = time.perf_counter()
    result = run_case(case, out_dir=out_dir, figures=figures)
    return CaseDone(case, result, time.perf_counter() - t0)


def run_cases(
    cases: Sequence[Case],
    out_dir: str | Path | None,
    *,
    figures: bool = True,
    workers: int = 1,
    progress=None,
) -> Iterator[CaseDone]:
    """Run every case (:func:`fem_tether.pipeline.run_case`); yield them in input order.

    Parameters
    ----------
    cases : sequence of Case
    out_dir : str or Path or None
        Where ``<case.name>/results.json`` (+ figures) go; None: write nothing.
    figures : bool
    workers : int
        1: in this process (``progress`` gets each analysis's messages); more: that many
        worker processes (``spawn``; a script calling this needs the
        ``if __name__ == "__main__":`` guard), never more than there are cases.
    progress : callable, optional
        One-line messages (in this process only).

    Yields
    ------
    CaseDone
        In the order of ``cases``, each as soon as it and those before it are done.

    Raises
    ------
    CaseError
        A case is invalid (:func:`fem_tether.pipeline.solve_case`; the CLI's cases are
        valid, :func:`fem_tether.load_case` checked them).
    """
    from fem_tether.pipeline import run_case

    out = None if out_dir is None else Path(out_dir)
    workers = max(1, min(int(workers), len(cases)))
    if workers == 1:
        for case in cases:
            t0 = time.perf_counter()
            kwargs = {} if progress is None else {"progress": progress}
            result = run_case(case, out_dir=out, figures=figures, **kwargs)
            yield CaseDone(case, result, time.perf_counter() - t0)
        return
    order = longest_first([expected_seconds(c, out) for c in cases])
    context = multiprocessing.get_context("spawn")  # no fork of a threaded parent
    with single_threaded_blas_for_children():
        pool = concurrent.futures.ProcessPoolExecutor(max_workers=workers, mp_context=context)
        try:
            futures = [None] * len(cases)
            for i in order:
                futures[i] = pool.submit(_run, cases[i], out, figures)
            for i, future in enumerate(futures):
                try:
                    yield future.result()
                except concurrent.futures.process.BrokenProcessPool:  # a worker died
                    yield _run(cases[i], out, figures)
        except BaseException:  # Ctrl-C or a bug: no worker may write after we return
            stop_workers(pool)
            raise
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
