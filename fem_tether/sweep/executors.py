"""Where the points run: in this process, a local process pool, or a Dask cluster.

Each executor is a generator of results in the order they finish; closing it (the
sweep interrupted, Ctrl-C) cancels the points not started. The same function runs
everywhere (:func:`fem_tether.sweep.point.solve_point`), so the results do not depend
on the executor.

- ``workers == 1`` and no scheduler: a plain loop in this process;
- ``workers > 1``: ``concurrent.futures.ProcessPoolExecutor`` with ``spawn`` workers
  (a fresh interpreter each: no state copied from this process), which ignore Ctrl-C
  (the sweep's process handles it and cancels the queue);
- ``scheduler``: ``dask.distributed.Client(scheduler)`` (the optional extra
  ``fem-tether[dask]``); the workers must have fem-tether installed.
"""

from __future__ import annotations

import functools
import os
import signal
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from fem_tether.errors import CaseError

#: How long to wait for a Dask scheduler to answer [s].
CONNECT_TIMEOUT = 30.0


def default_workers() -> int:
    """All cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def _ignore_interrupts() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def in_process(fn: Callable[[Any], Any], items: Sequence[Any]) -> Iterator[Any]:
    """Run ``fn`` on each item here, in order."""
    for item in items:
        yield fn(item)


def process_pool(fn: Callable[[Any], Any], items: Sequence[Any], workers: int) -> Iterator[Any]:
    """Run ``fn`` on the items in a pool of ``workers`` processes, yield as they finish."""
    import multiprocessing
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    pool = ProcessPoolExecutor(
        max_workers=workers,
        mp_context=multiprocessing.get_context("spawn"),
        initializer=_ignore_interrupts,
    )
    try:
        pending = {pool.submit(fn, item) for item in items}
        while pending:
            done, pending = wait(pending, return_when=FIRST_COMPLETED)
            for future in done:
                yield future.result()
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def dask_client(address: str):
    """A ``dask.distributed.Client`` connected to ``address``.

    Raises
    ------
    CaseError
        Dask is not installed, or no scheduler answers at ``address`` (exit 2).
    """
    try:
        from dask.distributed import Client
    except ImportError:
        raise CaseError(
            f"--scheduler {address}: needs Dask distributed, which is not "
            'installed; install it with pip install "fem-tether[dask]" (or run '
            "without --scheduler: a local process pool)"
        ) from None
    try:
        return Client(address, timeout=CONNECT_TIMEOUT)
    except (OSError, TimeoutError, ValueError) as exc:
        raise CaseError(
            f"--scheduler {address}: no Dask scheduler answered: {exc} "
            "(expected an address such as tcp://host:8786)"
        ) from None


def dask_cluster(fn: Callable[[Any], Any], items: Sequence[Any], client) -> Iterator[Any]:
    """Run ``fn`` on the items on a Dask cluster, yield as they finish; closes ``client``."""
    from dask.distributed import as_completed

    futures = []
    try:
        futures = client.map(fn, list(items), pure=False)
        for future in as_completed(futures):
            yield future.result()
    finally:
        pending = [f for f in futures if not f.done()]
        if pending:
            client.cancel(pending)
        client.close()


def execute(
    fn: Callable[[Any], Any],
    items: Sequence[Any],
    *,
    workers: int = 1,
    scheduler: str | None = None,
) -> Iterator[Any]:
    """The executor for the options of ``fem-tether sweep`` (module docstring)."""
    if scheduler is not None:  # connected here: a missing Dask is exit 2 before any point
        return dask_cluster(fn, items, dask_client(scheduler))
    if workers <= 1 or len(items) <= 1:
        return in_process(fn, items)
    return process_pool(fn, items, min(workers, len(items)))


def bind(fn: Callable[..., Any], *args: Any) -> Callable[[Any], Any]:
    """``fn(item, *args)`` as a picklable one-argument function."""
    return functools.partial(_call_first, fn, args)


def _call_first(fn: Callable[..., Any], args: tuple, item: Any) -> Any:
    return fn(item, *args)
