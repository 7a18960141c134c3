"""Batch executors: an analysis that is cheaper over many points at once than one by one.

A sweep whose file runs a single analysis (``case.analyses = ["stability"]``) and asks
only for outputs that analysis's batch executor produces is solved in groups of points
(:attr:`BatchExecutor.groups`), each group by one call of :func:`solve_group` on the
same executors as single points (in process, a process pool, Dask). A batch executor
gives the same rows as the point-by-point path (:func:`fem_tether.sweep.point.solve_point`,
the pipeline of ``fem-tether run``): the same outputs, exit codes and reasons, to
round-off; ``tests/test_sweep_batch.py`` holds it to that. Any point it cannot take
(bad input, no solution, an output it does not make) goes through the point path.

=============  ===============================================================
analysis       batch executor
=============  ===============================================================
``stability``  :mod:`fem_tether.sweep.batch_stability`: the Floquet multipliers
               of the points that differ only in the pulsation (mu, lambda),
               one batched RK4 monodromy (the chart's batching)
=============  ===============================================================
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from fem_tether.errors import internal_error_message
from fem_tether.sweep.expand import SweepPlan, SweepPoint
from fem_tether.sweep.point import PointOutcome
from fem_tether.vocabulary import EXIT_INTERNAL


@dataclass(frozen=True)
class BatchExecutor:
    """How one analysis solves many sweep points at once.

    Attributes
    ----------
    analysis : str
        The analysis (``case.analyses`` must be exactly this one).
    outputs : tuple of str
        The ``sweep.outputs`` it produces (results.json paths); a plan asking for any
        other output is solved point by point.
    group_key : callable(SweepPoint) -> str
        Points with one key are solved together.
    solve : callable(points, outputs) -> list of PointOutcome
        A module-level function (it is pickled to the workers).
    """

    analysis: str
    outputs: tuple[str, ...]
    group_key: Callable[[SweepPoint], str]
    solve: Callable[[Sequence[SweepPoint], Sequence[str]], list[PointOutcome]]

    def supports(self, outputs: Sequence[str]) -> bool:
        """Whether every requested output is one this executor produces."""
        return all(item in self.outputs for item in outputs)

    def groups(self, points: Sequence[SweepPoint]) -> list[list[SweepPoint]]:
        """The points in groups of one key, in the order the keys first appear."""
        out: dict[str, list[SweepPoint]] = {}
        for point in points:
            out.setdefault(self.group_key(point), []).append(point)
        return list(out.values())


def registry() -> dict[str, BatchExecutor]:
    """Analysis name -> its batch executor (imported when asked for)."""
    from fem_tether.sweep import batch_stability

    return {"stability": batch_stability.EXECUTOR}


def _analyses(plan: SweepPlan) -> tuple[str, ...] | None:
    if not plan.points:
        return None
    raw = plan.points[0].tables.get("case", {}).get("analyses")
    return tuple(raw) if isinstance(raw, list) else None


def batch_for(plan: SweepPlan) -> BatchExecutor | None:
    """The batch executor for ``plan``, or None (point by point).

    There is one when the file names a single analysis in ``case.analyses`` (the same
    at every point: it cannot be swept) that has a batch executor, and every output of
    ``sweep.outputs`` is one it produces.
    """
    analyses = _analyses(plan)
    if analyses is None or len(analyses) != 1:
        return None
    executor = registry().get(analyses[0])
    if executor is None or not executor.supports(plan.outputs):
        return None
    return executor


def solve_group(
    points: Sequence[SweepPoint], analysis: str, outputs: Sequence[str]
) -> list[PointOutcome]:
    """Solve one group of points by ``analysis``'s batch executor; never raises (but Ctrl-C).

    A bug of the batch executor makes each point of the group a row with exit code 4 and
    the error (as a bug at one point does on the point path); a rerun solves them again.
    """
    try:
        return list(registry()[analysis].solve(points, outputs))
    except Exception as exc:  # noqa: BLE001 - a bug in a batch: its rows say where
        return [
            PointOutcome(
                p.index,
                p.key,
                EXIT_INTERNAL,
                internal_error_message(exc, f"{p.source} (batch {analysis})"),
            )
            for p in points
        ]
