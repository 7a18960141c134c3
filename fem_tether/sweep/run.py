"""Run a sweep: the points through the pipeline, resumable, into one table (+ figures).

Output, in ``DIR/<case.name>/``:

- ``sweep.csv`` (and ``sweep.parquet`` when pyarrow is installed): the table
  (:mod:`fem_tether.sweep.table`);
- ``points/<point_key>.json``: each finished point's outcome (its row and its mode
  shapes on common stations), written as soon as the point is done. A rerun reads them
  and skips those points (a point's key is the hash of its content, so an edited case
  reruns exactly the points that changed); points that ended in an internal error
  (exit 4) are run again;
- figures (:mod:`fem_tether.sweep.figures`) once every point is done.

Where an analysis is cheaper in a batch (:mod:`fem_tether.sweep.batch`: the Floquet
multipliers of a stability chart), the points are sent to the executor in groups and
each group is solved by that analysis's batch executor, which gives the same rows as
the point-by-point path (``batch=False``) at a fraction of the cost.

:func:`collect` runs a plan in memory (no files, no resume): what the studies behind
the report use.

The table is rewritten (atomically) as points finish and when the sweep stops, so
Ctrl-C leaves the table of the points finished and a rerun goes on from there.

Exit code of a sweep: the worst of its points' codes, 2 > 4 > 3 > 1 > 0 (as for several
cases of ``fem-tether run``): 0 when every point passed every verification check.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from fem_tether.errors import worst_exit_code
from fem_tether.results import atomic_write_text
from fem_tether.sweep import table as tables
from fem_tether.sweep.batch import batch_for, solve_group
from fem_tether.sweep.executors import bind, default_workers, execute
from fem_tether.sweep.expand import SweepPlan
from fem_tether.sweep.point import PointOutcome, solve_point
from fem_tether.sweep.tracking import track_branches
from fem_tether.vocabulary import EXIT_INTERNAL, EXIT_OK, PLANES

#: Least time between two rewrites of the table while points finish [s] (longer when a
#: rewrite takes more than a twentieth of it).
WRITE_INTERVAL = 2.0
RECORDS = "points"


@dataclass(frozen=True, eq=False)
class SweepResult:
    """What :func:`run_sweep` did.

    Attributes
    ----------
    plan : SweepPlan
    outcomes : tuple of PointOutcome
        Every finished point (run now or resumed), by point index.
    rows : tuple of dict
        The table's rows (column -> value).
    columns : tuple of str
    table : Path
        ``sweep.csv``.
    parquet : Path or None
        ``sweep.parquet`` (None without pyarrow).
    figures : tuple of Path
    resumed : int
        Points taken from an earlier run.
    exit_code : int
        Worst of the points' codes (module docstring).
    """

    plan: SweepPlan
    outcomes: tuple[PointOutcome, ...]
    rows: tuple[dict, ...]
    columns: tuple[str, ...]
    table: Path
    parquet: Path | None
    figures: tuple[Path, ...]
    resumed: int
    exit_code: int

    def column(self, name: str) -> np.ndarray:
        """One column over the rows, as floats (NaN where empty)."""
        return column(self.rows, name)


def column(rows, name: str) -> np.ndarray:
    """One column of a sweep's rows, as floats (NaN where empty) [the column's unit]."""
    return np.array([float(row[name]) if row.get(name) is not None else np.nan for row in rows])


@dataclass(frozen=True, eq=False)
class SweepRows:
    """A sweep run in memory (:func:`collect`): its outcomes and table rows.

    Attributes
    ----------
    plan : SweepPlan
    outcomes : tuple of PointOutcome
        By point index.
    rows : tuple of dict
        The table's rows (as in ``sweep.csv``), by point index.
    columns : tuple of str
    exit_code : int
        Worst of the points' codes.
    """

    plan: SweepPlan
    outcomes: tuple[PointOutcome, ...]
    rows: tuple[dict, ...]
    columns: tuple[str, ...]
    exit_code: int

    def column(self, name: str) -> np.ndarray:
        """One column over the rows, as floats (NaN where empty)."""
        return column(self.rows, name)


def _flatten(groups):
    """Outcomes of groups of points -> outcomes, one at a time (closing closes the groups)."""
    try:
        for outcomes in groups:
            yield from outcomes
    finally:
        close = getattr(groups, "close", None)
        if close is not None:
            close()


def solve_points(
    plan: SweepPlan,
    points,
    *,
    workers: int = 1,
    scheduler: str | None = None,
    batch: bool = True,
):
    """The outcomes of ``points`` of ``plan`` in the order they finish (a generator).

    Each point through :func:`fem_tether.sweep.point.solve_point` (the pipeline of
    ``fem-tether run``), or, when ``batch`` and the plan's analysis has a batch executor
    that produces the plan's outputs (:func:`fem_tether.sweep.batch.batch_for`), in that
    executor's groups through it. Either way on the same executors (in process, a
    process pool, Dask).
    """
    points = list(points)
    if not points:
        return iter(())
    executor = batch_for(plan) if batch else None
    if executor is None:
        return execute(
            bind(solve_point, plan.outputs), points, workers=workers, scheduler=scheduler
        )
    groups = executor.groups(points)
    return _flatten(
        execute(
            bind(solve_group, executor.analysis, plan.outputs),
            groups,
            workers=workers,
            scheduler=scheduler,
        )
    )


def collect(
    plan: SweepPlan, *, workers: int = 1, scheduler: str | None = None, batch: bool = True
) -> SweepRows:
    """Run every point of ``plan`` in memory and build its table rows (no files).

    Parameters
    ----------
    plan : SweepPlan
    workers : int
        Local processes (1: in this process).
    scheduler : str, optional
        A Dask scheduler's address.
    batch : bool
        Use the analysis's batch executor when there is one (same rows).

    Returns
    -------
    SweepRows
    """
    outcomes = {
        o.index: o
        for o in solve_points(plan, plan.points, workers=workers, scheduler=scheduler, batch=batch)
    }
    rows, names = build_rows(plan, outcomes)
    ordered = tuple(outcomes[i] for i in sorted(outcomes))
    return SweepRows(
        plan, ordered, tuple(rows), tuple(names), worst_exit_code(o.exit_code for o in ordered)
    )


def build_rows(
    plan: SweepPlan, outcomes: Mapping[int, PointOutcome]
) -> tuple[list[dict], list[str]]:
    """The table's rows (finished points, by index) with the tracked branches."""
    rows: dict[int, dict] = {}
    for point in plan.points:
        outcome = outcomes.get(point.index)
        if outcome is None:
            continue
        rows[point.index] = {
            "point": point.index,
            "point_key": point.key,
            **point.values,
            "exit_code": outcome.exit_code,
            "status": outcome.status,
            "reason": outcome.reason,
            **outcome.values,
        }
    if "frequencies" in plan.outputs:
        for plane in PLANES:
            modes = [
                outcomes[p.index].modes.get(plane) if p.index in outcomes else None
                for p in plan.points
            ]
            omegas = [None if m is None else np.asarray(m["omega"]) for m in modes]
            shapes = [None if m is None else np.asarray(m["shapes"]) for m in modes]
            branches = track_branches(omegas, shapes, plan.chain or None)
            for i, row in rows.items():
                for k in range(branches.count):
                    mode = int(branches.mode[i, k])
                    if mode < 0:
                        continue
                    name = f"{plane}.branch_{k + 1}"
                    row[f"{name}.omega"] = float(branches.omega[i, k])
                    row[f"{name}.mac"] = float(branches.mac[i, k])
                    nodes = modes[i].get("nodes") or []
                    if mode < len(nodes):
                        row[f"{name}.nodes"] = int(nodes[mode])
    ordered = [rows[i] for i in sorted(rows)]
    return ordered, tables.columns(ordered, plan.parameters)


def _read_records(folder: Path, plan: SweepPlan) -> dict[int, PointOutcome]:
    done = {}
    for point in plan.points:
        path = folder / f"{point.key}.json"
        try:
            record = json.loads(path.read_text(encoding="utf-8"))
            outcome = PointOutcome.from_record(record)
        except (OSError, ValueError, KeyError, TypeError):
            continue  # not done (or an unreadable file: run the point again)
        if outcome.key == point.key and outcome.exit_code != EXIT_INTERNAL:
            done[point.index] = PointOutcome(
                point.index,
                outcome.key,
                outcome.exit_code,
                outcome.reason,
                outcome.values,
                outcome.modes,
            )
    return done


def _write_tables(
    folder: Path, plan: SweepPlan, outcomes: Mapping[int, PointOutcome]
) -> tuple[list[dict], list[str], Path, Path | None]:
    rows, names = build_rows(plan, outcomes)
    csv_path = tables.write_csv(folder / "sweep.csv", rows, names)
    parquet = None
    if tables.parquet_available():
        parquet = tables.write_parquet(folder / "sweep.parquet", rows, names)
    return rows, names, csv_path, parquet


def _no_progress(done: int, total: int, failed: int) -> None:
    pass


def run_sweep(
    plan: SweepPlan,
    out_dir: str | Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    figures: bool = True,
    progress: Callable[[int, int, int], None] = _no_progress,
    batch: bool = True,
) -> SweepResult:
    """Run every point of a sweep not done yet and write the table (module docstring).

    Parameters
    ----------
    plan : SweepPlan
        From :func:`fem_tether.sweep.expand.load_sweep`.
    out_dir : str or Path
        Writes ``out_dir/<plan.name>/``.
    workers : int, optional
        Local processes (default: all cores; 1 runs in this process).
    scheduler : str, optional
        A Dask scheduler's address: run the points there instead.
    figures : bool
        Write the figures once every point is done.
    progress : callable, optional
        ``progress(done, total, failed)`` after each point.
    batch : bool
        Solve the points through the analysis's batch executor when there is one
        (:mod:`fem_tether.sweep.batch`; the same rows); False: point by point.

    Returns
    -------
    SweepResult

    Raises
    ------
    CaseError
        ``scheduler`` given but Dask missing or not answering.
    KeyboardInterrupt
        After writing the table of the finished points.
    """
    folder = Path(out_dir) / plan.name
    records = folder / RECORDS
    outcomes = _read_records(records, plan)
    resumed = len(outcomes)
    todo = [p for p in plan.points if p.index not in outcomes]
    total = len(plan.points)

    def failed() -> int:
        return sum(1 for o in outcomes.values() if o.exit_code != EXIT_OK)

    progress(len(outcomes), total, failed())
    results = solve_points(
        plan,
        todo,
        workers=default_workers() if workers is None else workers,
        scheduler=scheduler,
        batch=batch,
    )
    records.mkdir(parents=True, exist_ok=True)  # after the executor is there (Dask: exit 2)
    last_write, interval = time.monotonic(), WRITE_INTERVAL
    try:
        for outcome in results:
            atomic_write_text(records / f"{outcome.key}.json", json.dumps(outcome.to_record()))
            outcomes[outcome.index] = outcome
            progress(len(outcomes), total, failed())
            if time.monotonic() - last_write > interval:
                began = time.monotonic()
                _write_tables(folder, plan, outcomes)
                last_write = time.monotonic()
                # the table grows with the points: at most ~5 % of the time rewriting it
                interval = max(WRITE_INTERVAL, 20.0 * (last_write - began))
    finally:
        close = getattr(results, "close", None)
        if close is not None:
            close()
        rows, names, csv_path, parquet = _write_tables(folder, plan, outcomes)
    written: tuple[Path, ...] = ()
    if figures:
        from fem_tether.sweep.figures import write_figures

        written = tuple(write_figures(plan, rows, folder))
    ordered = tuple(outcomes[i] for i in sorted(outcomes))
    return SweepResult(
        plan,
        ordered,
        tuple(rows),
        tuple(names),
        csv_path,
        parquet,
        written,
        resumed,
        worst_exit_code(o.exit_code for o in ordered),
    )
