"""A section's study computed ahead (in a worker process, while the cases run).

The studies of :mod:`fem_tether.studies` are pure functions of their inputs. The report
computes them in its worker pool next to the cases (:func:`fem_tether.report.build.
build_report`) and hands each section its result with the key of the inputs it was
computed from; the section uses it only when that key is the one of the inputs it would
compute from itself (the cases it was given), and computes the study otherwise. The
report is therefore the same whether a study was computed ahead or not.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable
from dataclasses import dataclass
from typing import Any


@dataclass(frozen=True)
class Prefetched:
    """A study's result and the key of the inputs it was computed from.

    Parameters
    ----------
    key : hashable
        What the study depends on (compared with ``==``).
    result : object
        The study's result (it was pickled back from a worker process).
    """

    key: Hashable
    result: Any


def study_result(prefetched: Prefetched | None, key: Hashable, compute: Callable[[], Any]) -> Any:
    """``prefetched.result`` when it was computed from ``key``, else ``compute()``."""
    if prefetched is not None and prefetched.key == key:
        return prefetched.result
    return compute()
